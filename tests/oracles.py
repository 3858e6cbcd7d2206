"""Independent oracles of per-step laws: numpy formulations written apart from the compiled law (icelab's
one definition), for tests to hold it to. Not imported by icelab."""

from __future__ import annotations

import numpy as np

from icelab.control.critic import CriticParams, CriticState


def phi(x: np.ndarray) -> np.ndarray:
    """(1 - e^-x)/x, finite at x = 0 (value 1)."""
    small = np.abs(x) < 1e-8
    xs = np.where(small, 1.0, x)
    return np.where(small, 1.0 - 0.5 * x, -np.expm1(-xs) / xs)


def psi(exponents: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Psi_j(z) = prod_i z_i^E[j, i] by broadcasting."""
    return np.prod(np.power(z[None, :], exponents), axis=1)


def grad(exponents: np.ndarray, z: np.ndarray) -> np.ndarray:
    """d Psi_j / d z_i, shape (n, l), by lowering one exponent at a time."""
    E = np.asarray(exponents)
    out = np.zeros((E.shape[1], E.shape[0]))
    for i in range(E.shape[1]):
        Ei = E.copy()
        has = Ei[:, i] > 0
        Ei[has, i] -= 1
        out[i] = np.where(has, E[:, i] * np.prod(np.power(z[None, :], Ei), axis=1), 0.0)
    return out


def critic_step(st: CriticState, Y: np.ndarray, Lam: float, prm: CriticParams) -> tuple[CriticState, np.ndarray]:
    """The critic step of icelab.control.critic (exact filter; W with P, Q at their step averages) in S's
    eigenbasis with numpy's eigh: no power series, no loops."""
    h, k = prm.h_s, prm.k_per_s
    decay = np.exp(-k * h)
    gain = h * phi(np.array(k * h))
    P1 = decay * st.P + gain * np.outer(Y, Y)
    Q1 = decay * st.Q + gain * Y * Lam
    Pm, Qm = 0.5 * (st.P + P1), 0.5 * (st.Q + Q1)
    sk = np.sqrt(np.broadcast_to(prm.K_diag, Y.shape))
    S = sk[:, None] * Pm * sk[None, :]
    s, Vec = np.linalg.eigh(0.5 * (S + S.T))
    s = np.maximum(s, 0.0)
    c = Vec.T @ (st.W / sk)
    b = Vec.T @ (sk * Qm)
    c1 = c * np.exp(-s * h) - b * h * phi(s * h)
    W1 = sk * (Vec @ c1)
    return CriticState(P=P1, Q=Q1, W=W1), -sk * sk * (Q1 + P1 @ W1)


def rate_command(K1, x, xdot, x1_c, x1_c_dot):
    """NDI eq. (14) by numpy: solve g1 x2_c = x1d_dot - f1, f1 and g1 from icelab.aircraft.kinematics."""
    from icelab.aircraft.kinematics import f1_g1
    from icelab.layout import X

    f1, g1 = f1_g1(x[X.alpha_rad], x[X.beta_rad], x[X.mu_rad], x[X.gamma_rad], xdot[X.chi_rad], xdot[X.gamma_rad])
    x1 = np.array([x[X.mu_rad], x[X.alpha_rad], x[X.beta_rad]])
    return np.linalg.solve(g1, K1 * (x1_c - x1) + x1_c_dot - f1)


def rpi_allocate(B, d_nu, delta0, box, R):
    """Redistributed pseudo-inverse by numpy: Delta = S (B S)^+ r over the free effectors, S = R^-1/2; the ones
    leaving the box are clipped and fixed, the rest of the moment redistributed, until none leaves."""
    lo, hi = box
    s = 1.0 / np.sqrt(R)
    delta = np.array(delta0, dtype=float)
    fixed = np.zeros(B.shape[1], dtype=bool)
    while not fixed.all():
        free = np.flatnonzero(~fixed)
        r = d_nu - B[:, fixed] @ (delta[fixed] - delta0[fixed])
        cand = delta0[free] + s[free] * (np.linalg.pinv(B[:, free] * s[free], rcond=1e-10) @ r)
        out = (cand < lo[free]) | (cand > hi[free])
        delta[free] = np.clip(cand, lo[free], hi[free])
        if not out.any():
            break
        fixed[free[out]] = True
    return delta


def adp_step(prm, st, x, x2_c, g2_pos, G_deg, plant):
    """One ADP step (eqs. 16, 29, 31, 32 and the critic step above) by numpy from a started state
    st = (x2_d, P, Q, W, K), policy regressor input: -> (command, e, e_dot, Lambda, (x2_d, P, Q, W))."""
    x2_d, P, Q, W, K = st
    x2, pos = x[6:9], x[12:23]
    G_u = G_deg / prm.unit_per_deg
    e = x2 - x2_d
    delta_u = -0.5 / prm.R_diag * (G_u.T @ (grad(prm.basis.exponents, e) @ W))
    total = prm.delta_origin_deg + delta_u / prm.unit_per_deg
    cmd = np.clip(total, prm.lo_deg, prm.hi_deg)
    f2 = -plant.J_inv @ np.cross(x2, plant.J @ x2)
    e_dot = f2 + g2_pos + G_deg @ (total - pos) - prm.lam_per_s * (x2_c - x2)
    R = prm.R_diag
    Lam = prm.delta_bar @ (R * prm.delta_bar) + e @ (prm.Q_diag * e) + delta_u @ (R * delta_u)
    Y = -prm.v_per_s * psi(prm.basis.exponents, e) + grad(prm.basis.exponents, e).T @ e_dot
    crit, _ = critic_step(CriticState(P, Q, W), Y, Lam, CriticParams(prm.critic.k_per_s, K, prm.critic.h_s))
    x2_d1 = x2_d + prm.critic.h_s * prm.lam_per_s * (x2_c - x2)
    return cmd, e, e_dot, Lam, (x2_d1, *crit)


def adp_first(prm, x, G_deg):
    """The first step's W0 (Remark 8's bandwidth rule on W0[0:3]) and x2_d = x2 - e0 by numpy (lstsq):
    -> (W0, x2_d)."""
    G_u = G_deg / prm.unit_per_deg
    W0 = np.array(prm.W0, dtype=float)
    if prm.W0_bandwidth_rps > 0:
        W0[:3] = prm.W0_bandwidth_rps / np.sum(G_u * G_u / prm.R_diag[None, :], axis=1)
    target = (x[12:23] - prm.delta_origin_deg) * prm.unit_per_deg
    A = -G_u @ (G_u.T / prm.R_diag[:, None]) @ np.diag(W0[:3])
    e0 = np.linalg.lstsq(A, G_u @ target, rcond=None)[0] if np.any(target != 0) else np.zeros(3)
    return W0, x[6:9] - e0


# The plant: the numpy formulation the readable engine flew before its laws were compiled (icelab.aircraft,
# icelab.dynamics), over the frame matrices of icelab.aircraft.kinematics and plain numpy. The state's fields
# are read by position as icelab.schema lists them (V, alpha, beta, mu, gamma, chi, p, q, r, north, east, h,
# then the actuator positions and rates), not through icelab.layout, so a wrong offset there shows here.


def density_slugft3(h_ft: float) -> float:
    """ISA density: the troposphere's polytrope T = T0 - L h (rho ~ T^4.2559), then isothermal above the
    tropopause (scale height 20806 ft)."""
    from icelab.aircraft.atmosphere import H_TROPOPAUSE_FT as h_tp
    from icelab.aircraft.atmosphere import LAPSE_R_PER_FT as L
    from icelab.aircraft.atmosphere import RHO0_SLUGFT3 as rho0
    from icelab.aircraft.atmosphere import T0_R as T0

    if h_ft <= h_tp:
        return rho0 * ((T0 - L * h_ft) / T0) ** 4.2559
    return rho0 * ((T0 - L * h_tp) / T0) ** 4.2559 * np.exp(-(h_ft - h_tp) / 20806.0)


def actuator_derivative(pos, rate, cmd, act) -> tuple[np.ndarray, np.ndarray]:
    """(pos_dot, rate_dot): gain u - a b pos - (a + b) rate with u clipped to the limits, the rate held at its
    limit, a hard stop at the position limits (act: icelab.aircraft.actuators.ActuatorArrays)."""
    u = np.minimum(np.maximum(cmd, act.lo), act.hi)
    rate_dot = act.gain * u - act.a * act.b * pos - (act.a + act.b) * rate
    held = ((rate >= act.rate) & (rate_dot > 0.0)) | ((rate <= -act.rate) & (rate_dot < 0.0))
    rate_dot = np.where(held, 0.0, rate_dot)
    pos_dot = np.minimum(np.maximum(rate, -act.rate), act.rate)
    stopped = ((pos >= act.hi) & (pos_dot > 0.0)) | ((pos <= act.lo) & (pos_dot < 0.0))
    return np.where(stopped, 0.0, pos_dot), rate_dot


def rigid_body_derivative(xr, F_v, M_b, d, mass, J, J_inv) -> np.ndarray:
    """Eqs. (1), (2), (5) with the frame matrices and a linear solve: d/dt of the 12 rigid states."""
    from icelab.aircraft.kinematics import body_to_velocity, velocity_frame_rate, wind_rate_matrix
    from icelab.aircraft.params import G0_FPS2 as g

    V, alpha, beta, mu, gamma, chi = xr[:6]
    w = np.asarray(xr[6:9])
    sg, cg = np.sin(gamma), np.cos(gamma)
    V_dot = F_v[0] / mass - g * sg
    chi_dot = F_v[1] / (mass * V * cg)
    gamma_dot = -F_v[2] / (mass * V) - g * cg / V
    w_rel = w - body_to_velocity(alpha, beta, mu).T @ velocity_frame_rate(gamma, chi_dot, gamma_dot)
    mu_dot, alpha_dot, beta_dot = np.linalg.solve(wind_rate_matrix(alpha, beta), w_rel)
    w_dot = J_inv @ (M_b - np.cross(w, J @ w)) + d
    pos = V * np.array([cg * np.cos(chi), cg * np.sin(chi), sg])
    return np.concatenate([[V_dot, alpha_dot, beta_dot, mu_dot, gamma_dot, chi_dot], w_dot, pos])


def forces_moments(x, C, thrust, plant) -> tuple[np.ndarray, np.ndarray]:
    """(F_v, M_b) from the coefficients C at x: wind-axis (-D, Y, -L) to body, thrust on body x, to the
    velocity frame; moments q S (b, c, b) (Cl, Cm, Cn)."""
    from icelab.aircraft.kinematics import body_to_velocity, body_to_wind

    alpha, beta, mu, V, h = x[1], x[2], x[3], x[0], x[11]
    qS = 0.5 * density_slugft3(h) * V * V * plant.ac.mg.S_ft2
    F_b = body_to_wind(alpha, beta).T @ (qS * np.array([-C[1], C[2], -C[0]]))
    F_b[0] += thrust
    return body_to_velocity(alpha, beta, mu) @ F_b, qS * plant.ref_len_ft * np.asarray(C[3:6])


def plant_derivative(x, u, thrust, d, plant) -> np.ndarray:
    """d/dt of the whole plant state: the aero model's coefficients at x (angles deg, p b / 2V ...), then the
    forces, the EOM and the actuators above."""
    V, b, c = x[0], plant.ac.mg.span_ft, plant.ac.mg.mac_ft
    n = len(plant.act.a)
    pos, rate = x[12 : 12 + n], x[12 + n : 12 + 2 * n]
    C = plant.aero.coefficients(np.degrees(x[1]), np.degrees(x[2]), pos, x[6] * b / (2 * V), x[7] * c / (2 * V),
                                x[8] * b / (2 * V))  # fmt: skip
    F_v, M_b = forces_moments(x, C, thrust, plant)
    rigid = rigid_body_derivative(x[:12], F_v, M_b, d, plant.mass_slug, plant.J, plant.J_inv)
    return np.concatenate([rigid, *actuator_derivative(pos, rate, u, plant.act)])


def moment_model(x, delta, aero, plant) -> tuple[np.ndarray, np.ndarray]:
    """(g2 = J^-1 q S (b, c, b) (Cl, Cm, Cn), its Jacobian in the deflections) from the aero model at x, delta."""
    V, b, c = x[0], plant.ac.mg.span_ft, plant.ac.mg.mac_ft
    C, dC = aero.coefficients_and_jacobian(np.degrees(x[1]), np.degrees(x[2]), delta, x[6] * b / (2 * V),
                                           x[7] * c / (2 * V), x[8] * b / (2 * V))  # fmt: skip
    scale = 0.5 * density_slugft3(x[11]) * V * V * plant.ac.mg.S_ft2 * plant.ref_len_ft
    return plant.J_inv @ (scale * C[3:6]), plant.J_inv @ (scale[:, None] * dC[3:6, :])
