"""Pseudo-inverse allocation (icelab.control.allocation): exact and minimum-norm when nothing saturates
(checked against the normal-equation solution B^T (B B^T)^-1 d_nu, rtol 1e-10), and always inside the box."""

from __future__ import annotations

import numpy as np
import pytest

from icelab.control.allocation import EffectorLimits, admissible_box, get_allocator, pinv_allocate


def _B(seed=0):
    return np.random.default_rng(seed).normal(size=(3, 11)) * np.array([[1.0], [0.5], [0.2]])


def test_pinv_exact_min_norm_unsaturated():
    B = _B()
    d_nu = np.array([0.1, -0.05, 0.02])
    lim = EffectorLimits.from_schema()
    delta0 = 0.5 * (lim.lo_deg + lim.hi_deg)
    d = pinv_allocate(B, d_nu, delta0, (lim.lo_deg, lim.hi_deg))
    np.testing.assert_allclose(B @ (d - delta0), d_nu, rtol=1e-10)
    np.testing.assert_allclose(d - delta0, B.T @ np.linalg.solve(B @ B.T, d_nu), rtol=1e-10)


def test_box_respected_position_and_rate():
    lim = EffectorLimits.from_schema()
    prev = np.zeros(11)
    lo, hi = admissible_box(lim, prev, 0.01)
    assert np.all(hi - lo <= 2 * lim.rate_dps * 0.01 + 1e-12)
    assert np.all(lo >= lim.lo_deg) and np.all(hi <= lim.hi_deg)
    d = pinv_allocate(_B(), np.array([1e3, -1e3, 1e3]), prev, (lo, hi))
    assert np.all(d >= lo) and np.all(d <= hi)


def test_unknown_allocator():
    assert get_allocator("pinv") is pinv_allocate
    with pytest.raises(ValueError):
        get_allocator("wls-not-yet")
