"""Rigid-body equations of motion, paper eqs. (1), (2), (5): a pure function.

The EOM never sees a coefficient: it takes the force in the velocity frame (aero + thrust, no gravity),
the body moment and the disturbance, and returns the derivative of the 12 rigid-body states
(layout in icelab.schema).

One law: `rigid_body_rates` (compiled, over icelab.layout.STATE and PLANT) is called by both engines;
`rigid_body_derivative` is its adapter for a mass and an inertia given apart (the JSBSim plant flies it
too). The numpy formulation, over the frame matrices of icelab.aircraft.kinematics, is kept as an
independent oracle in tests/oracles.py.
"""

from __future__ import annotations

import math

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import njit
from icelab.aircraft.kinematics import angle_trig
from icelab.aircraft.params import G0_FPS2

PL, X = layout.PLANT.at, layout.STATE.at


@njit(cache=True)
def rigid_body_rates(x, Fv, Mb, d, prm, out, trig):
    """d/dt of the rigid states of x into out's (both icelab.layout.STATE; the other fields untouched).

    Fv: aero + thrust force in the velocity frame of eq. (3), lbf. Mb: body moment, ft lbf. d: the
    angular-acceleration disturbance on (p, q, r), rad/s^2, eqs. (8), (13). prm: icelab.layout.PLANT (mass,
    g, J, J^-1). trig: angle_trig(x)."""
    m, g = prm[PL.mass_slug], prm[PL.g_fps2]
    V, ga, chi = x[X.V_fps], x[X.gamma_rad], x[X.chi_rad]
    p, q, r = x[X.p_rps], x[X.q_rps], x[X.r_rps]
    sg, cg = math.sin(ga), math.cos(ga)
    # eq. (1) with gravity T_ve G_f = (-M g s_gamma, 0, M g c_gamma) in the velocity frame
    V_dot = Fv[0] / m - g * sg
    chi_dot = Fv[1] / (m * V * cg)
    ga_dot = -Fv[2] / (m * V) - g * cg / V
    wv0, wv1, wv2 = -chi_dot * sg, ga_dot, chi_dot * cg  # the velocity frame's rate, velocity axes
    ca, sa, cb, sb, cm, sm = trig
    # eq. (2): body rates relative to the velocity frame, w - T_vb^T w_v (columns of T_vb)
    t0 = ca * cb * wv0 + (-ca * sb * cm + sa * sm) * wv1 + (-ca * sb * sm - sa * cm) * wv2
    t1 = sb * wv0 + cb * cm * wv1 + cb * sm * wv2
    t2 = sa * cb * wv0 + (-sa * sb * cm - ca * sm) * wv1 + (-sa * sb * sm + ca * cm) * wv2
    w0, w1, w2 = p - t0, q - t1, r - t2
    # solve [[ca cb, 0, sa], [sb, 1, 0], [sa cb, 0, -ca]] (mu_dot, al_dot, be_dot) = w
    mu_dot = (ca * w0 + sa * w2) / cb
    be_dot = sa * w0 - ca * w2
    al_dot = w1 - sb * mu_dot
    # eq. (5): J^-1 (M - w x J w) + d, the disturbance of eq. (8)
    J = prm[PL.J_slugft2 : PL.J_slugft2 + 9]
    Ji = prm[PL.J_inv : PL.J_inv + 9]
    h0 = J[0] * p + J[1] * q + J[2] * r
    h1 = J[3] * p + J[4] * q + J[5] * r
    h2 = J[6] * p + J[7] * q + J[8] * r
    e0 = Mb[0] - (q * h2 - r * h1)
    e1 = Mb[1] - (r * h0 - p * h2)
    e2 = Mb[2] - (p * h1 - q * h0)
    out[X.V_fps], out[X.alpha_rad], out[X.beta_rad] = V_dot, al_dot, be_dot
    out[X.mu_rad], out[X.gamma_rad], out[X.chi_rad] = mu_dot, ga_dot, chi_dot
    out[X.p_rps] = Ji[0] * e0 + Ji[1] * e1 + Ji[2] * e2 + d[0]
    out[X.q_rps] = Ji[3] * e0 + Ji[4] * e1 + Ji[5] * e2 + d[1]
    out[X.r_rps] = Ji[6] * e0 + Ji[7] * e1 + Ji[8] * e2 + d[2]
    out[X.north_ft] = V * cg * math.cos(chi)
    out[X.east_ft] = V * cg * math.sin(chi)
    out[X.h_ft] = V * sg


def rigid_body_derivative(
    xr: np.ndarray,
    F_v: np.ndarray,
    M_b: np.ndarray,
    d_rps2: np.ndarray,
    mass_slug: float,
    J: np.ndarray,
    J_inv: np.ndarray,
) -> np.ndarray:
    """d/dt of (V, alpha, beta, mu, gamma, chi, p, q, r, north, east, h), by rigid_body_rates.

    F_v: aero + thrust force in the velocity frame of eq. (3), lbf. M_b: body moment, ft lbf.
    d_rps2: angular-acceleration disturbance on (p, q, r), rad/s^2, eqs. (8), (13).
    """
    prm = np.full(layout.PLANT.size, np.nan)
    prm[PL.mass_slug], prm[PL.g_fps2] = mass_slug, G0_FPS2
    prm[layout.PLANT.slice("J_slugft2")] = np.asarray(J, dtype=float).ravel()
    prm[layout.PLANT.slice("J_inv")] = np.asarray(J_inv, dtype=float).ravel()
    xr = np.ascontiguousarray(xr[: schema.N_RIGID], dtype=float)
    out = np.empty(schema.N_RIGID)
    vec = lambda v: np.ascontiguousarray(v, dtype=float)  # noqa: E731
    rigid_body_rates(xr, vec(F_v), vec(M_b), vec(d_rps2), prm, out, angle_trig(xr))
    return out
