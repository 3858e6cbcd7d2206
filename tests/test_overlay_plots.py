"""Sweep and overlay figures where runs diverged: limits from the completed runs, the rest drawn at the edge and
named in the legend, means over completed runs, categories as points, legends inside the figure, and log-axis
tick labels that do not run into each other."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from report_synth import synth_run

from icelab.report import plots, sweep
from icelab.report.overlay import BEYOND_LABEL
from icelab.report.study import plot_frontier


def _summary(diverged_value: float = 16000.0) -> pd.DataFrame:
    rows = []
    for d in (5.6, 17.8, 56.4):
        for s in (1, 2, 3):
            bad = d == 56.4 and s == 3
            rows.append({
                "run_id": f"r{d}-{s}", "status": "diverged" if bad else "completed",
                "controller.adp.delta_bar": d, "sim.seed": s,
                "m.W_max_abs": diverged_value if bad else d / 10 + s,
                "m.W_settle_time_s": 0.0 if bad else 10.0 + s,
            })  # fmt: skip
    return pd.DataFrame(rows)


def _labels(fig) -> list[str]:
    return [t.get_text() for leg in fig.legends for t in leg.get_texts()]


def _drawn(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def test_a_diverged_value_is_drawn_at_the_edge_and_the_axis_spans_the_completed_runs():
    varied = ["controller.adp.delta_bar", "sim.seed"]
    fig = sweep.plot_metrics_vs_param(_summary(), varied[0], ["m.W_max_abs", "m.W_settle_time_s"], others=varied)
    lo, hi = fig.axes[0].get_ylim()
    assert hi < 10 and lo > 0, (lo, hi)  # the completed runs span 1.56 .. 7.64
    edge = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == BEYOND_LABEL]
    assert len(edge) == 1 and list(edge[0].get_ydata()) == [hi]
    assert BEYOND_LABEL in _labels(fig) and "diverged / failed" not in _labels(fig)  # the only bad one is beyond
    # W_settle_time_s = 0 of the diverged run is not averaged in: the mean at 56.4 is that of seeds 1 and 2
    (mean,) = [ln for ln in fig.axes[1].get_lines() if ln.get_label() == "mean of completed runs"]
    np.testing.assert_allclose(mean.get_ydata(), [12.0, 12.0, 11.5], rtol=1e-12)
    inside = sweep.plot_metrics_vs_param(_summary(7.0), varied[0], ["m.W_max_abs"], others=varied)
    assert "diverged / failed" in _labels(inside) and BEYOND_LABEL not in _labels(inside)  # nothing cut


def test_categories_are_points_not_lines():
    rows = [
        {"run_id": f"{c}{s}", "status": "completed", "command": c, "sim.seed": s, "m.rms": i + s / 10}
        for i, c in enumerate(("mu_step", "alpha_doublet", "turn"))
        for s in (1, 2)
    ]
    summary = pd.DataFrame(rows)
    for others in ([], ["command", "sim.seed"]):
        fig = sweep.plot_metrics_vs_param(summary, "command", ["m.rms"], others=others)
        named = [ln for ln in fig.axes[0].get_lines() if not ln.get_label().startswith("_")]
        assert named and all(ln.get_linestyle() == "None" for ln in named), [ln.get_linestyle() for ln in named]


def test_a_long_legend_stays_inside_the_figure_and_above_the_panels():
    name = "controller.adp.a_rather_long_parameter_name"
    rows = [
        {"run_id": f"{k}{g}", "status": "completed", "controller.adp.K": k, name: f"value_number_{g}", "m.rms": k + g}
        for k in (1.0, 2.0, 3.0)
        for g in range(15)
    ]
    varied = ["controller.adp.K", name]
    fig = sweep.plot_metrics_vs_param(pd.DataFrame(rows), varied[0], ["m.rms", "m.rms"], others=varied)
    renderer = _drawn(fig)
    (legend,) = fig.legends
    box = legend.get_window_extent(renderer)
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width, (box, fig.bbox)
    assert all(box.y0 >= ax.get_tightbbox(renderer).y1 - 1 for ax in fig.axes if ax.get_visible()), box


def test_the_weight_overlay_spans_the_completed_runs():
    runs = [synth_run("adp", seed=0, label="a"), synth_run("adp", seed=1, label="b")]
    bad = synth_run("adp", seed=2, label="c", diverge_at=2.0)
    bad.data["W1"] = bad.data["W1"] + np.linspace(0, 16000, len(bad.t))
    fig = plots.plot_critic_weights([*runs, bad])
    top = max(float(np.nanmax(r["W1"])) for r in runs)
    assert fig.axes[0].get_ylim()[1] < top + abs(top) + 10
    assert BEYOND_LABEL in _labels(fig)


def _overlapping(labels, renderer) -> list[tuple[str, str]]:
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in labels if t.get_visible() and t.get_text()]
    return [(a, b) for i, (a, ba) in enumerate(boxes) for b, bb in boxes[i + 1 :] if ba.overlaps(bb)]


def test_frontier_log_axis_labels_do_not_overlap():
    points = [
        {"family": fam, "gain_per_s": g, "status": "completed", "cost": c * (1 + 0.1 * g),
         "rms_deg": {a: r / g for a in ("alpha", "beta", "mu", "combined")}}
        for fam, c, r in (("adp", 0.005, 0.03), ("indipi-pinv", 0.006, 0.04), ("proportional", 0.0055, 3.0))
        for g in (2.0, 3.0, 5.0, 8.0)
    ]  # fmt: skip
    fig = plot_frontier(points)
    renderer = _drawn(fig)
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            shown = [t for t in axis.get_ticklabels(which="both") if t.get_text()]
            inside = [t for t, v in zip(axis.get_ticklabels(), axis.get_ticklocs(), strict=True) if lo <= v <= hi]
            assert len([t for t in inside if t.get_text()]) >= 2, [t.get_text() for t in shown]
            assert _overlapping(shown, renderer) == [], [t.get_text() for t in shown]
