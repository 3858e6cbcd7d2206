"""Critic diagnostics (icelab.sim.critic_diag) and their run-page figures (icelab.report.critic_plots).

Source of truth for the W_dot split: the recorded weights. The ten terms are an exact decomposition of the update
law's W_dot; integrated with the rectangle rule over the rows they must add up to the recorded change of every
weight to within the time discretisation (SPLIT_RTOL of the largest change, measured ~1e-4 on these runs).
"""

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab import schema
from icelab.report import critic_plots
from icelab.sim import critic_diag
from icelab.sim.loop import simulate
from icelab.sim.setup import to_config

SPLIT_RTOL = 2e-3


@pytest.fixture(scope="module")
def sim1_short():
    return simulate(make_cfg("adp", 5.0, **{"interpolation.controller": "linear"}))


def _total(split, i):
    return sum(split[side][t][i] for side in ("measured", "model_error") for t in split[side])


def test_W_dot_split_adds_up_to_the_recorded_change(sim1_short):
    split = sim1_short.metrics["W_dot_split"]
    change = np.array(split["W_change"])
    total = np.array([_total(split, i) for i in range(7)])
    assert np.max(np.abs(change)) > 1.0  # W1 moves in 5 s
    np.testing.assert_allclose(total, change, rtol=0, atol=SPLIT_RTOL * np.max(np.abs(change)))
    np.testing.assert_allclose(split["split_residual"], change - total, rtol=1e-9, atol=1e-12)


def test_lambda_split_effort_is_the_recorded_deflections():
    """regressor_input=position: the effort part of Lambda is R |pos - trim|^2 of the recorded positions (deg)."""
    r = simulate(make_cfg("adp", 1.0, **{"controller.adp.regressor_input": "position"}))
    parts = critic_diag.lambda_parts(r.data, to_config(r.config))
    pos = np.column_stack([r[c] for c in schema.TS_DELTA])
    np.testing.assert_allclose(parts["effort_cost"], np.sum((pos - pos[0]) ** 2, axis=1), rtol=0, atol=1e-9)
    np.testing.assert_allclose(
        parts["tracking_cost"], 5.0 * (r["e_p_rps"] ** 2 + r["e_q_rps"] ** 2 + r["e_r_rps"] ** 2)
    )


def test_measured_edot_is_the_derivative_of_the_recorded_rates(sim1_short):
    """Rebuilt from moments (eq. 5): against a central difference of the recorded p, q, r and the x2_d rate."""
    r = sim1_short
    ed = critic_diag.measured_edot(r.data, to_config(r.config))
    rad, dt = np.pi / 180.0, 0.01
    w = np.column_stack([r["p_dps"], r["q_dps"], r["r_dps"]]) * rad
    x2_c = np.column_stack([r["p_c_dps"], r["q_c_dps"], r["r_c_dps"]]) * rad
    fd = (w[2:] - w[:-2]) / (2 * dt) - 3.0 * (x2_c[1:-1] - w[1:-1])
    scale = np.max(np.abs(ed))
    # tolerance: the central difference's O(dt^2) error (rates vary on ~0.1 s: ~1e-2 of the peak)
    assert np.max(np.abs(ed[1:-1] - fd)) < 0.02 * scale


def test_model_error_metrics_are_from_the_columns(sim1_short):
    r, m = sim1_short, sim1_short.metrics
    err = r["edot_model_p_rps2"] - critic_diag.measured_edot(r.data, to_config(r.config))[:, 0]
    assert m["edot_model_err_rms_p_rps2"] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-12)
    assert m["edot_model_err_corr_e_p"] == pytest.approx(np.corrcoef(err, r["e_p_rps"])[0, 1], rel=1e-9)
    C = np.array(m["regressor_corr"], dtype=float)
    assert C.shape == (7, 7) and np.allclose(np.diag(C), 1.0) and np.allclose(C, C.T)
    assert 0.0 <= m["lambda_min_P_norm_quad_final"] <= 1.0  # normalised: diagonal 1, so lambda_min in [0, 1]


def test_critic_figures_draw_for_a_learning_run_and_skip_without_diagnostics(sim1_short):
    for fn in (critic_plots.plot_weight_split, critic_plots.plot_model_error, critic_plots.plot_regressor_corr):
        assert fn(sim1_short) is not None
    bare = simulate(make_cfg("indipi", 0.2))
    for fn in (critic_plots.plot_weight_split, critic_plots.plot_model_error, critic_plots.plot_weight_panels):
        assert fn(bare) is None
    fig = critic_plots.plot_weight_panels(sim1_short)
    assert {ax.get_title() for ax in fig.axes} >= {f"W{i}" for i in range(1, 8)}


def test_time_on_a_stop_reads_the_claims_keys_when_present(sim1_short):
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    critic_plots._stops(ax, {**sim1_short.metrics, "frac_on_stop_ssd_l": 0.6})
    assert ax.get_title() == "time on a stop"
    assert ax.patches[4].get_width() == 0.6  # ssd_l is the fifth effector


def _broadcast_regressors(E, e, e_dot):
    """The formula regressors() replaced (np.power with an exponent array): the source of truth here."""
    psi = np.prod(e[:, None, :] ** E[None], axis=2)
    grad_e = np.zeros_like(psi)
    for i in range(E.shape[1]):
        Ei = E.copy()
        has = Ei[:, i] > 0
        Ei[has, i] -= 1
        grad_e += np.where(has[None], E[None, :, i] * np.prod(e[:, None, :] ** Ei[None], axis=2), 0.0) * e_dot[:, [i]]
    return psi, grad_e


@pytest.mark.parametrize(
    "E", [critic_diag.C.PAPER_BASIS.exponents, np.array([[0, 0, 0], [3, 0, 1], [4, 2, 0], [0, 0, 5], [1, 1, 1]])]
)
def test_regressors_are_the_broadcast_power_formula(E):
    """The law's regressor (icelab.control.critic) per row against a broadcast numpy formula, within rounding:
    the vectorised np.power loop is 1 ulp off in ~3 % of the squares, and the gradient is a sum of three terms
    (tolerance: 1e-12 of the sum of their magnitudes)."""
    rng = np.random.default_rng(7)
    e = rng.normal(size=(4000, 3)) * 10.0 ** rng.uniform(-8, 2, size=(4000, 3))
    e_dot = rng.normal(size=(4000, 3))
    basis = critic_diag.C.PolynomialBasis(E)
    (grad,), _ = critic_diag.law_regressors(basis, e, [e_dot], [0.0])
    psi = np.array([basis.psi(z) for z in e])
    want_psi, want_grad = _broadcast_regressors(E, e, e_dot)
    np.testing.assert_allclose(psi, want_psi, rtol=1e-12, atol=0)
    _, abs_grad = _broadcast_regressors(E, np.abs(e), np.abs(e_dot))
    assert np.all(np.abs(grad - want_grad) <= 1e-12 * abs_grad)
    (Yv,), _ = critic_diag.law_regressors(basis, e, [e_dot], [0.7])
    for t in range(0, len(e), 397):  # and row by row the critic's own law, to the bit
        assert np.array_equal(grad[t], critic_diag.C.regressor(basis, e[t], e_dot[t], 0.0))
        assert np.array_equal(Yv[t], critic_diag.C.regressor(basis, e[t], e_dot[t], 0.7))


def _forward_split_terms(data, a_meas, b_err, cfg, K, decay, gain):
    """The W_dot terms as the module docstring defines them: -K h sum_{k>=1} F[x]_k (or F[Y z^T]_k W_k), F run
    forwards over every row (scipy's lfilter), the (n, l, l) products built in full."""
    from scipy.signal import lfilter

    h, nw = float(cfg.sim.dt_s), a_meas.shape[1]
    W = np.column_stack([data[f"W{i}"] for i in range(1, nw + 1)])
    F = lambda x: lfilter([gain], [1.0, -decay], x, axis=0)  # noqa: E731
    out = {}
    for side, Ys in zip(critic_diag.SIDES, (a_meas, b_err)):
        part = {name: F(Ys * lam[:, None])[1:].sum(axis=0) for name, lam in critic_diag.lambda_parts(data, cfg).items()}
        for name, z in {"bellman_measured": a_meas, "model_error": b_err}.items():
            part[name] = np.einsum("kij,kj->i", F(Ys[:, :, None] * z[:, None, :])[1:], W[1:])
        out[side] = {name: -K * h * v for name, v in part.items()}
    return out


def test_W_dot_split_is_the_forward_filtered_definition(sim1_short):
    """_split sums the filter against the backward-filtered weights (its adjoint): the same sums in another
    order, so equal to 1e-12 of the largest term (measured ~1e-14 on a 50 s run)."""
    r = sim1_short
    cfg = to_config(r.config)
    a = cfg.controller.adp
    e = np.column_stack([r[f"e_{ax}_rps"] for ax in "pqr"])
    edm = np.column_stack([r[f"edot_model_{ax}_rps2"] for ax in "pqr"])
    basis = critic_diag._basis(cfg)
    ed = critic_diag.measured_edot(r.data, cfg)
    (a_meas, b_err), _ = critic_diag.law_regressors(basis, e, [ed, edm - ed], [a.v_per_s, 0.0])
    h, k = float(cfg.sim.dt_s), float(a.k_filter_per_s)
    decay, gain = float(np.exp(-k * h)), h * critic_diag.C.phi(k * h)
    K = np.asarray(r.metrics["K_eff"])
    args = (r.data, a_meas, b_err, cfg, K, decay, gain)
    got, want = critic_diag._split(*args), _forward_split_terms(*args)
    scale = max(np.max(np.abs(v)) for side in want.values() for v in side.values())
    for side, terms in want.items():
        assert set(got[side]) == set(terms)
        for name, v in terms.items():
            np.testing.assert_allclose(got[side][name], v, rtol=0, atol=1e-12 * scale, err_msg=f"{side} {name}")
    assert got == r.metrics["W_dot_split"]


def test_the_backward_filter_is_the_adjoint_of_the_forward_one_from_row_1():
    """sum_{k>=1} F[x]_k . U_k = gain sum_j x_j . A_j for any x, U (row 0 of x counts, row 0 of U does not)."""
    from scipy.signal import lfilter

    rng = np.random.default_rng(5)
    x, U = rng.normal(size=(300, 4)), rng.normal(size=(300, 4))
    gain, decay = 0.0125, 0.9875
    want = np.sum(lfilter([gain], [1.0, -decay], x, axis=0)[1:] * U[1:])
    got = gain * np.sum(x * critic_diag._sum_filtered_against(U, decay))
    assert got == pytest.approx(want, rel=1e-12)


def _corr(x: np.ndarray, y: np.ndarray) -> float:
    """The definition, one axis at a time (what critic_diagnostics computed before _corr_rows)."""
    sx, sy = np.std(x), np.std(y)
    return float(np.mean((x - x.mean()) * (y - y.mean())) / (sx * sy)) if sx > 0 and sy > 0 else float("nan")


@pytest.mark.parametrize("n", [1, 2, 7, 1000, 5000, 20001])
def test_row_correlations_and_row_means_are_the_one_dimensional_ones_to_the_bit(n):
    """The per-axis metrics reduce the three axes as the rows of one array: the same bits as reducing each axis
    alone (numpy sums a contiguous row as it sums a 1-D array), constant rows (NaN) and lengths past numpy's
    buffer size included."""
    rng = np.random.default_rng(n)
    x, y = rng.normal(size=(3, n)) * 1e-3, rng.normal(size=(3, n)) + 5.0
    x[2] = 0.25  # a constant row: no correlation
    rows = critic_diag._corr_rows(x, y)
    for i in range(3):
        one = _corr(x[i], y[i])
        assert (np.isnan(one) and np.isnan(rows[i])) or one == rows[i], (i, one, rows[i])
        assert np.mean(x**2, axis=1)[i] == np.mean(x[i] ** 2)
    assert critic_diag._clean(np.array([[1.0, np.nan], [np.inf, -0.0]])) == [[1.0, None], [None, -0.0]]
    assert critic_diag._clean(np.float64(np.nan)) is None and critic_diag._clean(2.5) == 2.5


def test_weight_panels_of_a_run_that_does_not_learn_draw_without_a_log_axis_warning(sim1_short):
    import warnings

    lam_panel = lambda fig: next(ax for ax in fig.axes if "lambda" in ax.get_title())  # noqa: E731
    assert lam_panel(critic_plots.plot_weight_panels(sim1_short)).get_yscale() == "log"  # a learning run

    frozen = simulate(make_cfg("proportional", 0.2))  # P stays 0: lambda_min is 0 at every row
    assert not (np.abs(frozen["lambda_min_P"]) > 0).any()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # matplotlib's "no positive values ... cannot be log-scaled"
        fig = critic_plots.plot_weight_panels(frozen)
        fig.canvas.draw()
    panel = lam_panel(fig)
    assert panel.get_yscale() == "linear"
    assert any("P = 0" in t.get_text() for t in panel.texts)
