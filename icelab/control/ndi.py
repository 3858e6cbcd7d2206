"""NDI attitude loop, eq. (14): x2_c = g1^-1(x1) (x1d_dot - f1(x1)), x1d_dot = K1 (x1_c - x1) + x1_c_dot.

x1 = (mu, alpha, beta) rad. f1 needs chi_dot and gamma_dot; they come from the measured derivative
(meas.xdot, accelerometer-derived, as the paper says of F). K1 (1/s, `controller.ndi.K1_per_s`) sets the
attitude-error bandwidth; the default 2/s sits well below the rate loops (about 10/s), so the
loops separate in time scale. Shared by ADP, proportional and INDIPI.

One law: `rate_command_into` (compiled, numba) is what both engines fly; `rate_command` is its readable entry.
The numpy formulation through icelab.aircraft.kinematics.f1_g1 is its oracle (tests/test_control_oracles.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from icelab.aero.kernels import njit
from icelab.control.base import Measurement, Reference
from icelab.layout import X


@dataclass(frozen=True)
class NDIParams:
    K1_per_s: np.ndarray  # (3,) gains on (mu, alpha, beta) errors


def rate_command(prm: NDIParams, meas: Measurement, ref: Reference) -> np.ndarray:
    """x2_c = (p_c, q_c, r_c), rad/s, eq. (14), by rate_command_into."""
    out = np.empty(3)
    f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
    rate_command_into(f(meas.x), f(meas.xdot), f(ref.x1_c), f(ref.x1_c_dot), f(prm.K1_per_s), out)
    return out


@njit(cache=True)
def rate_command_into(x, xdot, x1c, x1cd, K1, out):
    """NDI eq. (14) into out: x2_c = g1^-1 (x1d_dot - f1) = M x1d_dot + T_vb^T w_v, with M the matrix of eq. (2)
    (g1^-1, written out) and w_v the velocity frame's rate; x1 = (mu, alpha, beta), layout.X1_AXES."""
    al, be, mu, ga = x[X.alpha_rad], x[X.beta_rad], x[X.mu_rad], x[X.gamma_rad]
    chi_dot, ga_dot = xdot[X.chi_rad], xdot[X.gamma_rad]
    ca, sa, cb, sb = math.cos(al), math.sin(al), math.cos(be), math.sin(be)
    cm, sm = math.cos(mu), math.sin(mu)
    wv0, wv1, wv2 = -chi_dot * math.sin(ga), ga_dot, chi_dot * math.cos(ga)
    t0 = ca * cb * wv0 + (-ca * sb * cm + sa * sm) * wv1 + (-ca * sb * sm - sa * cm) * wv2
    t1 = sb * wv0 + cb * cm * wv1 + cb * sm * wv2
    t2 = sa * cb * wv0 + (-sa * sb * cm - ca * sm) * wv1 + (-sa * sb * sm + ca * cm) * wv2
    d0 = K1[0] * (x1c[0] - mu) + x1cd[0]
    d1 = K1[1] * (x1c[1] - al) + x1cd[1]
    d2 = K1[2] * (x1c[2] - be) + x1cd[2]
    out[0] = ca * cb * d0 + sa * d2 + t0
    out[1] = sb * d0 + d1 + t1
    out[2] = sa * cb * d0 - ca * d2 + t2
