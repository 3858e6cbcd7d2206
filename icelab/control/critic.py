"""A plant-agnostic critic-only ADP learner: the critic NN and update law of He et al., eqs. (26)-(39).

The critic approximates the value as V(z) = W^T Psi(z), eq. (28), on a polynomial basis Psi in some
coordinates z (the ADP rate loop uses z = e = x2 - x2_d; the Riccati test uses the plant state). Given a
*model* of z_dot under the policy's own input, the regressor Y (eq. 32) and the cost Lambda (eq. 31) feed the
filter (eq. 34) and the update law (eqs. 37-39).

Integration (the update is stiff: its rate is K * lambda(P)). Over one step h, Y and Lambda are held. Then
- P and Q are advanced exactly: P(h) = e^{-kh} P(0) + (1 - e^{-kh})/k * Y Y^T, likewise Q with Y Lambda;
- W_dot = -K (Q + P W) is advanced exactly with P and Q frozen at their step averages (P0+P1)/2, (Q0+Q1)/2
  (second-order accurate in the variation of P). With K = diag(kappa), u = K^{-1/2} W satisfies
  u_dot = -K^{1/2} Q - S u, S = K^{1/2} P K^{1/2} symmetric PSD. In S's eigenbasis
  c_i(h) = c_i(0) e^{-s_i h} - b_i h phi(s_i h), phi(x) = -expm1(-x)/x (phi -> 1 as x -> 0),
  which is exact, unconditionally stable and finite for s_i -> 0 (no excitation: W stays put). The fast engine
  sums the same u(h) = e^{-S h} u(0) - h phi(S h) K^{1/2} Q as a power series where ||S h|| is small
  (icelab.fast.control_nb.critic_series_nb): equal to rounding, without the eigen-decomposition.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


@dataclass(frozen=True)
class PolynomialBasis:
    """Psi_j(z) = prod_i z_i^exponents[j, i]. exponents: (l, n) non-negative ints."""

    exponents: np.ndarray

    @property
    def n_features(self) -> int:
        return self.exponents.shape[0]

    @property
    def n_vars(self) -> int:
        return self.exponents.shape[1]

    def psi(self, z: np.ndarray) -> np.ndarray:
        """Psi(z), shape (l,)."""
        return np.prod(np.power(z[None, :], self.exponents), axis=1)

    def grad(self, z: np.ndarray) -> np.ndarray:
        """nabla Psi = d Psi^T / d z, shape (n, l) (the paper's convention, eq. 27)."""
        E = self.exponents
        out = np.zeros((self.n_vars, self.n_features))
        for i in range(self.n_vars):
            Ei = E.copy()
            has = Ei[:, i] > 0
            Ei[has, i] -= 1
            out[i] = np.where(has, E[:, i] * np.prod(np.power(z[None, :], Ei), axis=1), 0.0)
        return out


def quadratic_basis(n: int) -> PolynomialBasis:
    """[z_1^2, ..., z_n^2, z_1 z_2, z_1 z_3, ..., z_{n-1} z_n]; n = 2: W = [P11, P22, 2 P12]."""
    rows = [tuple(2 if k == i else 0 for k in range(n)) for i in range(n)]
    rows += [tuple(1 if k in (i, j) else 0 for k in range(n)) for i in range(n) for j in range(i + 1, n)]
    return PolynomialBasis(np.array(rows, dtype=int))


# The paper's activation vector (section 5): [e1^2, e2^2, e3^2, e1^2 e2, e1 e2 e3, e3^2 e2, e2^2 e3].
PAPER_BASIS = PolynomialBasis(
    np.array([[2, 0, 0], [0, 2, 0], [0, 0, 2], [2, 1, 0], [1, 1, 1], [0, 1, 2], [0, 2, 1]], dtype=int)
)


def regressor(basis: PolynomialBasis, z: np.ndarray, z_dot_model: np.ndarray, v: float) -> np.ndarray:
    """Y = -v Psi(z) + nabla Psi^T z_dot, eq. (32), with z_dot from the model under the policy's own input."""
    return -v * basis.psi(z) + basis.grad(z).T @ z_dot_model


def running_cost(z: np.ndarray, Qz: np.ndarray, delta: np.ndarray, R: np.ndarray, delta_bar: np.ndarray) -> float:
    """Lambda = delta_bar^T R delta_bar + z^T Q z + delta^T R delta, eq. (31) (= X^T Q_T X for z = e)."""
    return float(delta_bar @ R @ delta_bar + z @ Qz @ z + delta @ R @ delta)


def policy(basis: PolynomialBasis, z: np.ndarray, W: np.ndarray, G_delta: np.ndarray, R_inv: np.ndarray):
    """delta = -1/2 R^-1 G_delta^T nabla Psi W, eq. (29). G_delta = d z_dot / d delta, shape (n, m)."""
    return -0.5 * R_inv @ (G_delta.T @ (basis.grad(z) @ W))


class CriticState(NamedTuple):
    """Filter states P (l, l), Q (l,) of eq. (34) and the weights W (l,)."""

    P: np.ndarray
    Q: np.ndarray
    W: np.ndarray


@dataclass(frozen=True)
class CriticParams:
    """k: filter constant, 1/s (eq. 34). K_diag: diagonal of the learning gain K (eq. 39). h: step, s."""

    k_per_s: float
    K_diag: np.ndarray
    h_s: float


def critic_init(W0: np.ndarray) -> CriticState:
    l = len(W0)
    return CriticState(P=np.zeros((l, l)), Q=np.zeros(l), W=np.asarray(W0, dtype=float).copy())


def _phi(x: np.ndarray) -> np.ndarray:
    """(1 - e^-x)/x, finite at x = 0 (value 1)."""
    small = np.abs(x) < 1e-8
    xs = np.where(small, 1.0, x)
    return np.where(small, 1.0 - 0.5 * x, -np.expm1(-xs) / xs)


def critic_step(st: CriticState, Y: np.ndarray, Lam: float, prm: CriticParams) -> tuple[CriticState, np.ndarray]:
    """Advance (P, Q, W) over one step with Y and Lambda held (see module doc). -> (state, W_dot)."""
    h, k = prm.h_s, prm.k_per_s
    decay = np.exp(-k * h)
    gain = h * _phi(np.array(k * h))
    P1 = decay * st.P + gain * np.outer(Y, Y)
    Q1 = decay * st.Q + gain * Y * Lam
    Pm, Qm = 0.5 * (st.P + P1), 0.5 * (st.Q + Q1)
    sk = np.sqrt(prm.K_diag)
    S = sk[:, None] * Pm * sk[None, :]
    s, Vec = np.linalg.eigh(0.5 * (S + S.T))
    s = np.maximum(s, 0.0)
    c = Vec.T @ (st.W / sk)
    b = Vec.T @ (sk * Qm)
    c1 = c * np.exp(-s * h) - b * h * _phi(s * h)
    W1 = sk * (Vec @ c1)
    W_dot = -prm.K_diag * (Q1 + P1 @ W1)
    return CriticState(P=P1, Q=Q1, W=W1), W_dot


def lambda_min(P: np.ndarray) -> float:
    """Smallest eigenvalue of the (symmetric) filter matrix P."""
    return float(np.linalg.eigvalsh(0.5 * (P + P.T))[0])


def normalised(P: np.ndarray) -> np.ndarray:
    """D^-1/2 P D^-1/2 with D = diag(P), the scale-free filter matrix (0 in rows whose diagonal is 0)."""
    d = np.diag(P)
    s = np.where(d > 0, 1.0 / np.sqrt(np.where(d > 0, d, 1.0)), 0.0)
    return s[:, None] * P * s[None, :]
