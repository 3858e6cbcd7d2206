"""INDIPI baseline: incremental NDI on the body rates with pseudo-inverse allocation, same NDI outer loop.

nu = K_rate (x2_c - x2) [+ x2_c_dot by backward difference if feedforward], rad/s^2;
delta = delta_0 + B^+ (nu - x2_dot_measured), delta_0 = the measured actuator positions (deg), or with filtered
sensors and `sensors.sync_actuators` the positions through the angular acceleration's filter (`pinv`; `rpi`
and `wls` allocate the same increment nu - x2_dot_measured with redistribution or weighted least squares),
B = d(J^-1 M_a)/d delta (rad/s^2 per deg) from the model's moment Jacobian at delta_0 (sim1: the plant's own
cubic model, `interpolation.indipi_uses_plant_model`). The result is clipped to the position limits and to the
rate limits over one step around the previous command (icelab.control.allocation).

One law: `indipi_law` (compiled, numba) is the step both engines fly, on the packed parameters cp
(icelab.layout.INDIPI, `pack_params`) and controller state cs (icelab.layout.CTRL_STATE); INDIPIController is
its readable adapter (an allocator registered beyond pinv, rpi and wls is called from Python between
`indipi_increment` and `indipi_finish`, the two halves of the same law).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import njit
from icelab.control import allocation as A
from icelab.control.allocation import Allocator, EffectorLimits
from icelab.control.base import EffortWeights, Measurement, Reference
from icelab.control.ndi import NDIParams, rate_command
from icelab.dynamics.plant import moment_model
from icelab.units import RAD2DEG

CPI, CS, X = layout.INDIPI.at, layout.CTRL_STATE.at, layout.STATE.at
ALLOC_PINV, ALLOC_RPI, ALLOC_WLS = (layout.ALLOCATORS.index(a) for a in ("pinv", "rpi", "wls"))
ALLOC_PYTHON = -1  # an allocator without a compiled law: the readable adapter calls it


@dataclass(frozen=True)
class INDIPIParams:
    ndi: NDIParams
    K_rate_per_s: np.ndarray  # (3,)
    feedforward: bool
    allocate: Allocator
    limits: EffectorLimits
    dt_s: float
    aero: Any
    plant: Any
    effort: EffortWeights  # the run's effector cost: the ADP's R and origin, so that the costs compare


def allocator_fields(alloc) -> dict:
    """The allocator's code (layout.ALLOCATORS, or ALLOC_PYTHON) and frozen cost, INDIPI's allocator fields."""
    m = schema.N_EFF  # unused slots of an aircraft with fewer effectors: never read
    if alloc is A.pinv_allocate or not isinstance(alloc, (A.RPIAllocator, A.WLSAllocator)):  # no cost
        code = ALLOC_PINV if alloc is A.pinv_allocate else ALLOC_PYTHON
        z = np.zeros(m)
        return dict(allocator=code, alloc_R_deg=z, alloc_delta_p_deg=z, wls_gamma=0.0, wls_axis_weight=0.0)
    return dict(
        allocator=ALLOC_RPI if isinstance(alloc, A.RPIAllocator) else ALLOC_WLS,
        alloc_R_deg=alloc.cost.R_deg,
        alloc_delta_p_deg=alloc.cost.delta_p_deg,
        wls_gamma=alloc.cost.gamma,
        wls_axis_weight=float(A.AXIS_WEIGHTS.index(alloc.cost.axis_weight)),
    )


def pack_params(prm: INDIPIParams) -> np.ndarray:
    """cp (icelab.layout.INDIPI) of INDIPI's frozen parameters, what indipi_law reads."""
    return layout.INDIPI.pack(
        K1_per_s=prm.ndi.K1_per_s,
        K_rate_per_s=prm.K_rate_per_s,
        feedforward=float(prm.feedforward),
        lo_deg=prm.limits.lo_deg,
        hi_deg=prm.limits.hi_deg,
        rate_dps=prm.limits.rate_dps,
        dt_s=prm.dt_s,
        **allocator_fields(prm.allocate),
    )


@njit(cache=True, inline="always")  # inlined into the fused loop: a call passing its arrays costs ~0.3 us
def indipi_increment(cs, x, xdot, x2c, cp, d_nu, lo, hi):
    """The first half of the step: the increment d_nu = nu - x2_dot (3,) and the admissible box (lo, hi) around
    the previous command (the positions at the first step). m = lo.shape[0] effectors."""
    m = lo.shape[0]
    started = cs[CS.started] != 0.0
    for i in range(3):
        nu = cp[CPI.K_rate_per_s + i] * (x2c[i] - x[X.p_rps + i])
        if cp[CPI.feedforward] != 0.0 and started:
            nu = nu + (x2c[i] - cs[CS.prev_x2_c_rps + i]) / cp[CPI.dt_s]
        d_nu[i] = nu - xdot[X.p_rps + i]
    for j in range(m):
        prev = cs[CS.prev_cmd_deg + j] if started else x[X.act_pos_deg + j]
        lo[j], hi[j] = A.box_bounds(cp[CPI.lo_deg + j], cp[CPI.hi_deg + j], cp[CPI.rate_dps + j], prev, cp[CPI.dt_s])


@njit(cache=True, inline="always")  # inlined into the fused loop: a call passing its arrays costs ~0.3 us
def indipi_finish(cs, x2c, u):
    """The second half: the command u becomes the previous command, x2_c the previous rate command."""
    m = u.shape[0]
    cs[CS.prev_cmd_deg : CS.prev_cmd_deg + m] = u
    cs[CS.prev_x2_c_rps : CS.prev_x2_c_rps + 3] = x2c
    cs[CS.started] = 1.0


@njit(cache=True, inline="always")  # inlined into the fused loop: a call passing its arrays costs ~0.3 us
def indipi_law(cs, x, xdot, x2c, B, cp, base, u):
    """One INDIPI step into u (deg) and cs, with the allocator coded in cp: B (3, m) the moment Jacobian at the
    positions, rad/s^2 per deg; base (m,) the increment's base delta_0."""
    m = B.shape[1]
    d_nu, lo, hi = np.empty(3), np.empty(m), np.empty(m)
    indipi_increment(cs, x, xdot, x2c, cp, d_nu, lo, hi)
    code = cp[CPI.allocator]
    aR = cp[CPI.alloc_R_deg : CPI.alloc_R_deg + m]
    if code == ALLOC_RPI:
        A.rpi_into(B, d_nu, base, lo, hi, aR, u)
    elif code == ALLOC_WLS:
        dp = cp[CPI.alloc_delta_p_deg : CPI.alloc_delta_p_deg + m]
        A.wls_into(B, d_nu, base, lo, hi, aR, dp, cp[CPI.wls_gamma], cp[CPI.wls_axis_weight], u)
    else:
        A.pinv_into(B, d_nu, base, lo, hi, u)
    indipi_finish(cs, x2c, u)


class INDIPIState(NamedTuple):
    """The controller state cs (icelab.layout.CTRL_STATE: started, prev_cmd_deg, prev_x2_c_rps)."""

    cs: np.ndarray

    @property
    def prev_cmd_deg(self) -> np.ndarray | None:
        return self.cs[layout.CTRL_STATE.slice("prev_cmd_deg")] if self.cs[CS.started] else None

    @property
    def prev_x2_c(self) -> np.ndarray | None:
        return self.cs[layout.CTRL_STATE.slice("prev_x2_c_rps")] if self.cs[CS.started] else None


class INDIPIController:
    name = "indipi"
    compiled = True  # indipi_law is compiled: the fast engine flies it (a Python allocator aside)
    n_features = 0

    @property
    def effort(self) -> EffortWeights:
        return self.prm.effort

    def learned_gain(self, state: INDIPIState) -> None:
        return None

    def __init__(self, prm: INDIPIParams):
        self.prm = prm
        self.cp = pack_params(prm)

    def reset(self) -> INDIPIState:
        return INDIPIState(np.zeros(layout.CTRL_STATE.size))

    def step(self, state: INDIPIState, t: float, meas: Measurement, ref: Reference):
        prm, x = self.prm, np.ascontiguousarray(meas.x, dtype=float)
        xdot = np.ascontiguousarray(meas.xdot, dtype=float)
        x2_c = rate_command(prm.ndi, meas, ref)
        pos = x[schema.act_slices(schema.n_effectors_of(x))[0]]
        _, B = moment_model(x, pos, prm.aero, prm.plant)
        B = np.ascontiguousarray(B)
        base = pos if meas.delta_sync_deg is None else np.ascontiguousarray(meas.delta_sync_deg, dtype=float)
        cs, u = state.cs.copy(), np.empty(B.shape[1])
        if self.cp[CPI.allocator] == ALLOC_PYTHON:
            d_nu, lo, hi = np.empty(3), np.empty(B.shape[1]), np.empty(B.shape[1])
            indipi_increment(cs, x, xdot, x2_c, self.cp, d_nu, lo, hi)
            u[:] = prm.allocate(B, d_nu, base, (lo, hi))
            indipi_finish(cs, x2_c, u)
        else:
            indipi_law(cs, x, xdot, x2_c, B, self.cp, base, u)
        info = {"p_c_dps": x2_c[0] * RAD2DEG, "q_c_dps": x2_c[1] * RAD2DEG, "r_c_dps": x2_c[2] * RAD2DEG}
        return u, INDIPIState(cs), info
