"""Linear and cubic aero models: nodes, Jacobians, mirror symmetry, clipping, fast vs SciPy reference.

Sources of truth: the table values at nodes; SciPy's RegularGridInterpolator and NdBSpline
(icelab.aero.reference); finite differences; the left/right mirror of schema.MIRROR.
"""

from __future__ import annotations

import numpy as np
import pytest

from icelab import schema
from icelab.aero import load_tables, make_aero_model
from icelab.aero.reference import Reference
from icelab.aero.tables import AeroTables

S = np.array([1.0, 1.0, -1.0, -1.0, 1.0, -1.0])  # (CL, CD, CY, Cl, Cm, Cn) under a left/right swap
LO, HI = np.array(schema.EFFECTOR_MIN_DEG), np.array(schema.EFFECTOR_MAX_DEG)
KINDS = ("linear", "cubic")


@pytest.fixture(scope="module")
def tables():
    return load_tables("surrogate")


@pytest.fixture(scope="module")
def models(tables):
    return {k: make_aero_model(tables, k) for k in KINDS}


def _points(tables, n, seed):
    rng = np.random.default_rng(seed)
    a = rng.uniform(tables.alpha_deg[0], tables.alpha_deg[-1], n)
    b = rng.uniform(tables.beta_deg[0], tables.beta_deg[-1], n)
    d = rng.uniform(LO, HI, (n, schema.N_EFF))
    rates = rng.uniform(-0.02, 0.02, (n, 3))
    return a, b, d, rates


def _node_sum(t: AeroTables, ia, ib, idx):
    """Exact table sum at alpha node ia, beta node ib, delta node indices idx."""
    C = t.base[:, ia, ib].copy()
    for e, inc in enumerate(t.increments):
        C += inc[:, ia, ib, idx[e]]
    for a, b, tab in t.interactions:
        C += tab[:, ia, idx[a], idx[b]]
    return C


@pytest.mark.parametrize("kind", KINDS)
def test_nodes_reproduced_exactly(tables, models, kind):
    """At grid nodes both interpolators return the table values (tolerance 1e-13 absolute)."""
    rng = np.random.default_rng(1)
    for _ in range(40):
        ia, ib = rng.integers(tables.alpha_deg.size), rng.integers(tables.beta_deg.size)
        idx = [int(rng.integers(ax.size)) for ax in tables.delta_deg]
        d = np.array([ax[i] for ax, i in zip(tables.delta_deg, idx, strict=True)])
        C = models[kind].coefficients(tables.alpha_deg[ia], tables.beta_deg[ib], d)
        np.testing.assert_allclose(C, _node_sum(tables, ia, ib, idx), rtol=0, atol=1e-13)


@pytest.mark.parametrize("kind", KINDS)
def test_fast_kernel_matches_scipy_reference(tables, models, kind):
    """Values vs RegularGridInterpolator (linear / its own not-a-knot cubic), 1e-12 absolute."""
    ref = Reference(tables, kind)
    for a, b, d, r in zip(*_points(tables, 15, 2), strict=True):
        np.testing.assert_allclose(models[kind].coefficients(a, b, d, *r), ref.coefficients(a, b, d, *r), atol=1e-12)


def test_cubic_jacobian_matches_ndbspline(tables, models):
    ref = Reference(tables, "cubic")
    for a, b, d, _ in zip(*_points(tables, 6, 3), strict=True):
        J = models["cubic"].coefficients_and_jacobian(a, b, d)[1]
        np.testing.assert_allclose(J, ref.cubic_jacobian(a, b, d), rtol=0, atol=1e-12)


def _fd_jacobian(model, a, b, d, h, central):
    J = np.zeros((6, schema.N_EFF))
    f0 = model.coefficients(a, b, d)
    for e in range(schema.N_EFF):
        dp, dm = d.copy(), d.copy()
        dp[e] += h
        dm[e] -= h
        J[:, e] = (model.coefficients(a, b, dp) - (model.coefficients(a, b, dm) if central else f0)) / (
            2 * h if central else h
        )
    return J


def test_cubic_jacobian_matches_central_differences(tables, models):
    """Central differences, h = 1e-4 deg: truncation ~1e-11, tolerance 1e-8 absolute (slopes ~1e-3)."""
    a, b, d, _ = _points(tables, 8, 4)
    d = np.clip(d, LO + 1e-3, HI - 1e-3)
    for i in range(8):
        J = models["cubic"].coefficients_and_jacobian(a[i], b[i], d[i])[1]
        np.testing.assert_allclose(J, _fd_jacobian(models["cubic"], a[i], b[i], d[i], 1e-4, True), atol=1e-8)


def test_linear_jacobian_matches_forward_differences(tables, models):
    """Forward differences (h = 1e-6 deg), exact within a cell; also at interior nodes, where the
    documented slope is the one of the interval above the node. Tolerance 1e-8 absolute."""
    a, b, d, _ = _points(tables, 6, 5)
    nodes = np.array([ax[len(ax) // 2] for ax in tables.delta_deg])  # interior nodes
    for dd in [*np.clip(d, LO, HI - 1e-3), nodes]:
        J = models["linear"].coefficients_and_jacobian(a[0], b[0], dd)[1]
        np.testing.assert_allclose(J, _fd_jacobian(models["linear"], a[0], b[0], dd, 1e-6, False), atol=1e-8)


def mirror_error(model, a, b, d, r):
    """Max violation of C(a,-b,d[MIRROR],-p,q,-r) = S C(a,b,d,p,q,r) and of the mirrored Jacobian."""
    C, J = model.coefficients_and_jacobian(a, b, d, *r)
    Cm, Jm = model.coefficients_and_jacobian(a, -b, d[list(schema.MIRROR)], -r[0], r[1], -r[2])
    return max(np.abs(Cm - S * C).max(), np.abs(Jm[:, list(schema.MIRROR)] - S[:, None] * J).max())


@pytest.mark.parametrize("kind", KINDS)
def test_mirror_symmetry(tables, models, kind):
    """Left/right swap: Cl, Cn, CY odd, CL, CD, Cm even; both interpolators, 1e-13 absolute."""
    for a, b, d, r in zip(*_points(tables, 30, 6), strict=True):
        assert mirror_error(models[kind], a, b, d, r) < 1e-13


def test_mirror_check_detects_an_asymmetric_table(tables):
    """The symmetry check can fail: a bump in one right-side table breaks it."""
    incs = list(tables.increments)
    incs[schema.EFFECTORS.index("elevon_r")] = incs[schema.EFFECTORS.index("elevon_r")] * 1.05
    bad = make_aero_model(AeroTables(**{**tables.__dict__, "increments": tuple(incs)}), "linear")
    d = np.zeros(schema.N_EFF)
    d[schema.EFFECTORS.index("elevon_l")] = 10.0
    assert mirror_error(bad, 4.0, 0.0, d, np.zeros(3)) > 1e-5


@pytest.mark.parametrize("kind", KINDS)
def test_outside_envelope_clips_to_edge(models, kind):
    m, d = models[kind], np.zeros(schema.N_EFF)
    assert m.alpha_range_deg == (-10.0, 30.0) and m.beta_range_deg == (-10.0, 10.0)
    np.testing.assert_array_equal(m.coefficients(45.0, -20.0, d), m.coefficients(30.0, -10.0, d))
    big = HI + 15.0
    np.testing.assert_array_equal(m.coefficients(3.0, 0.0, big), m.coefficients(3.0, 0.0, HI))


def test_python_fallback_matches_jitted(models):
    """The un-jitted Python kernel (py_func, the readable cross-check) gives the same numbers."""
    from icelab.aero import kernels

    m = models["cubic"]
    d = np.linspace(-5.0, 20.0, schema.N_EFF)
    C, J = np.empty(6), np.empty((6, schema.N_EFF))
    kernels.evaluate.py_func(5.0, 2.0, d, 0.01, 0.0, -0.01, *m.kernel_args, C, J)
    C2, J2 = m.coefficients_and_jacobian(5.0, 2.0, d, 0.01, 0.0, -0.01)
    np.testing.assert_allclose(C, C2, atol=1e-14)
    np.testing.assert_allclose(J, J2, atol=1e-14)
