"""Compiled plant of the fast engine: its aero lookup (icelab.fast.aero_values, a fault's increment and
dropped column), then the plant's own laws (icelab.dynamics.plant.plant_rates: forces and moments, the EOM,
the actuators), the functions the reference path calls too. The parameter vector prm and the state x are laid
out as icelab.layout.PLANT and STATE declare (offsets PL.<name>, X.<name>).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import njit
from icelab.dynamics.plant import aero_inputs, dynamic_pressure_psf, pack_plant, plant_rates
from icelab.fast.aero_values import evaluate_jac8, evaluate_values, evaluate_values8
from icelab.scenario import faults

NE, NS = schema.N_EFF, schema.N_STATE
PL, X = layout.PLANT.at, layout.STATE.at
__all__ = ["FW", "PL", "X", "aero_model_nb", "aero_nb", "fault_work", "pack_plant", "plant_deriv_nb"]


def _aero(x, prm, ak, C, Jc, want_jac, fw=None):
    """The coefficients at the state x into C, dC/ddelta into Jc if want_jac; returns q_bar. ak: the model's
    icelab.fast.aero_values.fast_args (kernel_args and padded coefficients). fw: None (the model itself) or a
    fault's work (fault_work): its scaled increment (icelab.scenario.faults, loe and floating) and its dropped
    Jacobian column (a stuck effector the controller knows of)."""
    al, be, dl, ph, qh, rh = aero_inputs(x, prm)
    k, kn, ko, nc, co, tb, do, B, dB, st, tmp, c8, off8, bp = ak
    if want_jac:
        evaluate_jac8(al, be, dl, ph, qh, rh, k, kn, ko, nc, co, tb, do, B, dB, st, tmp, c8, off8, bp, C, Jc)
    elif k == 3:
        evaluate_values8(al, be, dl, ph, qh, rh, k, kn, ko, nc, co, tb, do, B, dB, st, tmp, c8, off8, bp, C)
    else:
        evaluate_values(al, be, dl, ph, qh, rh, k, kn, ko, nc, co, tb, do, B, dB, st, tmp, C)
    if fw is not None:
        fs, xz, C0, J0 = fw
        i = int(fs[FW.index])
        if fs[FW.mode] == faults.SCALED:
            xz[:] = x
            xz[X.act_pos_deg + i] = 0.0
            aero_model_nb(xz, prm, ak, C0, J0, want_jac)  # the model itself at the effector's zero
            faults.scale_increment(C, Jc, C0, J0, i, fs[FW.factor], want_jac)
        if want_jac and fs[FW.drop] != 0.0:
            Jc[:, i] = 0.0
    return dynamic_pressure_psf(x)


# One definition, two dispatchers: aero_nb is the lookup the engine calls (with or without a fault);
# aero_model_nb, the same function called without fw only (its fault branch pruned), is the fault's evaluation
# of the model itself. The lookup is written once and the common path makes no call (an inlined or called
# shared helper cost 0.25-0.4 us per ADP step: the 14-field ak passes through a call); a dispatcher calling
# itself could not be loaded from numba's cache (a segfault).
aero_nb = njit(cache=True)(_aero)
aero_model_nb = njit(cache=True)(_aero)


FaultWorkFields = namedtuple("FaultWorkFields", "mode index factor drop")
FW = FaultWorkFields(0, 1, 2, 3)  # fault_work's first array: mode (faults.NONE | SCALED), index, factor, drop


@njit(cache=True)
def fault_work(index, factor):
    """(flags, scratch state, C0 (6,), J0 (6, 11)) of one model's fault: inactive until the loop sets its mode
    (scaled increment) or drop (a dropped Jacobian column) at the fault's first step."""
    fs = np.zeros(4)
    fs[FW.index], fs[FW.factor] = index, factor
    return fs, np.empty(NS), np.empty(6), np.empty((6, NE))


@njit(cache=True)
def plant_deriv_nb(x, u, thrust, d, prm, ak, C, Jc, Fv, Mb, out, want_jac=False, fw=None):
    """icelab.dynamics.plant.plant_derivative into out with this engine's lookup; C (and Jc if want_jac) hold
    the coefficients at x. ak: icelab.fast.aero_values.fast_args of the plant's model; fw: its fault (aero_nb)."""
    qbar = aero_nb(x, prm, ak, C, Jc, want_jac, fw)
    plant_rates(x, u, thrust, d, prm, C, qbar, Fv, Mb, out)
