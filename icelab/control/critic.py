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
  which is exact, unconditionally stable and finite for s_i -> 0 (no excitation: W stays put). Where ||S h||
  is small the same u(h) = e^{-S h} u(0) - h phi(S h) K^{1/2} Q is summed as a power series (weight_series):
  equal to rounding, without the eigen-decomposition.

One law: the per-step functions (psi_grad, regressor_into, running_cost_diag, filter_coefficients, filter_step,
critic_update, lambda_min_sym)
are compiled and called by both engines (icelab.fast flies them inside its fused loop; the readable
ADPController and the wrappers below call them from Python; `.py_func` steps through them in a debugger).
The numpy formulation of the step is kept as an independent oracle in tests/oracles.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from icelab.aero.kernels import njit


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

    def psi_grad(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Psi(z) (l,), nabla Psi = d Psi^T / d z (n, l), the paper's convention, eq. 27), by psi_grad."""
        psi, grad = np.empty(self.n_features), np.empty((self.n_vars, self.n_features))
        E = np.ascontiguousarray(self.exponents, dtype=np.int64)
        psi_grad(E, np.ascontiguousarray(z, dtype=float), psi, grad)
        return psi, grad

    def psi(self, z: np.ndarray) -> np.ndarray:
        """Psi(z), shape (l,)."""
        return self.psi_grad(z)[0]

    def grad(self, z: np.ndarray) -> np.ndarray:
        """nabla Psi, shape (n, l)."""
        return self.psi_grad(z)[1]


def quadratic_basis(n: int) -> PolynomialBasis:
    """[z_1^2, ..., z_n^2, z_1 z_2, z_1 z_3, ..., z_{n-1} z_n]; n = 2: W = [P11, P22, 2 P12]."""
    rows = [tuple(2 if k == i else 0 for k in range(n)) for i in range(n)]
    rows += [tuple(1 if k in (i, j) else 0 for k in range(n)) for i in range(n) for j in range(i + 1, n)]
    return PolynomialBasis(np.array(rows, dtype=int))


# The paper's activation vector (section 5): [e1^2, e2^2, e3^2, e1^2 e2, e1 e2 e3, e3^2 e2, e2^2 e3].
PAPER_BASIS = PolynomialBasis(
    np.array([[2, 0, 0], [0, 2, 0], [0, 0, 2], [2, 1, 0], [1, 1, 1], [0, 1, 2], [0, 2, 1]], dtype=int)
)


def paper_basis(bias_neuron: bool = False) -> PolynomialBasis:
    """The paper's basis; with the ablation's constant activation Psi_8 = 1 appended when ``bias_neuron``."""
    if not bias_neuron:
        return PAPER_BASIS
    return PolynomialBasis(np.vstack([PAPER_BASIS.exponents, np.zeros((1, 3), dtype=int)]))


def regressor(basis: PolynomialBasis, z: np.ndarray, z_dot_model: np.ndarray, v: float) -> np.ndarray:
    """Y = -v Psi(z) + nabla Psi^T z_dot, eq. (32), with z_dot from the model under the policy's own input."""
    psi, grad = basis.psi_grad(z)
    Y = np.empty(basis.n_features)
    regressor_into(psi, grad, np.ascontiguousarray(z_dot_model, dtype=float), float(v), Y)
    return Y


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


@njit(cache=True)
def phi(x):
    """(1 - e^-x)/x, finite at x = 0 (value 1)."""
    return 1.0 - 0.5 * x if abs(x) < 1e-8 else -math.expm1(-x) / x


@njit(cache=True)
def psi_grad(E, z, psi, grad):
    """Psi_j(z) = prod_i z_i^E[j, i] into psi (l,) and grad[i, j] = d Psi_j / d z_i into grad (n, l), eq. (27)."""
    nv = E.shape[1]
    for j in range(E.shape[0]):
        p = 1.0
        for i in range(nv):
            p *= z[i] ** E[j, i]
        psi[j] = p
        for i in range(nv):
            if E[j, i] > 0:
                g = float(E[j, i])
                for k in range(nv):
                    g *= z[k] ** (E[j, k] - 1 if k == i else E[j, k])
                grad[i, j] = g
            else:
                grad[i, j] = 0.0


@njit(cache=True)
def regressor_into(psi, grad, z_dot, v, Y):
    """Y = -v Psi + nabla Psi^T z_dot, eq. (32), into Y (l,)."""
    for j in range(psi.shape[0]):
        acc = 0.0
        for i in range(grad.shape[0]):
            acc += grad[i, j] * z_dot[i]
        Y[j] = -v * psi[j] + acc


@njit(cache=True)
def running_cost_diag(z, Q_diag, delta, R_diag, delta_bar):
    """Lambda = delta_bar^T R delta_bar + z^T Q z + delta^T R delta, eq. (31), for diagonal Q and R."""
    lam = 0.0
    for j in range(delta.shape[0]):
        lam += delta_bar[j] * R_diag[j] * delta_bar[j]
    for i in range(z.shape[0]):
        lam += z[i] * Q_diag[i] * z[i]
    for j in range(delta.shape[0]):
        lam += delta[j] * R_diag[j] * delta[j]
    return lam


@njit(cache=True)
def critic_work(nw):
    """Scratch arrays of critic_update for nw weights: S (nw, nw), qm, c1, sk, y, r (nw,)."""
    return np.empty((nw, nw)), np.empty(nw), np.empty(nw), np.empty(nw), np.empty(nw), np.empty(nw)


@njit(cache=True, inline="always")
def filter_coefficients(k, h):
    """(decay, gain) of eq. (34)'s filter advanced exactly over h with its input held: y(h) = decay y(0) + gain x,
    decay = e^{-kh}, gain = (1 - e^{-kh}) / k."""
    return math.exp(-k * h), h * phi(k * h)


@njit(cache=True, inline="always")
def filter_step(P, Q, Y, Lam, decay, gain):
    """Eq. (34) over one step with Y and Lambda held, in place: P <- decay P + gain Y Y^T, Q <- decay Q + gain Y Lam."""
    nw = Y.shape[0]
    for i in range(nw):
        Q[i] = decay * Q[i] + gain * Y[i] * Lam
        for j in range(nw):
            P[i, j] = decay * P[i, j] + gain * (Y[i] * Y[j])


@njit(cache=True)
def critic_update(P, Q, W, K, Y, Lam, k, h, S, qm, c1, sk, y, r):
    """One step of eqs. (34), (37)-(39) in place on P (nw, nw), Q, W (nw,), with Y, Lam held (module doc).

    K: the diagonal of the learning gain; k: the filter constant, 1/s; h: the step, s. The W step is the power
    series of weight_series where ||S h|| is small, else the eigen-solve (weight_eigen). S .. r: critic_work."""
    nw = Y.shape[0]
    decay, gain = filter_coefficients(k, h)
    for i in range(nw):
        sk[i] = math.sqrt(K[i])
        qm[i] = Q[i]  # the step's start, for the averages below
        for j in range(nw):
            S[i, j] = P[i, j]
    filter_step(P, Q, Y, Lam, decay, gain)
    for i in range(nw):
        qm[i] = sk[i] * (0.5 * (qm[i] + Q[i]))
        for j in range(nw):
            S[i, j] = sk[i] * (0.5 * (S[i, j] + P[i, j])) * sk[j]
    for i in range(nw):  # symmetrise: 0.5 (S + S^T)
        for j in range(i + 1, nw):
            v = 0.5 * (S[i, j] + S[j, i])
            S[i, j] = v
            S[j, i] = v
    for i in range(nw):
        c1[i] = W[i] / sk[i]
    if not weight_series(S, h, c1, qm, y, r):
        weight_eigen(S, h, c1, qm, y)
    for i in range(nw):
        W[i] = sk[i] * c1[i]


SERIES_MAX_NORM = 0.5  # ||S h||_inf up to which weight_series sums the series (else the eigen-solve)
SERIES_TOL = 2.0**-55  # truncation bound, relative to |c| + h |b| (below the rounding of the sum)


@njit(cache=True)
def weight_series(S, h, c, b, y, r):
    """u(h) = e^{-S h} c - h phi(S h) b into c, as the power series sum_k (-S h)^k d_k, d_k = c / k! - h b /
    (k+1)! (Horner), when theta = ||S h||_inf <= SERIES_MAX_NORM; False (c untouched) otherwise. Summed to the
    first m whose remainder bound theta^(m+1) / (m+1)! / (1 - theta) is below SERIES_TOL: the eigen-solve's u
    to rounding, at a fraction of its cost (the paper's runs keep theta near 1e-7). y, r: scratch (nw,)."""
    nw = c.shape[0]
    theta = 0.0
    for i in range(nw):
        row = 0.0
        for j in range(nw):
            row += abs(S[i, j])
        if not row * h <= SERIES_MAX_NORM:  # NaN too
            return False
        theta = max(theta, row * h)
    m, bound, fact = 0, theta, 1.0  # bound = theta^(m+1) / (m+1)!, fact = (m+1)!
    while bound > SERIES_TOL * (1.0 - theta):
        m += 1
        bound *= theta / (m + 1)
        fact *= m
    fact *= m + 1
    f_k, f_k1 = fact / (m + 1), fact  # k!, (k+1)! for k = m: exact (m <= 17)
    for i in range(nw):
        y[i] = c[i] / f_k - h * b[i] / f_k1
    for k in range(m - 1, -1, -1):
        f_k, f_k1 = f_k / (k + 1), f_k
        for i in range(nw):
            acc = 0.0
            for j in range(nw):
                acc += S[i, j] * y[j]
            r[i] = c[i] / f_k - h * b[i] / f_k1 - h * acc
        y[:] = r
    c[:] = y
    return True


@njit(cache=True)
def weight_eigen(S, h, c, b, ck):
    """u(h) into c in S's eigenbasis: c_i e^{-s_i h} - b_i h phi(s_i h) (eigenvalues clipped at 0). ck: scratch."""
    nw = c.shape[0]
    s, V = np.linalg.eigh(S)
    for i in range(nw):
        ci, bi = 0.0, 0.0
        for j in range(nw):
            ci += V[j, i] * c[j]
            bi += V[j, i] * b[j]
        si = max(s[i], 0.0)
        ck[i] = ci * math.exp(-si * h) - bi * h * phi(si * h)
    for i in range(nw):
        acc = 0.0
        for j in range(nw):
            acc += V[i, j] * ck[j]
        c[i] = acc


@njit(cache=True)
def lambda_min_sym(P):
    """Smallest eigenvalue of the symmetrised filter matrix 0.5 (P + P^T)."""
    nw = P.shape[0]
    Ps = np.empty((nw, nw))
    for i in range(nw):
        for j in range(nw):
            Ps[i, j] = 0.5 * (P[i, j] + P[j, i])
    return np.linalg.eigvalsh(Ps)[0]


def critic_step(st: CriticState, Y: np.ndarray, Lam: float, prm: CriticParams) -> tuple[CriticState, np.ndarray]:
    """Advance (P, Q, W) over one step with Y and Lambda held (critic_update). -> (state, W_dot at the end)."""
    P, Q, W = (np.array(a, dtype=float) for a in st)
    nw = len(W)
    K = np.ascontiguousarray(np.broadcast_to(np.asarray(prm.K_diag, dtype=float), (nw,)))
    Yc = np.ascontiguousarray(Y, dtype=float)
    critic_update(P, Q, W, K, Yc, float(Lam), float(prm.k_per_s), float(prm.h_s), *critic_work(nw))
    return CriticState(P=P, Q=Q, W=W), -K * (Q + P @ W)


def lambda_min(P: np.ndarray) -> float:
    """Smallest eigenvalue of the (symmetric) filter matrix P."""
    return float(lambda_min_sym(np.ascontiguousarray(P, dtype=float)))


def normalised(P: np.ndarray) -> np.ndarray:
    """D^-1/2 P D^-1/2 with D = diag(P), the scale-free filter matrix (0 in rows whose diagonal is 0)."""
    d = np.diag(P)
    s = np.where(d > 0, 1.0 / np.sqrt(np.where(d > 0, d, 1.0)), 0.0)
    return s[:, None] * P * s[None, :]
