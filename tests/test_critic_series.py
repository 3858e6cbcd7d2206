"""The critic's W step by its power series (icelab.control.critic.weight_series) against its eigen-solve
(weight_eigen): the same u = e^{-S h} c - h phi(S h) b
to rounding wherever the series is used, and the series declines where it would not be exact."""

import numpy as np
import pytest

from icelab.control.critic import SERIES_MAX_NORM
from icelab.control.critic import weight_eigen as critic_eigen_nb
from icelab.control.critic import weight_series as critic_series_nb

H = 0.01


def _spd(rng, n, theta):
    """A PSD filter-like matrix (a decayed sum of outer products, near rank deficient) with ||S h||_inf = theta."""
    S = np.zeros((n, n))
    for _ in range(30):
        y = rng.normal(size=n) * 10.0 ** rng.uniform(-3, 1, size=n)
        S = 0.9 * S + np.outer(y, y)
    return S * (theta / (H * np.abs(S).sum(axis=1).max()))


def _both(S, c, b):
    n = len(c)
    u_series, u_eigen = c.copy(), c.copy()
    used = critic_series_nb(S, H, u_series, b, np.empty(n), np.empty(n))
    critic_eigen_nb(S, H, u_eigen, b, np.empty(n))
    return used, u_series, u_eigen


@pytest.mark.parametrize("theta", [0.0, 1e-9, 1e-7, 1e-4, 0.01, 0.1, 0.3, 0.999 * SERIES_MAX_NORM])
def test_series_is_the_eigen_solve_to_rounding(theta):
    rng = np.random.default_rng(int(theta * 1e9) % 1000)
    for n in (7, 8):
        for _ in range(50):
            S = _spd(rng, n, theta)
            c, b = rng.normal(size=n) * 1e3, rng.normal(size=n) * 1e2
            used, u_s, u_e = _both(S, c, b)
            assert used
            scale = np.abs(c).max() + H * np.abs(b).max()
            assert np.abs(u_s - u_e).max() <= 1e-13 * scale, (theta, np.abs(u_s - u_e).max() / scale)


def test_series_declines_large_or_non_finite_steps():
    rng = np.random.default_rng(1)
    c, b = np.ones(7), np.ones(7)
    nan_row = _spd(rng, 7, 0.1)
    nan_row[3, 2] = np.nan
    for S in (_spd(rng, 7, SERIES_MAX_NORM * 1.01), _spd(rng, 7, 50.0), np.full((7, 7), np.nan), nan_row):
        u = c.copy()
        assert not critic_series_nb(S, H, u, b, np.empty(7), np.empty(7))
        assert np.array_equal(u, c)
