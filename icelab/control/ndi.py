"""NDI attitude loop, eq. (14): x2_c = g1^-1(x1) (x1d_dot - f1(x1)), x1d_dot = K1 (x1_c - x1) + x1_c_dot.

x1 = (mu, alpha, beta) rad. f1 needs chi_dot and gamma_dot; they come from the measured derivative
(meas.xdot, accelerometer-derived, as the paper says of F). K1 (1/s, `controller.ndi.K1_per_s`) sets the
attitude-error bandwidth; the default 2/s sits well below the rate loops (about 10/s), so the
loops separate in time scale. Shared by ADP, proportional and INDIPI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from icelab import schema
from icelab.aircraft.kinematics import f1_g1
from icelab.control.base import Measurement, Reference

I_ALPHA, I_BETA, I_MU = schema.IDX["alpha_rad"], schema.IDX["beta_rad"], schema.IDX["mu_rad"]
I_GAMMA, I_CHI = schema.IDX["gamma_rad"], schema.IDX["chi_rad"]


@dataclass(frozen=True)
class NDIParams:
    K1_per_s: np.ndarray  # (3,) gains on (mu, alpha, beta) errors


def attitude_of(x: np.ndarray) -> np.ndarray:
    """x1 = (mu, alpha, beta), rad."""
    return np.array([x[I_MU], x[I_ALPHA], x[I_BETA]])


def rate_command(prm: NDIParams, meas: Measurement, ref: Reference) -> np.ndarray:
    """x2_c = (p_c, q_c, r_c), rad/s, eq. (14)."""
    x, xd = meas.x, meas.xdot
    f1, g1 = f1_g1(x[I_ALPHA], x[I_BETA], x[I_MU], x[I_GAMMA], xd[I_CHI], xd[I_GAMMA])
    x1d_dot = prm.K1_per_s * (ref.x1_c - attitude_of(x)) + ref.x1_c_dot
    return np.linalg.solve(g1, x1d_dot - f1)
