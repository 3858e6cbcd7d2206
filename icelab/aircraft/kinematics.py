"""Frame transformations and the attitude kinematics of the paper, eqs. (2)-(4), (9), (10).

Angles in rad. x1 = (mu, alpha, beta) throughout, as in the paper. The matrices below are the readable
statement (the NDI outer loop's f1, g1 use them); the compiled plant laws (icelab.dynamics.eom,
icelab.dynamics.plant) write the same products out over `angle_trig`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit  # a core dependency: the compiled laws are never run as plain Python

from icelab.layout import X


@njit(cache=True, inline="always")
def angle_trig(x):
    """(cos, sin) of alpha, beta and mu at the state x (icelab.layout.STATE): (ca, sa, cb, sb, cm, sm)."""
    al, be, mu = x[X.alpha_rad], x[X.beta_rad], x[X.mu_rad]
    return math.cos(al), math.sin(al), math.cos(be), math.sin(be), math.cos(mu), math.sin(mu)


def body_to_wind(alpha: float, beta: float) -> np.ndarray:
    """T_wb: body-axis vector -> wind axes (rows are the wind axes in body coordinates)."""
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    return np.array([[ca * cb, sb, sa * cb], [-ca * sb, cb, -sa * sb], [-sa, 0.0, ca]])


def body_to_velocity(alpha: float, beta: float, mu: float) -> np.ndarray:
    """T_vb of eq. (3): body-axis vector -> velocity (flight-path) frame."""
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    cm, sm = np.cos(mu), np.sin(mu)
    return np.array(
        [
            [ca * cb, sb, sa * cb],
            [-ca * sb * cm + sa * sm, cb * cm, -sa * sb * cm - ca * sm],
            [-ca * sb * sm - sa * cm, cb * sm, -sa * sb * sm + ca * cm],
        ]
    )


def wind_rate_matrix(alpha: float, beta: float) -> np.ndarray:
    """The matrix of eq. (2): body rates relative to the velocity frame = this @ (mu_dot, alpha_dot, beta_dot)."""
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    return np.array([[ca * cb, 0.0, sa], [sb, 1.0, 0.0], [sa * cb, 0.0, -ca]])


def velocity_frame_rate(gamma: float, chi_dot: float, gamma_dot: float) -> np.ndarray:
    """Angular rate of the velocity frame w.r.t. earth, in velocity axes.

    (-chi_dot s_gamma, gamma_dot, chi_dot c_gamma).
    """
    return np.array([-chi_dot * np.sin(gamma), gamma_dot, chi_dot * np.cos(gamma)])


def f1_g1(
    alpha: float, beta: float, mu: float, gamma: float, chi_dot: float, gamma_dot: float
) -> tuple[np.ndarray, np.ndarray]:
    """f1(x1) of eq. (9) and g1(x1) of eq. (10), so that x1_dot = f1 + g1 @ (p, q, r).

    We read the paper's T_bv^T as the velocity-to-body rotation T_vb^T (see docs/interpretation.md).
    """
    g1 = np.linalg.inv(wind_rate_matrix(alpha, beta))
    w_v = velocity_frame_rate(gamma, chi_dot, gamma_dot)
    f1 = -g1 @ (body_to_velocity(alpha, beta, mu).T @ w_v)
    return f1, g1
