"""Second-order actuators with position and rate limits (paper section 5).

Each actuator realises gain/((s+a)(s+b)) as  pos'' + (a+b) pos' + a b pos = gain * u,
with u the command clipped to the position limits, pos' = the rate state clipped to the rate limit,
the rate state held when it sits at its limit (no wind-up), and a hard stop at the position limits.
Both poles are real, so a step never overshoots. Units: deg, deg/s.

One law: `actuator_rates` (compiled, over the state layout icelab.layout.STATE and the plant's parameter
layout icelab.layout.PLANT) is called by both engines; `actuator_derivative` is its adapter for
ActuatorArrays. The numpy formulation is kept as an independent oracle in tests/oracles.py.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit  # a core dependency: the compiled laws are never run as plain Python

from icelab import layout, schema
from icelab.aircraft.params import Actuators

PL, X = layout.PLANT.at, layout.STATE.at
# ActuatorArrays' fields -> the plant layout's (the remaining plant fields are not the actuators')
ACT_FIELDS = {"a": "act_a", "b": "act_b", "gain": "act_gain", "lo": "act_lo_deg", "hi": "act_hi_deg",
              "rate": "act_rate_dps"}  # fmt: skip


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

    @cached_property
    def prm(self) -> np.ndarray:
        """A plant parameter vector (icelab.layout.PLANT) holding these actuators (the other fields NaN)."""
        out = np.full(layout.PLANT.size, np.nan)
        for f, name in ACT_FIELDS.items():
            v, o = getattr(self, f), getattr(layout.PLANT.at, name)
            out[o : o + len(v)] = v  # the first n of the NE slots
        return out


@njit(cache=True)
def actuator_rates(x, u, prm, out):
    """(pos_dot, rate_dot) of every actuator at the state x under the command u (deg) into out's actuator
    fields (prm: icelab.layout.PLANT). The n = len(u) effectors' positions follow the rigid states, their rates
    follow the positions (icelab.layout.STATE for the ICE's NE; another aircraft's state is 12 + 2 n long)."""
    n = u.shape[0]
    for i in range(n):
        a, b, gain = prm[PL.act_a + i], prm[PL.act_b + i], prm[PL.act_gain + i]
        lo, hi, rl = prm[PL.act_lo_deg + i], prm[PL.act_hi_deg + i], prm[PL.act_rate_dps + i]
        pos, rate = x[X.act_pos_deg + i], x[X.act_pos_deg + n + i]
        uc = min(max(u[i], lo), hi)
        rd = gain * uc - a * b * pos - (a + b) * rate
        if (rate >= rl and rd > 0.0) or (rate <= -rl and rd < 0.0):
            rd = 0.0
        pd = min(max(rate, -rl), rl)
        if (pos >= hi and pd > 0.0) or (pos <= lo and pd < 0.0):
            pd = 0.0
        out[X.act_pos_deg + i] = pd
        out[X.act_pos_deg + n + i] = rd


def actuator_derivative(
    pos_deg: np.ndarray, rate_dps: np.ndarray, cmd_deg: np.ndarray, act: ActuatorArrays
) -> tuple[np.ndarray, np.ndarray]:
    """(pos_dot, rate_dot) of every actuator, by actuator_rates; a pure function."""
    n = len(act.a)
    pos, rate = schema.act_slices(n)
    x = np.zeros(schema.N_RIGID + 2 * n)
    x[pos], x[rate] = pos_deg, rate_dps
    out = np.empty_like(x)
    actuator_rates(x, np.ascontiguousarray(cmd_deg, dtype=float), act.prm, out)
    return out[pos], out[rate]
