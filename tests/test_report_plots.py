"""Plotting functions: short synthetic runs in, Figures with titles, unit labels, legends, limits out."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from report_synth import synth_run

from icelab import schema
from icelab.report import figures, plots, sweep
from icelab.report.api import read_summary


def _texts(fig: Figure) -> list[str]:
    out = [t.get_text() for t in fig.texts]
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        if ax.get_legend():
            out += [t.get_text() for t in ax.get_legend().get_texts()]
    for leg in fig.legends:
        out += [t.get_text() for t in leg.get_texts()]
    return out


def _legend_labels(fig: Figure) -> list[str]:
    labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    return labels + [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]


@pytest.fixture(scope="module")
def trio():
    return [
        synth_run("adp", seed=0),
        synth_run("indipi", seed=1),
        synth_run("proportional", seed=2, diverge_at=2.0),
    ]


@pytest.mark.parametrize(
    "fn, units",
    [
        (plots.plot_attitude, ["(deg)"]),
        (plots.plot_rates, ["(deg/s)"]),
        (plots.plot_rate_error, ["(deg/s)"]),
        (plots.plot_effector_cost, ["deg$^2$"]),
        (plots.plot_effectors, ["(deg)"]),
        (plots.plot_critic_weights, ["(-)"]),
    ],
)
def test_time_plots_have_titles_units_and_legends(fn, units, trio):
    for arg in (trio[0], trio):
        fig = fn(arg)
        assert isinstance(fig, Figure)
        texts = _texts(fig)
        assert all(ax.get_title() for ax in fig.axes if ax.axison), "every panel has a title"
        assert any("t (s)" == t for t in texts), "time axis labelled with its unit"
        assert all(any(u in t for t in texts) for u in units), texts
        assert _legend_labels(fig), "a legend"


def test_overlay_labels_every_run_and_marks_divergence(trio):
    fig = plots.plot_attitude(trio)
    labels = _legend_labels(fig)
    assert {"adp", "indipi", "proportional"} <= set(labels)
    assert "command" in labels  # one shared command: same attitude command for all three
    assert any("diverged" in lab and "t = 2 s" in lab for lab in labels)
    vlines = [line for ax in fig.axes for line in ax.get_lines() if list(line.get_xdata()) == [2.0, 2.0]]
    assert len(vlines) == 3  # one per panel


def test_rate_commands_differ_per_run_so_each_is_drawn(trio):
    a, b = trio[0], synth_run("indipi", seed=1)
    b.data["p_c_dps"] = b["p_c_dps"] + 1.0
    labels = _legend_labels(plots.plot_rates([a, b]))
    assert "command (adp)" in labels and "command (indipi)" in labels


def test_effectors_have_all_eleven_panels_with_limit_lines(trio):
    fig = plots.plot_effectors(trio[:2], zoom=False)
    panels = [ax for ax in fig.axes if ax.axison]
    assert len(panels) == schema.N_EFF == 11
    for k, ax in enumerate(panels):
        lo, hi = schema.EFFECTOR_MIN_DEG[k], schema.EFFECTOR_MAX_DEG[k]
        assert schema.EFFECTORS[k] in ax.get_title()
        flat = {float(line.get_ydata()[0]) for line in ax.get_lines() if len(set(line.get_ydata())) == 1}
        assert {lo, hi} <= flat, f"limit lines of {schema.EFFECTORS[k]}"
        bottom, top = ax.get_ylim()
        assert bottom < lo and top > hi, "limits in view"
    zoomed = plots.plot_effectors(trio[0])  # the default: each panel scaled to its data
    assert zoomed.axes[6].get_ylim()[1] < 60.0  # amt_l moves +-2 deg: zoomed in, limit off-scale


def test_zoomed_effector_panels_show_a_limit_the_data_come_near(trio):
    from dataclasses import replace

    k = 6
    hi = schema.EFFECTOR_MAX_DEG[k]
    data = dict(trio[0].data)
    col = schema.TS_DELTA[k]
    data[col] = np.linspace(hi - 10.0, hi - 1.5, len(data[col]))  # up to 1.5 deg under its limit: near
    ax = plots.plot_effectors(replace(trio[0], data=data)).axes[k]
    bottom, top = ax.get_ylim()
    assert top > hi and bottom > schema.EFFECTOR_MIN_DEG[k] and top - bottom < 0.5 * hi


def test_critic_weights_skip_runs_without_a_critic(trio):
    indipi = trio[1]
    assert not plots.has_critic(indipi) and plots.has_critic(trio[0])
    assert plots.plot_critic_weights(indipi) is None
    assert plots.plot_critic_weights([trio[1], trio[2]]) is None  # proportional synth has no weights either
    fig = plots.plot_critic_weights([trio[0], indipi])  # only the ADP run remains: one panel per weight
    assert {ax.get_title() for ax in fig.axes} >= {f"W{i}" for i in range(1, 8)}


def test_critic_weights_overlay_has_a_panel_per_weight():
    runs = [synth_run("adp", delta_bar=d, label=f"delta_bar={d}") for d in (5.6, 17.8)]
    fig = plots.plot_critic_weights(runs)
    assert [ax.get_title() for ax in fig.axes][:7] == [f"W{i}" for i in range(1, 8)]
    assert {"delta_bar=5.6", "delta_bar=17.8"} <= set(_legend_labels(fig))


def test_plotting_never_modifies_the_stored_data(trio):
    before = {k: v.copy() for k, v in trio[0].data.items()}
    long = synth_run("adp", n=6000)
    long_before = {k: v.copy() for k, v in long.data.items()}
    for fn in (plots.plot_attitude, plots.plot_rates, plots.plot_effectors, plots.plot_critic_weights):
        fn([trio[0], long])
    for ref, run in ((before, trio[0]), (long_before, long)):
        for k, v in ref.items():
            np.testing.assert_array_equal(run[k], v, err_msg=k)
    assert len(long.t) == 6000


def test_decimation_keeps_extremes_and_bounds_points():
    t = np.linspace(0.0, 50.0, 20001)
    y = np.sin(t)
    y[12345] = 9.0  # a single spike must survive
    y[777] = -7.0
    y0 = y.copy()
    td, yd = figures.decimate(t, y, max_points=1000)
    assert len(td) <= 1000 and len(td) == len(yd)
    assert yd.max() == 9.0 and yd.min() == -7.0
    assert np.all(np.diff(td) >= 0)
    np.testing.assert_array_equal(y, y0)
    short_t, short_y = figures.decimate(t[:50], y[:50])
    np.testing.assert_array_equal(short_y, y[:50])
    tn, yn = figures.decimate(t, np.full_like(t, np.nan), max_points=100)
    assert np.all(np.isnan(yn)) and len(tn) <= 100


def test_dollar_in_a_label_is_not_mathtext():
    run = synth_run("adp", label="cost $5 run $x")
    fig = plots.plot_effector_cost(run)
    svg = figures.figure_to_svg(fig)  # mathtext would fail to parse or render differently
    assert "cost $5 run $x" in svg


def test_figure_html_svg_or_png_fallback(trio):
    fig = plots.plot_effector_cost(trio[0])
    svg = figures.figure_html(fig, alt="cost <b>")
    assert svg.startswith("<svg ") and 'aria-label="cost &lt;b&gt;"' in svg and "<?xml" not in svg
    png = figures.figure_html(fig, alt="x", max_svg_bytes=10)
    assert png.startswith('<img src="data:image/png;base64,')


def test_metrics_vs_param_marks_failed_runs(tmp_path):
    from report_synth import write_sweep_dir

    summary = read_summary(write_sweep_dir(tmp_path, n=100, failed=True))
    params, metrics = sweep.split_columns(summary)
    assert params == ["controller.adp.delta_bar"]
    assert "run_id" not in metrics and "status" not in metrics and "reason" not in metrics
    assert "m.rms_p_err_dps" in metrics
    head = sweep.headline_metrics(summary, metrics)
    assert [sweep.metric_name(h) for h in head] == [
        "W_converged", "W_settle_time_s", "t_fail_s", "effector_cost_integral",
        "rms_alpha_err_deg", "rms_mu_err_deg", "n_effectors_active",
    ]  # fmt: skip
    fig = sweep.plot_metrics_vs_param(summary, params[0], head)
    assert "diverged / failed" in _legend_labels(fig)
    assert fig.axes[0].get_xscale() == "log"  # 5.6 .. 99 spans a decade
    assert [t.get_text() for t in fig.axes[0].get_yticklabels()] == ["no", "yes"]  # "True"/"False" text
    assert fig.axes[0].get_title() == "W_converged" and fig.axes[2].get_ylabel() == "t_fail_s (s)"


def test_split_columns_without_prefix():
    import pandas as pd

    frame = pd.DataFrame({"run_id": ["a"], "sim.dt_s": [0.01], "status": ["completed"], "rms": [1.0]})
    assert sweep.split_columns(frame) == (["sim.dt_s"], ["rms"])
    assert sweep.split_columns(frame, params=["rms"]) == (["rms"], ["sim.dt_s"])


def test_swept_params_are_the_varying_ones():
    import pandas as pd

    frame = pd.DataFrame(
        {
            "run_id": ["a", "b"],
            "status": ["completed"] * 2,
            "delta_bar": [5.6, 17.8],  # the store names a param as typed (a short name here)
            "sim.duration_s": [8, 8],
            "m.status": ["completed"] * 2,
            "m.t_fail_s": [None, 1.0],
        }
    )
    params, metrics = sweep.split_columns(frame)
    assert params == ["delta_bar", "sim.duration_s"] and metrics == ["m.t_fail_s"]  # m.status is not a metric
    assert sweep.swept(frame, params) == ["delta_bar"]


def _grid_summary():
    import pandas as pd

    rows = [
        {"run_id": f"r{d}-{s}", "status": "completed", "controller.adp.delta_bar": d, "sim.seed": s, "m.cost": d + s}
        for s in (3, 1, 2)  # row order is not x order
        for d in (17.8, 5.6)
    ]
    return pd.DataFrame(rows)


def test_a_2d_sweep_averages_seeds_and_colours_groups():
    summary = _grid_summary()
    varied = ["controller.adp.delta_bar", "sim.seed"]
    fig = sweep.plot_metrics_vs_param(summary, "controller.adp.delta_bar", ["m.cost"], others=varied)
    (mean,) = [line for line in fig.axes[0].get_lines() if line.get_label() == "mean of completed runs"]
    assert list(mean.get_xdata()) == [5.6, 17.8]
    np.testing.assert_allclose(mean.get_ydata(), [7.6, 19.8], rtol=1e-12)  # mean over seeds 1, 2, 3
    assert fig.axes[0].collections, "the min-max band over seeds"
    by_seed = sweep.plot_metrics_vs_param(summary, "sim.seed", ["m.cost"], others=varied)
    lines = {line.get_label(): line for line in by_seed.axes[0].get_lines() if not line.get_label().startswith("_")}
    assert set(lines) == {"delta_bar=5.6", "delta_bar=17.8"}
    assert lines["delta_bar=5.6"].get_color() != lines["delta_bar=17.8"].get_color()
    for line in lines.values():  # joined in x order: no zigzag
        assert list(line.get_xdata()) == [1, 2, 3]


@pytest.mark.parametrize(
    "fn",
    [plots.plot_attitude, plots.plot_rates, plots.plot_rate_error, plots.plot_effector_cost, plots.plot_effectors,
     plots.plot_critic_weights, lambda runs: plots.plot_signal(runs, "q_dps", "q_c_dps")],
)  # fmt: skip
def test_time_plots_draw_each_run_whole(fn, trio):
    """No fixed time window on run and comparison pages: every drawn time series (more than two points) starts
    at its run's first sample and ends at its last, for one run and for the three overlaid."""
    for arg in ([trio[0]], trio):
        spans = {(float(r.t[0]), float(r.t[-1])) for r in arg}
        lines = [ln for ax in fn(arg).axes for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
        assert lines
        for ln in lines:
            x = np.asarray(ln.get_xdata(), dtype=float)
            assert (float(x.min()), float(x.max())) in spans, (ln.get_label(), x.min(), x.max(), spans)
