"""The controllers in the fused loop: packing and dispatch only. The laws are icelab.control's compiled
functions (ndi.rate_command_into, adp.adp_law with the critic, indipi.indipi_law with the allocators of
icelab.control.allocation), the same ones the readable controllers call; this module feeds them the
controller's moment model (moment_model_nb, on the compiled aero model) and the packed vectors.

`pack_controller` reads the frozen parameters of a controller built by `make_controller`, so both engines fly
exactly the same parameters. Every vector is laid out as icelab.layout declares it:

- ``cp``: the controller parameters, icelab.layout.ADP (ADP and proportional) or INDIPI, offsets CPA.* / CPI.*;
- ``cs``: the controller state, icelab.layout.CTRL_STATE, offsets CS.*. nw = 7 (the paper's basis) or 8 (the
  bias-neuron ablation), the rows of the exponent matrix E;
- ``sig``: the step's signals, icelab.layout.SIGNALS, offsets SIG.* (the critic's columns are written there).
"""

from __future__ import annotations

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import njit
from icelab.control import adp, indipi, ndi
from icelab.dynamics.plant import dynamic_pressure_psf, moment_rates
from icelab.fast.plant_nb import FW, X, aero_nb

NE = schema.N_EFF
KIND_ADP, KIND_PROPORTIONAL, KIND_INDIPI = 0, 1, 2
KINDS = {"adp": KIND_ADP, "proportional": KIND_PROPORTIONAL, "indipi": KIND_INDIPI}
CPN, CPA, CPI, CS = layout.NDI.at, layout.ADP.at, layout.INDIPI.at, layout.CTRL_STATE.at
assert CPA.K1_per_s == CPI.K1_per_s == CPN.K1_per_s  # rate_command_nb reads either kind's cp
ALLOC_PINV, ALLOC_RPI, ALLOC_WLS = indipi.ALLOC_PINV, indipi.ALLOC_RPI, indipi.ALLOC_WLS
SIG_X2C = layout.SIGNALS.block(["p_c_dps", "q_c_dps", "r_c_dps"])
XD = X.act_pos_deg


def pack_controller(ctrl) -> tuple[int, np.ndarray, np.ndarray]:
    """(kind code, cp, exponents (nw, 3) int64) from a controller made by icelab.control.factory."""
    if getattr(ctrl, "name", None) not in KINDS:  # a controller added as the README's "Extending" describes
        raise NotImplementedError(f"the fast engine flies {', '.join(KINDS)}, not {getattr(ctrl, 'name', ctrl)!r}")
    kind = KINDS[ctrl.name]
    if kind == KIND_INDIPI:
        cp = indipi.pack_params(ctrl.prm)
        if cp[CPI.allocator] == indipi.ALLOC_PYTHON:
            alloc = ctrl.prm.allocate
            raise NotImplementedError(f"the fast engine has the pinv, rpi and wls allocators, not {alloc!r}")
        return kind, cp, np.zeros((7, 3), dtype=np.int64)
    cp, E = adp.pack_params(ctrl.prm)
    return kind, cp, E


@njit(cache=True)
def rate_command_nb(x, xdot, x1c, x1cd, cp, out):
    """icelab.control.ndi.rate_command_into with the NDI gains of cp (either kind's)."""
    ndi.rate_command_into(x, xdot, x1c, x1cd, cp[CPN.K1_per_s : CPN.K1_per_s + 3], out)


@njit(cache=True)
def moment_model_nb(x, prm, ak, C, Jc, g2, G, have, fw=None):
    """icelab.dynamics.plant.moment_model: g2 = J^-1 M_a (rad/s^2), G = d g2 / d delta (3 x 11, per deg);
    returns q_bar.

    have: C and Jc already hold this model's evaluation at x (the plant's, when the controller uses it; its
    fault's scaled increment included, not a dropped column). fw: the controller model's fault (aero_nb)."""
    if have:
        qbar = dynamic_pressure_psf(x)
        if fw is not None and fw[0][FW.drop] != 0.0:
            Jc[:, int(fw[0][FW.index])] = 0.0
    else:
        qbar = aero_nb(x, prm, ak, C, Jc, True, fw)
    moment_rates(C, Jc, qbar, prm, g2, G)
    return qbar


@njit(cache=True)
def adp_work_nb(nw):
    """The moment model's arrays (g2, G) and adp_law's scratch (icelab.control.adp.adp_work), once per run."""
    return (np.empty(3), np.empty((3, NE))), adp.adp_work(nw, NE)


@njit(cache=True)
def adp_step_nb(cs, x, x2c, cp, E, prm, ak, C, Jc, have, learn, u, sig, wk, fw=None):
    """icelab.control.adp.adp_law on the compiled moment model. have: C, Jc hold the model at x already (matched
    interpolation: the plant's evaluation). wk: adp_work_nb. fw: the controller model's fault (moment_model_nb)."""
    (g2_pos, G_deg), law_wk = wk
    qbar = moment_model_nb(x, prm, ak, C, Jc, g2_pos, G_deg, have, fw)
    adp.adp_law(cs, x, x2c, g2_pos, G_deg, qbar, cp, E, prm, learn, u, sig, law_wk)


@njit(cache=True)
def indipi_step_nb(cs, x, xdot, x2c, cp, prm, ak, C, Jc, have, u, fw=None, delta_0=None):
    """icelab.control.indipi.indipi_law on the compiled moment model.

    have: C, Jc hold the model at x already (sim1: INDIPI uses the plant's model, evaluated for the plant).
    fw: the controller model's fault (moment_model_nb). delta_0: the increment's base (the synchronised
    filtered positions, Measurement.delta_sync_deg), None for the measured positions."""
    g2, B = np.empty(3), np.empty((3, NE))
    moment_model_nb(x, prm, ak, C, Jc, g2, B, have, fw)
    base = x[XD : XD + NE] if delta_0 is None else delta_0
    indipi.indipi_law(cs, x, xdot, x2c, B, cp, base, u)
