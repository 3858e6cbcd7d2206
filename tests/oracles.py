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
