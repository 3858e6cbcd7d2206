"""Actuator faults (`faults.kind`) on one effector (`faults.effector`, a name of schema.EFFECTORS) from
`faults.t_s` on (the first step with t >= t_s; the fault switches at step boundaries).

- stuck: the actuator jams at `position_deg` (None: where it is at t_s; a number: it jumps there at t_s, a
  hard-over). Its position limits collapse to [P, P], so the position derivative is zero (a hard stop, the
  actuator model's own), and the surface, the recorded position and the controllers' measurement all read P.
- loe: loss of effectiveness, `factor` k in [0, 1]: the surface's aerodynamic increment, relative to the
  same state with that surface at zero deflection, is scaled: C = C(delta | delta_i = 0) + k [C(delta) -
  C(delta | delta_i = 0)] (interactions through that surface included). The actuator moves as commanded.
- floating: the surface is disconnected from its actuator and trails at zero deflection (zero hinge moment
  in the undisturbed flow): the aero sees delta_i = 0, i.e. loe with k = 0. The actuator, and so the
  measured position, still follow the command: the controllers are not told.

`controller_knows` (default False: the controllers are told nothing): from t_s the controller's own aero
model carries the fault too: stuck -> its deflection Jacobian loses that column (allocation and the ADP's
policy drop the effector; the moment of the stuck surface stays in the model), loe / floating -> the same
scaled increment as the plant's (k = 0 drops the effector).
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any, NamedTuple

import numpy as np

from icelab import choices, schema
from icelab.aero.kernels import njit
from icelab.cfgutil import coerce
from icelab.config import FaultConfig
from icelab.scenario.checks import Fault, resolve_fault  # noqa: F401 (their home is icelab.scenario.checks)

KINDS = choices.FAULT_KINDS
NONE, STUCK, SCALED = 0, 1, 2  # a fault's effect on the plant: none, a jammed actuator, a scaled increment


@njit(cache=True)
def scale_increment(C, J, C0, J0, index, factor, want_jac):
    """In place: C = C0 + k (C - C0) and, if want_jac, J = (1 - k) J0 + k J with column `index` k J[:, index]
    (C0, J0: the same state with effector `index` at zero deflection; k = factor). The one law of loe and
    floating, for FaultedAero and the compiled engine."""
    k = factor
    for c in range(C.shape[0]):
        C[c] = C0[c] + k * (C[c] - C0[c])
    if want_jac:
        for c in range(J.shape[0]):
            Ji = k * J[c, index]
            for j in range(J.shape[1]):
                J[c, j] = (1.0 - k) * J0[c, j] + k * J[c, j]
            J[c, index] = Ji


class FaultedAero:
    """An aero model with effector `index`'s increment scaled by `factor` (and/or its Jacobian column dropped)."""

    def __init__(self, aero: Any, index: int, factor: float, drop_column: bool = False):
        self.aero, self.index, self.factor, self.drop_column = aero, int(index), float(factor), drop_column

    def __getattr__(self, name: str) -> Any:  # alpha_range_deg, kind, tables ... of the healthy model
        return getattr(self.aero, name)

    def coefficients_and_jacobian(self, alpha_deg, beta_deg, delta_deg, p_hat=0.0, q_hat=0.0, r_hat=0.0):
        C, J = self.aero.coefficients_and_jacobian(alpha_deg, beta_deg, delta_deg, p_hat, q_hat, r_hat)
        C, J = np.array(C, dtype=float), np.array(J, dtype=float)
        if self.factor != 1.0:
            d0 = np.array(delta_deg, dtype=float)
            d0[self.index] = 0.0
            C0, J0 = self.aero.coefficients_and_jacobian(alpha_deg, beta_deg, d0, p_hat, q_hat, r_hat)
            scale_increment(
                C, J, np.asarray(C0, dtype=float), np.asarray(J0, dtype=float), self.index, self.factor, True
            )
        if self.drop_column:
            J[:, self.index] = 0.0
        return C, J

    def coefficients(self, alpha_deg, beta_deg, delta_deg, p_hat=0.0, q_hat=0.0, r_hat=0.0) -> np.ndarray:
        return self.coefficients_and_jacobian(alpha_deg, beta_deg, delta_deg, p_hat, q_hat, r_hat)[0]


class Engaged(NamedTuple):
    """The plant and the controller from the fault on."""

    plant: Any
    ctrl: Any


def engage(fault: Fault, x: np.ndarray, plant: Any, ctrl: Any) -> tuple[Engaged, np.ndarray]:
    """(the faulted plant and controller, the state at the fault): called once, at step fault.k_start."""
    x = np.array(x, dtype=float)
    i = fault.index
    if fault.kind == "stuck":
        pos_i = schema.ACT_POS.start + i
        if fault.position_deg is not None:
            x[pos_i] = fault.position_deg
        x[schema.ACT_RATE.start + i] = 0.0
        lo, hi = plant.act.lo.copy(), plant.act.hi.copy()
        lo[i] = hi[i] = x[pos_i]
        new_plant = dataclasses.replace(plant, act=dataclasses.replace(plant.act, lo=lo, hi=hi))
    else:
        new_plant = dataclasses.replace(plant, aero=FaultedAero(plant.aero, i, fault.factor))
    new_ctrl = ctrl
    if fault.controller_knows:
        new_ctrl = copy.copy(ctrl)
        aero = FaultedAero(ctrl.prm.aero, i, fault.factor, drop_column=fault.kind == "stuck")
        new_ctrl.prm = dataclasses.replace(ctrl.prm, aero=aero)
    return Engaged(new_plant, new_ctrl), x


def fault_metrics(fault_cfg: Any) -> dict[str, Any]:
    """The fault's identity for a run's metrics (fault_kind, fault_effector, fault_t_s; None without one)."""
    cfg = coerce(FaultConfig, fault_cfg)
    if cfg.kind == "none":
        return {"fault_kind": "none", "fault_effector": None, "fault_t_s": None}
    return {"fault_kind": cfg.kind, "fault_effector": cfg.effector, "fault_t_s": float(cfg.t_s)}
