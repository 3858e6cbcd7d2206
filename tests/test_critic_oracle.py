"""The compiled critic law (icelab.control.critic, the one both engines fly) against the numpy oracle of
tests/oracles.py: basis, gradient and the whole step (filter, W with P and Q at their step averages), from
random filter states, weights and gains, on both the power-series and the eigen-solve paths of the W step.
Tolerance: 1e-12 of each quantity's scale (rounding of sums of up to 8 x 8 terms; the two use different
eigen-solvers and summation orders)."""

import numpy as np
import oracles
import pytest

from icelab.control import critic as C


def _state(rng, nw, scale):
    P = np.zeros((nw, nw))
    for _ in range(20):
        y = rng.normal(size=nw) * scale
        P = 0.95 * P + 0.01 * np.outer(y, y)
    return C.CriticState(P=P, Q=rng.normal(size=nw) * scale, W=rng.normal(size=nw) * 50.0)


@pytest.mark.parametrize("nw", [7, 8])
def test_basis_and_gradient_match_the_oracle(nw):
    rng = np.random.default_rng(nw)
    E = C.PAPER_BASIS.exponents if nw == 7 else np.vstack([C.PAPER_BASIS.exponents, np.zeros((1, 3), int)])
    basis = C.PolynomialBasis(E)
    for _ in range(50):
        z = rng.normal(size=3) * 10.0 ** rng.uniform(-4, 1)
        psi, grad = basis.psi_grad(z)
        np.testing.assert_allclose(psi, oracles.psi(E, z), rtol=1e-14, atol=0)
        np.testing.assert_allclose(grad, oracles.grad(E, z), rtol=1e-14, atol=0)


@pytest.mark.parametrize("scale", [1e-3, 1.0, 30.0, 300.0])  # small: the series; large: the eigen-solve
def test_critic_step_matches_the_oracle(scale):
    rng = np.random.default_rng(int(scale * 10))
    for nw in (3, 7, 8):
        for _ in range(20):
            st = _state(rng, nw, scale)
            K = 10.0 ** rng.uniform(0, 3, size=nw)
            prm = C.CriticParams(k_per_s=float(rng.uniform(0.1, 5)), K_diag=K, h_s=0.01)
            Y, Lam = rng.normal(size=nw) * scale, float(rng.uniform(0, 100))
            got, W_dot = C.critic_step(st, Y, Lam, prm)
            ref, W_dot_ref = oracles.critic_step(st, Y, Lam, prm)
            for a, b in zip((*got, W_dot), (*ref, W_dot_ref)):
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * max(1.0, np.abs(b).max()))


def test_both_paths_of_the_w_step_are_exercised():
    """The parametrisation above reaches the series (small ||S h||) and the eigen-solve (large) alike."""
    rng = np.random.default_rng(0)
    used = []
    for scale in (1e-3, 300.0):
        st = _state(rng, 7, scale)
        sk = np.sqrt(np.full(7, 500.0))
        S = sk[:, None] * st.P * sk[None, :]
        c = st.W / sk
        used.append(C.weight_series(S, 0.01, c.copy(), sk * st.Q, np.empty(7), np.empty(7)))
    assert used == [True, False]
