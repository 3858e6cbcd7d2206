"""Control allocation (icelab.control.allocation).

Sources of truth: the normal-equation solution B^T (B B^T)^-1 d_nu for the pseudo-inverse (rtol 1e-10); for
WLS, a brute force over every active set (each effector free, at lo or at hi) of the quadratic cost written
out here from its definition, not from the module's stacked form (abs 1e-8 deg), and scipy's bounded least
squares on the module's stacked form; for RPI, hand-computed cases and its defining properties.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from icelab.control.allocation import (
    ALLOCATORS,
    AllocationCost,
    EffectorLimits,
    RPIAllocator,
    WLSAllocator,
    admissible_box,
    make_allocator,
    pinv_allocate,
    rpi_allocate,
    wls_allocate,
    wls_problem,
)

ATOL_DEG = 1e-8


def _B(seed=0):
    return np.random.default_rng(seed).normal(size=(3, 11)) * np.array([[1.0], [0.5], [0.2]])


def _problem(seed: int, m: int, gamma: float):
    """A random small problem: B with one weak axis, a box that may or may not hold delta0 and delta_p."""
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(3, m)) * np.array([[1.0], [0.7], [0.05]])
    delta0 = rng.uniform(-2, 2, m)
    lo = delta0 + rng.uniform(-1.5, 0.3, m)
    hi = lo + rng.uniform(0.05, 2.5, m)
    cost = AllocationCost(R_deg=rng.uniform(0.2, 5.0, m), delta_p_deg=rng.normal(0, 1.5, m), gamma=gamma)
    d_nu = rng.normal(0, 1.5, 3)
    return B, d_nu, delta0, (lo, hi), cost


def _wls_cost(delta, B, d_nu, delta0, cost):
    """J = gamma mean(R) ||W_v (B (delta - delta0) - d_nu)||^2 + (delta - delta_p)^T R (delta - delta_p)."""
    wv = 1.0 / np.linalg.norm(B, axis=1)
    e = wv * (B @ (delta - delta0) - d_nu)
    dp = delta - cost.delta_p_deg
    return cost.gamma * np.mean(cost.R_deg) * e @ e + dp @ (cost.R_deg * dp)


def _brute_force_wls(B, d_nu, delta0, box, cost):
    """Every active set: fixed effectors at a bound, the free ones from the stationarity of J; the feasible
    candidate of least cost is the optimum (the optimum is one of them, every other one is feasible)."""
    lo, hi = box
    m = B.shape[1]
    Wv2 = np.diag(1.0 / np.sum(B * B, axis=1))
    c = cost.gamma * np.mean(cost.R_deg)
    H = c * B.T @ Wv2 @ B + np.diag(cost.R_deg)
    q = c * B.T @ Wv2 @ (d_nu + B @ delta0) + cost.R_deg * cost.delta_p_deg
    best, best_j = None, np.inf
    for sets in itertools.product((0, 1, 2), repeat=m):
        s = np.array(sets)
        x = np.where(s == 1, lo, hi).astype(float)
        F = s == 0
        if F.any():
            x[F] = np.linalg.solve(H[np.ix_(F, F)], q[F] - H[np.ix_(F, ~F)] @ x[~F])
        if np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12):
            j = _wls_cost(x, B, d_nu, delta0, cost)
            if j < best_j:
                best, best_j = x, j
    return best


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
    cost = AllocationCost(R_deg=np.ones(11), delta_p_deg=np.zeros(11))
    for name in ALLOCATORS:
        d = make_allocator(name, cost)(_B(), np.array([1e3, -1e3, 1e3]), prev, (lo, hi))
        assert np.all(d >= lo) and np.all(d <= hi), name


@pytest.mark.parametrize("m", [4, 6])
@pytest.mark.parametrize("gamma", [1.0, 1e3, 1e6])
def test_wls_equals_brute_force_over_active_sets(m, gamma):
    n_saturated = 0
    for seed in range(12):
        B, d_nu, delta0, box, cost = _problem(100 * m + seed, m, gamma)
        got = wls_allocate(B, d_nu, delta0, box, cost)
        want = _brute_force_wls(B, d_nu, delta0, box, cost)
        np.testing.assert_allclose(got, want, rtol=0, atol=ATOL_DEG, err_msg=f"seed {seed}")
        n_saturated += int(np.any((got <= box[0]) | (got >= box[1])))
    assert n_saturated >= 6  # the cases exercise the bounds, not only the interior


@pytest.mark.parametrize("m", [4, 6, 11])
def test_wls_equals_scipy_bounded_least_squares(m):
    for seed in range(20):
        B, d_nu, delta0, box, cost = _problem(7 * m + seed, m, 1e6)
        A, b = wls_problem(B, d_nu, delta0, cost)
        want = lsq_linear(A, b, bounds=box, method="bvls", tol=1e-15).x
        np.testing.assert_allclose(wls_allocate(B, d_nu, delta0, box, cost), want, rtol=0, atol=ATOL_DEG)


def test_wls_pinned_effector_stays_put():
    B, d_nu, delta0, (lo, hi), cost = _problem(5, 6, 1e3)
    hi = hi.copy()
    hi[2] = lo[2]  # zero-width box
    got = wls_allocate(B, d_nu, delta0, (lo, hi), cost)
    assert got[2] == lo[2]
    np.testing.assert_allclose(got, _brute_force_wls(B, d_nu, delta0, (lo, hi), cost), atol=ATOL_DEG)


def test_wls_unconstrained_is_the_moment_first_then_least_R_about_delta_p():
    """Wide box, gamma = 1e10: B (delta - delta0) = d_nu, and delta = delta_p + R^-1 B^T (B R^-1 B^T)^-1
    (d_nu - B (delta_p - delta0)), the exact-moment point of least R-norm about delta_p (rtol 1e-6)."""
    rng = np.random.default_rng(3)
    B, R = rng.normal(size=(3, 6)), rng.uniform(0.5, 4, 6)
    delta0, dp, d_nu = rng.normal(size=6), rng.normal(size=6), rng.normal(size=3)
    cost = AllocationCost(R_deg=R, delta_p_deg=dp, gamma=1e10)
    got = wls_allocate(B, d_nu, delta0, (np.full(6, -1e3), np.full(6, 1e3)), cost)
    BRi = B / R
    want = dp + BRi.T @ np.linalg.solve(BRi @ B.T, d_nu - B @ (dp - delta0))
    np.testing.assert_allclose(B @ (got - delta0), d_nu, rtol=1e-6)
    np.testing.assert_allclose(got, want, rtol=1e-6)


def test_rpi_hand_computed_redistribution():
    """Roll = d1 + 2 d2 = 3 in |d| <= 1: the pseudo-inverse asks (0.6, 1.2); d2 stops at 1 and the remaining
    roll 1 goes to d1. Pitch 0.5 on d3 and yaw 0 on d4 are untouched. pinv loses 0.4 of the roll."""
    B = np.array([[1.0, 2.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
    d_nu, box = np.array([3.0, 0.5, 0.0]), (-np.ones(4), np.ones(4))
    got = rpi_allocate(B, d_nu, np.zeros(4), box, np.ones(4))
    np.testing.assert_allclose(got, [1.0, 1.0, 0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(pinv_allocate(B, d_nu, np.zeros(4), box), [0.6, 1.0, 0.5, 0.0], atol=1e-12)


def test_rpi_hand_computed_R_weighting():
    """One row (1, 1), R = diag(1, 4): min Delta^T R Delta subject to Delta_1 + Delta_2 = 1 is (0.8, 0.2);
    with d2 capped at 0.1 the rest goes to d1."""
    B = np.array([[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]])
    d_nu, R = np.array([1.0, 0.0, 0.0]), np.array([1.0, 4.0])
    wide = (-np.full(2, 5.0), np.full(2, 5.0))
    np.testing.assert_allclose(rpi_allocate(B, d_nu, np.zeros(2), wide, R), [0.8, 0.2], atol=1e-12)
    capped = (-np.full(2, 5.0), np.array([5.0, 0.1]))
    np.testing.assert_allclose(rpi_allocate(B, d_nu, np.zeros(2), capped, R), [0.9, 0.1], atol=1e-12)


def test_rpi_properties_on_random_problems():
    """Inside the box; with nothing saturated and R = r I equal to pinv; R-weighted min-norm when unsaturated;
    the moment delivered whenever the effectors left free can deliver it (full row rank)."""
    n_redistributed = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        B = rng.normal(size=(3, 6)) * np.array([[1.0], [0.7], [0.4]])
        delta0, half_width = rng.uniform(-2, 2, 6), rng.uniform(0.3, 2, 6)
        box, R, d_nu = (delta0 - half_width, delta0 + half_width), rng.uniform(0.2, 5, 6), rng.normal(0, 1.5, 3)
        got = rpi_allocate(B, d_nu, delta0, box, R)
        assert np.all(got >= box[0]) and np.all(got <= box[1])
        free = (got > box[0]) & (got < box[1])
        if free.sum() >= 3 and np.linalg.matrix_rank(B[:, free]) == 3:
            np.testing.assert_allclose(B @ (got - delta0), d_nu, atol=1e-9)
            n_redistributed += int(not free.all())
        wide = (delta0 - 1e3, delta0 + 1e3)
        np.testing.assert_allclose(
            rpi_allocate(B, d_nu, delta0, wide, np.full(6, 2.5)), pinv_allocate(B, d_nu, delta0, wide), atol=1e-12
        )
        BRi = B / R
        want = delta0 + BRi.T @ np.linalg.solve(BRi @ B.T, d_nu)
        np.testing.assert_allclose(rpi_allocate(B, d_nu, delta0, wide, R), want, atol=1e-10)
    assert n_redistributed >= 5


def test_wls_cost_is_below_every_other_feasible_point():
    """The WLS optimum costs no more than the pinv and RPI answers or 50 random points of the box (m = 11)."""
    rng = np.random.default_rng(9)
    for seed in range(10):
        B, d_nu, delta0, box, cost = _problem(seed, 11, 1e6)
        j_wls = _wls_cost(wls_allocate(B, d_nu, delta0, box, cost), B, d_nu, delta0, cost)
        others = [pinv_allocate(B, d_nu, delta0, box), rpi_allocate(B, d_nu, delta0, box, cost.R_deg)]
        others += list(rng.uniform(box[0], box[1], (50, 11)))
        assert j_wls <= min(_wls_cost(d, B, d_nu, delta0, cost) for d in others) * (1 + 1e-12)


def test_registry_and_builders():
    assert sorted(ALLOCATORS) == ["pinv", "rpi", "wls"]
    cost = AllocationCost(R_deg=np.full(4, 2.0), delta_p_deg=np.zeros(4), gamma=1e4)
    assert make_allocator("pinv", cost) is pinv_allocate
    rpi, wls = make_allocator("rpi", cost), make_allocator("wls", cost)
    assert isinstance(rpi, RPIAllocator) and isinstance(wls, WLSAllocator)
    assert rpi.cost is cost and wls.cost is cost
    with pytest.raises(ValueError, match="unknown allocator"):
        make_allocator("lp", cost)
    with pytest.raises(ValueError, match="wls_axis_weight"):
        make_allocator("wls", AllocationCost(np.ones(4), np.zeros(4), axis_weight="max"))
    with pytest.raises(ValueError, match="> 0"):
        make_allocator("wls", AllocationCost(np.ones(4), np.zeros(4), gamma=0.0))


def test_equal_axis_weights_trade_the_weak_axis():
    """With W_v = 1/mean ||B_i||, a yaw miss (the weak axis, row norm 1/23 of the mean here) is weighted about
    (1/23)^2 as much as with 1/||B_i||. At gamma = 100 and a wide box the relative yaw miss is then of order
    1/(1 + 100/530) against 1/(1 + 100): more than ten times larger."""
    B, d_nu, delta0, _, cost = _problem(2, 6, 100.0)
    wide = (delta0 - 1e3, delta0 + 1e3)
    eq = AllocationCost(cost.R_deg, cost.delta_p_deg, gamma=100.0, axis_weight="equal")
    yaw_miss = lambda c: abs(B[2] @ (wls_allocate(B, d_nu, delta0, wide, c) - delta0) - d_nu[2])  # noqa: E731
    assert yaw_miss(eq) > 10 * yaw_miss(cost)
