"""The one controller interface, and what a controller sees each step."""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

import numpy as np


class Measurement(NamedTuple):
    """What the controller measures at time t.

    x: the plant state (icelab.schema layout: rad, rad/s, ft; actuator positions in deg).
    xdot: the plant's rigid-body state derivative at t (accelerometers and rate-gyro derivatives give it;
    entries past schema.N_RIGID are not meaningful). It includes the external disturbance.
    thrust_lbf: the current thrust.
    delta_sync_deg: None, or the actuator positions through the same filter as the angular acceleration
    (icelab.scenario.sensors, synchronisation); INDIPI's increment is taken from them when given.
    """

    x: np.ndarray
    xdot: np.ndarray
    thrust_lbf: float
    delta_sync_deg: np.ndarray | None = None


class Reference(NamedTuple):
    """The attitude command x1_c = (mu, alpha, beta), rad, and its time derivative, rad/s."""

    x1_c: np.ndarray
    x1_c_dot: np.ndarray


class EffortWeights(NamedTuple):
    """How a run's effector cost weighs the deflections: effector_cost = R_per_deg2 |delta - origin_deg|^2."""

    R_per_deg2: float
    origin_deg: np.ndarray


class Controller(Protocol):
    """What the loop knows of a controller. Beyond reset and step, declared fields (defaults where absent,
    icelab.control.factory.capabilities): ``compiled`` (icelab.fast has this law, so the fast engine flies it),
    ``n_features`` (critic weights, 0 without a critic), ``learned_gain(state)`` (the critic's learning gain per
    weight, or None) and ``effort`` (EffortWeights of the run's effector cost)."""

    name: str

    def reset(self) -> Any:
        """Initial controller state (any immutable-by-convention object, e.g. a NamedTuple of arrays)."""

    def step(self, state: Any, t: float, meas: Measurement, ref: Reference) -> tuple[np.ndarray, Any, dict]:
        """(delta_cmd_deg (11,), next state, info). info: floats for the time series
        (p_c_dps, q_c_dps, r_c_dps, W1..W7, lambda_min_P where they apply)."""
