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
