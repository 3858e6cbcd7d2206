"""The critic (icelab.control.critic) on linear-quadratic problems it was not written for.

Source of truth: the discounted Riccati solution (tests/critic_lq.py: riccati_weights, and the online learner
learn_online). Tolerance: 2 % per weight (the issue's).
The same code (basis, regressor with a model derivative under the policy's own input, cost with delta_bar,
filter, exact step) runs the ADP rate loop.
"""

from __future__ import annotations

import numpy as np
import pytest
from critic_lq import DT, learn_online, riccati_weights, sine_probe

from icelab.control import critic as C


def test_riccati_2state_paper_gain():
    """2 states, 1 input, K = 500 (the paper's learning gain, stiff) at dt = 0.01, v = 0.5, k = 1."""
    A = np.array([[0.0, 1.0], [-1.0, -0.5]])
    B = np.array([[0.0], [1.0]])
    Qz, R, v = np.eye(2), np.eye(1), 0.5
    st, W_dot = learn_online(
        A, B, Qz, R, v, W0=[1.0, 1.0, 0.0], K=500.0, k=1.0, T=20.0, x0=[1, 0], probe=sine_probe(B, 0.5)
    )
    W_star = riccati_weights(A, B, Qz, R, v)
    np.testing.assert_allclose(st.W, W_star, rtol=0.02)
    assert np.linalg.norm(W_dot) < 1e-3


def test_riccati_3state_unstable_two_inputs():
    """3 states (open-loop unstable), 2 inputs, non-identity Q and R, v = 1; W0 a stabilising guess."""
    A = np.array([[0.2, 1.0, 0.0], [0.0, -0.3, 1.0], [0.5, -1.0, -1.0]])
    B = np.array([[0.0, 0.0], [1.0, 0.0], [0.3, 1.0]])
    Qz, R, v = np.diag([2.0, 1.0, 0.5]), np.diag([1.0, 2.0]), 1.0
    W_star = riccati_weights(A, B, Qz, R, v)
    W0 = 3.0 * np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    probe = sine_probe(B, 1.0)
    st, _ = learn_online(A, B, Qz, R, v, W0=W0, K=500.0, k=1.25, T=30.0, x0=[1, -1, 0.5], probe=probe)
    np.testing.assert_allclose(st.W, W_star, rtol=0.02)


def _W_euler(W, P, Q, K, h, n_sub):
    for _ in range(n_sub):
        W = W - (h / n_sub) * K * (Q + P @ W)
    return W


def test_exact_step_matches_fine_integration():
    """With Y = 0 (P, Q frozen), one exact step equals 10^5 explicit-Euler substeps (rtol 1e-4)."""
    rng = np.random.default_rng(1)
    M = rng.normal(size=(4, 4))
    P = M @ M.T * 0.1
    Q = rng.normal(size=4)
    K = np.array([1.0, 2.0, 0.5, 3.0])
    st = C.CriticState(P=P, Q=Q, W=rng.normal(size=4))
    prm = C.CriticParams(k_per_s=0.0, K_diag=K, h_s=DT)
    st1, _ = C.critic_step(st, np.zeros(4), 0.0, prm)
    W_ref = _W_euler(st.W, P, Q, K, DT, 100_000)
    np.testing.assert_allclose(st1.W, W_ref, rtol=1e-4)


@pytest.mark.parametrize("K", [500.0, 1e9])
def test_step_stable_when_stiff_and_finite_without_excitation(K):
    """K lambda(P) h >> 2 (explicit Euler would blow up): W goes to the fixed point -P^-1 Q, never NaN.
    With P = Q = 0 and Y = 0 (no excitation), W is unchanged (to round-off, rtol 1e-12)."""
    P = np.diag([1e3, 1.0, 1e-12])
    Q = np.array([1.0, -2.0, 0.0])
    st = C.CriticState(P=P, Q=Q, W=np.ones(3))
    prm = C.CriticParams(k_per_s=0.0, K_diag=np.full(3, K), h_s=DT)
    for _ in range(100):
        st, _ = C.critic_step(st, np.zeros(3), 0.0, prm)
    assert np.all(np.isfinite(st.W))
    assert abs(st.W[0] - (-1e-3)) < 1e-9
    W = np.array([1.0, 2.0, 3.0])
    st0 = C.critic_step(C.critic_init(W), np.zeros(3), 0.0, prm)[0]
    np.testing.assert_allclose(st0.W, W, rtol=1e-12)


def test_paper_basis_gradient_matches_finite_difference():
    """nabla Psi of the paper's 7-term basis vs central differences (atol 1e-8)."""
    z = np.array([0.3, -0.7, 1.1])
    G = C.PAPER_BASIS.grad(z)
    eps = 1e-6
    fd = np.stack([(C.PAPER_BASIS.psi(z + eps * e) - C.PAPER_BASIS.psi(z - eps * e)) / (2 * eps) for e in np.eye(3)])
    np.testing.assert_allclose(G, fd, atol=1e-8)
    np.testing.assert_allclose(C.PAPER_BASIS.psi(z)[4], z[0] * z[1] * z[2])
