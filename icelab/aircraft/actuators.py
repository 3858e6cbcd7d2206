"""Second-order actuators with position and rate limits (paper section 5).

Each actuator realises gain/((s+a)(s+b)) as  pos'' + (a+b) pos' + a b pos = gain * u,
with u the command clipped to the position limits, pos' = the rate state clipped to the rate limit,
the rate state held when it sits at its limit (no wind-up), and a hard stop at the position limits.
Both poles are real, so a step never overshoots. Units: deg, deg/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from icelab.aircraft.params import Actuators


@dataclass(frozen=True)
class ActuatorArrays:
    a: np.ndarray
    b: np.ndarray
    gain: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    rate: np.ndarray

    @classmethod
    def from_params(cls, act: Actuators) -> ActuatorArrays:
        arr = {k: np.asarray(getattr(act, k), dtype=float) for k in ("pole_a", "pole_b", "gain")}
        return cls(
            a=arr["pole_a"],
            b=arr["pole_b"],
            gain=arr["gain"],
            lo=np.asarray(act.min_deg, dtype=float),
            hi=np.asarray(act.max_deg, dtype=float),
            rate=np.asarray(act.rate_dps, dtype=float),
        )


def actuator_derivative(
    pos_deg: np.ndarray, rate_dps: np.ndarray, cmd_deg: np.ndarray, act: ActuatorArrays
) -> tuple[np.ndarray, np.ndarray]:
    """(pos_dot, rate_dot) of every actuator; a pure function."""
    u = np.minimum(np.maximum(cmd_deg, act.lo), act.hi)
    rate_dot = act.gain * u - act.a * act.b * pos_deg - (act.a + act.b) * rate_dps
    held = ((rate_dps >= act.rate) & (rate_dot > 0.0)) | ((rate_dps <= -act.rate) & (rate_dot < 0.0))
    rate_dot = np.where(held, 0.0, rate_dot)
    pos_dot = np.minimum(np.maximum(rate_dps, -act.rate), act.rate)
    stopped = ((pos_deg >= act.hi) & (pos_dot > 0.0)) | ((pos_deg <= act.lo) & (pos_dot < 0.0))
    pos_dot = np.where(stopped, 0.0, pos_dot)
    return pos_dot, rate_dot
