"""INDIPI baseline: incremental NDI on the body rates with pseudo-inverse allocation, same NDI outer loop.

nu = K_rate (x2_c - x2) [+ x2_c_dot by backward difference if feedforward], rad/s^2;
delta = delta_0 + B^+ (nu - x2_dot_measured), delta_0 = the measured actuator positions (deg), or with filtered
sensors and `sensors.sync_actuators` the positions through the angular acceleration's filter (`pinv`; `rpi`
and `wls` allocate the same increment nu - x2_dot_measured with redistribution or weighted least squares),
B = d(J^-1 M_a)/d delta (rad/s^2 per deg) from the model's moment Jacobian at delta_0 (sim1: the plant's own
cubic model, `interpolation.indipi_uses_plant_model`). The result is clipped to the position limits and to the
rate limits over one step around the previous command (icelab.control.allocation).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from icelab import schema
from icelab.control.allocation import Allocator, EffectorLimits, admissible_box
from icelab.control.base import EffortWeights, Measurement, Reference
from icelab.control.ndi import NDIParams, rate_command
from icelab.dynamics.plant import moment_model
from icelab.layout import PQR
from icelab.units import RAD2DEG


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


class INDIPIState(NamedTuple):
    prev_cmd_deg: np.ndarray | None
    prev_x2_c: np.ndarray | None


class INDIPIController:
    name = "indipi"
    compiled = True  # icelab.fast.control_nb flies this law
    n_features = 0

    @property
    def effort(self) -> EffortWeights:
        return self.prm.effort

    def learned_gain(self, state: INDIPIState) -> None:
        return None

    def __init__(self, prm: INDIPIParams):
        self.prm = prm

    def reset(self) -> INDIPIState:
        return INDIPIState(prev_cmd_deg=None, prev_x2_c=None)

    def step(self, state: INDIPIState, t: float, meas: Measurement, ref: Reference):
        prm, x = self.prm, meas.x
        x2 = x[PQR]
        x2_c = rate_command(prm.ndi, meas, ref)
        nu = prm.K_rate_per_s * (x2_c - x2)
        if prm.feedforward and state.prev_x2_c is not None:
            nu = nu + (x2_c - state.prev_x2_c) / prm.dt_s
        pos = x[schema.N_RIGID : schema.N_RIGID + schema.n_effectors_of(x)]
        _, B = moment_model(x, pos, prm.aero, prm.plant)
        prev = pos if state.prev_cmd_deg is None else state.prev_cmd_deg
        box = admissible_box(prm.limits, prev, prm.dt_s)
        delta_0 = pos if meas.delta_sync_deg is None else meas.delta_sync_deg  # synchronised (filtered) sensors
        cmd = prm.allocate(B, nu - meas.xdot[6:9], delta_0, box)
        info = {"p_c_dps": x2_c[0] * RAD2DEG, "q_c_dps": x2_c[1] * RAD2DEG, "r_c_dps": x2_c[2] * RAD2DEG}
        return cmd, INDIPIState(prev_cmd_deg=cmd, prev_x2_c=x2_c), info
