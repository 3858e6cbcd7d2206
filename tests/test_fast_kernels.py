"""The compiled pieces of the fast engine against their reference: values-only aero lookup vs
icelab.aero.kernels.evaluate, the fast engine's plant derivative (its own lookup, then the plant's laws both
engines share) vs icelab.dynamics.plant.plant_derivative (the aero model's lookup, then the same laws; the laws
themselves are held to numpy oracles in tests/test_plant_oracle.py).

Tolerance 1e-13 relative to each output's magnitude (floor 1e-12 absolute): the kernels sum in another
order, nothing else differs. The fast engine's lookups (evaluate_values8, evaluate_jac8: fused multiply-adds,
the cubic basis from span polynomials) are held to TOL_REL = 1e-12 of the largest |C| (and of the largest
|J| for the Jacobian) at each point; measured: about 3e-15 (docs/performance.md).
"""

import re

import numpy as np
import pytest

from icelab import schema
from icelab.config import Config
from icelab.dynamics.plant import plant_derivative
from icelab.fast.aero_values import JAC_ROWS, evaluate_jac8, evaluate_values, evaluate_values8, fast_args
from icelab.fast.plant_nb import pack_plant, plant_deriv_nb
from icelab.sim.setup import build_plant, trim_plant

RTOL, ATOL = 1e-13, 1e-12
TOL_REL = 1e-12  # the fast lookups against icelab.aero.kernels.evaluate, of the point's largest |C| or |J|


@pytest.fixture(scope="module")
def models():
    cfg = Config()
    plant, lin = build_plant(cfg)
    return plant, lin, trim_plant(plant, cfg)


def _points(tp, n=40, seed=0):
    """Flight conditions around trim, some beyond the table envelope (the lookup clips there)."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        alpha = tp.alpha_deg + rng.uniform(-25.0, 40.0)
        beta = rng.uniform(-40.0, 40.0)
        delta = tp.delta + rng.uniform(-50.0, 50.0, size=tp.delta.size)
        yield alpha, beta, delta, *rng.uniform(-0.05, 0.05, size=3)


@pytest.mark.parametrize("kind", ["linear", "cubic"])
def test_values_only_lookup_matches_evaluate(models, kind):
    plant, lin, tp = models
    model = plant.aero if kind == "cubic" else lin
    C = np.zeros(6)
    for alpha, beta, delta, p, q, r in _points(tp):
        ref, _ = model.coefficients_and_jacobian(alpha, beta, delta, p, q, r)
        evaluate_values(alpha, beta, delta, p, q, r, *model.kernel_args, C)
        np.testing.assert_allclose(C, ref, rtol=RTOL, atol=ATOL)


def _close(a, ref) -> bool:
    return bool(np.max(np.abs(a - ref)) <= TOL_REL * np.max(np.abs(ref)))


def test_fast_values_lookup_matches_evaluate_to_the_stated_tolerance(models):
    """evaluate_values8 (8-lane fused multiply-adds, the basis from span polynomials) against evaluate."""
    plant, _, tp = models
    ak = fast_args(plant.aero)
    C = np.zeros(6)
    for alpha, beta, delta, p, q, r in _points(tp, n=200, seed=2):
        ref, _ = plant.aero.coefficients_and_jacobian(alpha, beta, delta, p, q, r)
        evaluate_values8(alpha, beta, delta, p, q, r, *ak, C)
        assert _close(C, ref), C - ref


@pytest.mark.parametrize("kind", ["linear", "cubic"])
def test_fast_lookup_with_the_jacobian_matches_evaluate_to_the_stated_tolerance(models, kind):
    """evaluate_jac8 (the controller's and INDIPI's lookup) against evaluate, C and J's moment rows."""
    plant, lin, tp = models
    model = plant.aero if kind == "cubic" else lin
    ak = fast_args(model)
    C, J = np.zeros(6), np.zeros((6, schema.N_EFF))
    for alpha, beta, delta, p, q, r in _points(tp, n=200, seed=3):
        ref_C, ref_J = model.coefficients_and_jacobian(alpha, beta, delta, p, q, r)
        evaluate_jac8(alpha, beta, delta, p, q, r, *ak, C, J)
        lo, hi = JAC_ROWS  # the moment rows, all the controllers' moment model reads; the others stay zero
        assert _close(C, ref_C) and _close(J[lo:hi], ref_J[lo:hi]), (C - ref_C, J - ref_J)
        assert not J[:lo].any() and not J[hi:].any()


def test_fast_lookups_are_the_same_bits_on_every_call(models):
    """Reruns are bit for bit: the same point gives the same bits whatever was evaluated before (the span hint)."""
    plant, _, tp = models
    ak = fast_args(plant.aero)
    pts = list(_points(tp, n=20, seed=4))
    first, again = [], []
    for out, order in ((first, pts), (again, pts[::-1])):
        for alpha, beta, delta, p, q, r in order:
            C, J = np.zeros(6), np.zeros((6, schema.N_EFF))
            evaluate_jac8(alpha, beta, delta, p, q, r, *ak, C, J)
            C8 = np.zeros(6)
            evaluate_values8(alpha, beta, delta, p, q, r, *ak, C8)
            out.append(np.concatenate([C, J.ravel(), C8]))
    assert all(np.array_equal(a, b) for a, b in zip(first, again[::-1]))


def test_compiled_plant_derivative_matches_reference(models):
    plant, _, tp = models
    rng = np.random.default_rng(1)
    prm = pack_plant(plant)
    ak = fast_args(plant.aero)
    C, Jc, Fv, Mb, out = np.zeros(6), np.zeros((6, 11)), np.zeros(3), np.zeros(3), np.zeros(schema.N_STATE)
    for _ in range(20):
        x = tp.state()
        x[1:4] += rng.uniform(-0.05, 0.05, size=3)
        x[6:9] = rng.uniform(-0.3, 0.3, size=3)
        x[12:23] += rng.uniform(-5.0, 5.0, size=11)
        x[23:34] = rng.uniform(-100.0, 100.0, size=11)
        u = tp.delta + rng.uniform(-20.0, 20.0, size=11)
        d = rng.uniform(-0.1, 0.1, size=3)
        ref = plant_derivative(x, u, tp.thrust_lbf, d, plant)
        for want_jac in (False, True):
            plant_deriv_nb(x, u, tp.thrust_lbf, d, prm, ak, C, Jc, Fv, Mb, out, want_jac)
            np.testing.assert_allclose(out, ref, rtol=RTOL, atol=ATOL * np.abs(ref).max())


def test_stale_kernel_cache_is_dropped_when_a_source_changes(tmp_path, monkeypatch):
    """numba keys a cached kernel on its own file only; icelab.kernel_cache drops it when any source changes."""
    from icelab import kernel_cache as cache

    monkeypatch.setattr(cache, "cache_dirs", lambda: [tmp_path])
    files = [tmp_path / "loop_nb.run_loop_nb-1.py311.nbi", tmp_path / "loop_nb.run_loop_nb-1.py311.1.nbc"]
    other = tmp_path / "elsewhere.f-1.py311.nbi"
    for f in (*files, other):
        f.write_text("x")
    (tmp_path / cache.STAMP).write_text(cache.sources_digest() + "\n")
    assert not cache.ensure_fresh() and all(f.exists() for f in files)  # sources unchanged: kept
    (tmp_path / cache.STAMP).write_text("an older digest\n")
    assert cache.ensure_fresh() and not any(f.exists() for f in files) and other.exists()
    assert (tmp_path / cache.STAMP).read_text().strip() == cache.sources_digest()


def test_every_compiled_module_is_in_the_cache_check():
    """A kernel module missing from icelab.kernel_cache would keep stale compiled code after an edit: every module
    of icelab with compiled functions (the laws read icelab.layout) is hashed and has its cache files dropped."""
    from pathlib import Path

    from icelab import kernel_cache as cache

    root = Path(cache.__file__).parent
    compiled = sorted(
        str(f.relative_to(root).with_suffix("")) for f in root.rglob("*.py")
        if "__pycache__" not in f.parts and re.search(r"@(numba\.)?njit|= njit\(", f.read_text())
    )  # fmt: skip
    assert len(compiled) > 10 and set(compiled) <= set(cache.MODULES), set(compiled) - set(cache.MODULES)
    assert all(f"{m}.py" in cache.SOURCES for m in compiled), [m for m in compiled if f"{m}.py" not in cache.SOURCES]
    assert {root / m.split("/")[0] / "__pycache__" for m in compiled} <= set(cache.cache_dirs())


def test_closed_form_min_norm_step_is_the_pseudo_inverse():
    """INDIPI's pinv step B^+ r in closed form (icelab.control.allocation.min_norm_step) against numpy's SVD
    pseudo-inverse; a rank-deficient B is left to the SVD (returns False)."""
    from icelab.control.allocation import min_norm_step as min_norm_step_nb

    rng = np.random.default_rng(3)
    out = np.zeros(11)
    for _ in range(50):
        B, r = rng.normal(size=(3, 11)) * rng.uniform(0.01, 100.0, size=(3, 1)), rng.normal(size=3)
        assert min_norm_step_nb(B, r, out)
        np.testing.assert_allclose(out, np.linalg.pinv(B, rcond=1e-10) @ r, rtol=1e-10, atol=1e-12 * np.abs(out).max())
    B[2] = 2.0 * B[0]  # rank 2
    out[:] = 7.0
    assert not min_norm_step_nb(B, r, out) and np.all(out == 7.0)


def test_find_span_with_any_hint_is_find_span(models):
    """A hint (the last call's span) never changes the span found, right or wrong, in or out of range."""
    from numba import njit

    from icelab.aero.kernels import find_span

    @njit
    def both(x, t, t0, k, n, hint):
        return find_span(x, t, t0, k, n), find_span(x, t, t0, k, n, hint)

    plant, lin, _ = models
    rng = np.random.default_rng(4)
    for model in (plant.aero, lin):
        k, knots, koff, ncoef = model.kernel_args[:4]
        for a in range(len(koff)):
            t = knots[koff[a] : koff[a] + ncoef[a] + k + 1]
            xs = np.concatenate([rng.uniform(t[0] - 5, t[-1] + 5, 200), t, [t[k], t[ncoef[a]]]])
            for x in xs:
                for hint in (-1, 0, k - 1, k, int(rng.integers(k, ncoef[a])), ncoef[a] - 1, ncoef[a], 10**6):
                    plain, hinted = both(x, knots, koff[a], k, ncoef[a], hint)
                    assert plain == hinted, (a, x, hint)


def test_the_reference_engine_checks_the_cache_too():
    """The reference engine imports icelab.control, not icelab.fast, and icelab.control's compiled laws read the
    layout's offsets: importing it runs the same check (icelab.kernel_cache.ensure_fresh)."""
    import subprocess
    import sys

    code = (
        "import sys, icelab.kernel_cache as k; calls = []; f = k.ensure_fresh; "
        "k.ensure_fresh = lambda: calls.append(1) or f(); import icelab.control.adp; "
        "print(len(calls), any(m.startswith('icelab.fast') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["1", "False"]
