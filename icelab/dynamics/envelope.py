"""The loss-of-control test: where a flown state has left what the plant model can fly.

One law: `loss_code` (compiled) is the test both engines run after every step; the readable loop
(icelab.sim.loop.loss_of_control) formats its message from the code.
"""

from __future__ import annotations

import numpy as np

from icelab.aero.kernels import njit
from icelab.layout import X
from icelab.units import RAD2DEG

# loss_code's codes, in the order the tests run (0: healthy)
HEALTHY, NON_FINITE, ALPHA_OUT, BETA_OUT, RATE_OUT, V_OR_H_OUT = range(6)


@njit(cache=True)
def loss_code(x, alpha_lo_deg, alpha_hi_deg, beta_lo_deg, beta_hi_deg, max_rate_rps):
    """HEALTHY while the state x (icelab.layout.STATE) is healthy, else the first failing test: a non-finite
    state, alpha or beta outside the aero table's envelope, a body rate beyond max_rate_rps, airspeed or
    altitude non-positive."""
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return NON_FINITE
    alpha, beta = x[X.alpha_rad] * RAD2DEG, x[X.beta_rad] * RAD2DEG
    if not (alpha_lo_deg <= alpha <= alpha_hi_deg):
        return ALPHA_OUT
    if not (beta_lo_deg <= beta <= beta_hi_deg):
        return BETA_OUT
    if max(abs(x[X.p_rps]), abs(x[X.q_rps]), abs(x[X.r_rps])) > max_rate_rps:
        return RATE_OUT
    if x[X.V_fps] <= 0.0 or x[X.h_ft] < 0.0:
        return V_OR_H_OUT
    return HEALTHY
