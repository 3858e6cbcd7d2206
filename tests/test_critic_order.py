"""The critic step's order of accuracy (icelab.control.critic.critic_step) against the continuous law.

The law: dP/dt = -k P + Y Y^T, dQ/dt = -k Q + Y Lambda (eq. 34), dW/dt = -K (Q + P W) (eqs. 37-39). The step
holds Y and Lambda over each step of size h, so the reference holds them too (Y(t_n), Lambda(t_n) of smooth known
functions; the hold is then exact) and integrates P, Q and W together with scipy's DOP853 (rtol 1e-12), step by
step. P and Q vary within the step; the critic step advances W with them frozen at their step averages, a
midpoint-like rule: local error O(h^3), global O(h^2). Frozen at their end values it would be O(h^2) locally and
O(h) globally. Observed orders come from halving h twice. Tolerance: >= 1.8 globally and >= 2.8 locally, 0.2 below
the theory, for the higher-order terms still present at these h (the first-order variant measures about 1 and 2).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.integrate import solve_ivp

from icelab.control import critic as C

K_DIAG = np.array([1.0, 2.0, 0.5, 3.0])
K_FILTER = 1.0
L = len(K_DIAG)
T_S = 0.8
STEPS_S = (0.04, 0.02, 0.01)


def _Y(t: float) -> np.ndarray:
    return np.array([1.0 + 0.5 * np.sin(2 * t), np.cos(3 * t), 0.8 * np.sin(1.3 * t + 0.4), 0.3 + 0.2 * np.cos(5 * t)])


def _Lam(t: float) -> float:
    return 2.0 + np.sin(1.7 * t)


def _start() -> C.CriticState:
    rng = np.random.default_rng(3)
    M = rng.normal(size=(L, L))
    return C.CriticState(P=0.3 * M @ M.T, Q=rng.normal(size=L), W=rng.normal(size=L))


def _law(Y, Lam):
    def rhs(_t, z):
        P, Q, W = z[: L * L].reshape(L, L), z[L * L : L * L + L], z[L * L + L :]
        return np.concatenate(
            [(-K_FILTER * P + np.outer(Y, Y)).ravel(), -K_FILTER * Q + Y * Lam, -K_DIAG * (Q + P @ W)]
        )

    return rhs


def _exact_step(st: C.CriticState, Y, Lam, h) -> C.CriticState:
    z0 = np.concatenate([st.P.ravel(), st.Q, st.W])
    z = solve_ivp(_law(Y, Lam), (0.0, h), z0, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
    return C.CriticState(P=z[: L * L].reshape(L, L), Q=z[L * L : L * L + L], W=z[L * L + L :])


def _frozen_step(st: C.CriticState, Y, Lam, h, end_value: bool) -> C.CriticState:
    """An independent step (expm of the affine W system) with P, Q frozen at their average or end value."""
    st1, _ = C.critic_step(
        st, Y, Lam, C.CriticParams(k_per_s=K_FILTER, K_diag=K_DIAG, h_s=h)
    )  # P1, Q1: the exact filter
    Pf, Qf = (st1.P, st1.Q) if end_value else (0.5 * (st.P + st1.P), 0.5 * (st.Q + st1.Q))
    M = np.zeros((L + 1, L + 1))
    M[:L, :L], M[:L, L] = -K_DIAG[:, None] * Pf, -K_DIAG * Qf
    return st1._replace(W=(sl.expm(M * h) @ np.append(st.W, 1.0))[:L])


def _global_error(h: float, step) -> float:
    st, ref = _start(), _start()
    for n in range(int(round(T_S / h))):
        Y, Lam = _Y(n * h), _Lam(n * h)
        st, ref = step(st, Y, Lam, h), _exact_step(ref, Y, Lam, h)
    return float(np.max(np.abs(st.W - ref.W)))


def _local_error(h: float, step) -> float:
    st = _start()
    return float(np.max(np.abs(step(st, _Y(0.0), _Lam(0.0), h).W - _exact_step(st, _Y(0.0), _Lam(0.0), h).W)))


def _orders(errors: list[float]) -> np.ndarray:
    return np.log2(np.array(errors[:-1]) / np.array(errors[1:]))


def _critic(st, Y, Lam, h):
    return C.critic_step(st, Y, Lam, C.CriticParams(k_per_s=K_FILTER, K_diag=K_DIAG, h_s=h))[0]


@pytest.mark.parametrize(("error", "order"), [(_global_error, 2.0), (_local_error, 3.0)])
def test_critic_step_is_second_order_in_the_variation_of_P(error, order):
    errors = [error(h, _critic) for h in STEPS_S]
    assert min(errors) > 1e3 * 1e-12, errors  # far above the reference's own error
    p = _orders(errors)
    assert np.all(p >= order - 0.2), (errors, p)


def test_the_measure_tells_an_end_value_step_from_the_average():
    """The same measure on an independent step: the average is second order, the end value first."""
    avg = [_global_error(h, lambda s, y, lam, h: _frozen_step(s, y, lam, h, False)) for h in STEPS_S]
    end = [_global_error(h, lambda s, y, lam, h: _frozen_step(s, y, lam, h, True)) for h in STEPS_S]
    assert np.all(_orders(avg) >= 1.8), avg
    assert np.all(_orders(end) < 1.3), end
