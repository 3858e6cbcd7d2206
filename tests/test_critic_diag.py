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
