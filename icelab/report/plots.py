"""Time-series plots of the paper (section 5): one run or several overlaid, a Figure out.

Every function is pure: RunResult(s) in, ``matplotlib.figure.Figure`` out, nothing stored or
changed. Pass one run for a run page, a list to overlay runs on shared axes (ADP vs INDIPI vs
proportional, as in Figs. 6-13). Diverged runs get a dash-dot line at their loss-of-control time.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from icelab import schema
from icelab.report.figures import (
    COMMAND_STYLE,
    LIMIT_STYLE,
    as_runs,
    decimate,
    fit,
    mark_failure,
    mpl_text,
    new_figure,
    run_colors,
    run_label,
    styled,
    title_and_legend,
)
from icelab.report.overlay import mark_beyond, robust_limits, title_and_fitted_legend
from icelab.result import RunResult

Runs = RunResult | Sequence[RunResult]

# (state column, command column, y label, panel title)
ATTITUDE = (
    ("alpha_deg", "alpha_c_deg", r"$\alpha$ (deg)", "Angle of attack"),
    ("beta_deg", "beta_c_deg", r"$\beta$ (deg)", "Sideslip angle"),
    ("mu_deg", "mu_c_deg", r"$\mu$ (deg)", "Bank angle"),
)
RATES = (
    ("p_dps", "p_c_dps", "p (deg/s)", "Body-axis roll rate"),
    ("q_dps", "q_c_dps", "q (deg/s)", "Body-axis pitch rate"),
    ("r_dps", "r_c_dps", "r (deg/s)", "Body-axis yaw rate"),
)
WEIGHTS = tuple(f"W{i}" for i in range(1, 8))


def _line(ax, run: RunResult, column: str, **style) -> None:
    if column in run.data:
        ax.plot(*decimate(run.t, run[column]), **style)


def _run_style(runs: Sequence[RunResult], i: int) -> dict:
    """Colour and label of run i; the first run is drawn on top (the paper's ADP)."""
    color = run_colors(runs)[i]
    return {"color": color, "label": mpl_text(run_label(runs[i], i)), "zorder": 3 + len(runs) - i}


def _finish(ax, ylabel: str, title: str, xlabel: bool = True) -> None:
    ax.yaxis.set_major_locator(MaxNLocator(5))  # fewer ticks: lighter, and faster to draw
    ax.set_ylabel(ylabel)
    ax.set_title(title, y=1.0)  # fixed position: skips the costly automatic title placement
    if xlabel:
        ax.set_xlabel("t (s)")


def _tracking_panels(runs: Runs, panels, suptitle: str) -> Figure:
    """One panel per (state, command) pair; each run's state overlaid, commands dashed."""
    runs = as_runs(runs)
    fig = new_figure(9.0, 2.3 * len(panels))
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for k, (col, cmd, ylabel, title) in enumerate(panels):
        ax = axes[k]
        shared = all(_same(runs[0], r, cmd) for r in runs if cmd in r.data)
        for i, run in enumerate(runs):
            style = _run_style(runs, i)
            _line(ax, run, col, **style)
            if cmd in run.data and shared and i == 0:
                _line(ax, run, cmd, **COMMAND_STYLE, label="command", zorder=10)
            elif cmd in run.data and not shared:
                cmd_style = {"color": style["color"], "linestyle": "--", "linewidth": 0.9, "zorder": 10}
                _line(ax, run, cmd, **cmd_style, label=f"command ({style['label']})")
            mark_failure(ax, run, style["color"], style["label"] if len(runs) > 1 else "")
        _finish(ax, ylabel, title, xlabel=k == len(panels) - 1)
    fit(fig, top_in=1.0, hspace=0.45)
    title_and_legend(fig, suptitle, axes)
    return fig


def _same(a: RunResult, b: RunResult, column: str) -> bool:
    """Same values over the common time span (a diverged run is shorter)."""
    if column not in a.data:
        return False
    n = min(len(a[column]), len(b[column]))
    return bool(np.allclose(a[column][:n], b[column][:n], equal_nan=True))


@styled
def plot_attitude(runs: Runs) -> Figure:
    """alpha, beta, mu against their commands, deg (paper Figs. 6-8, 18-20)."""
    return _tracking_panels(runs, ATTITUDE, "Attitude tracking: x1 = (alpha, beta, mu) vs command")


@styled
def plot_rates(runs: Runs) -> Figure:
    """p, q, r against the rate commands p_c, q_c, r_c from the NDI outer loop, deg/s (Figs. 9-11, 21-23)."""
    return _tracking_panels(runs, RATES, "Body rates x2 = (p, q, r) vs rate command x2_c")


@styled
def plot_rate_error(runs: Runs) -> Figure:
    """Tracking error of x2_c: e2 = x2 - x2_c for p, q, r, deg/s (Fig. 12)."""
    runs = as_runs(runs)
    fig = new_figure(9.0, 6.0)
    axes = fig.subplots(3, 1, sharex=True)
    for k, (col, cmd, _, title) in enumerate(RATES):
        ax = axes[k]
        for i, run in enumerate(runs):
            if col in run.data and cmd in run.data:
                style = _run_style(runs, i)
                ax.plot(*decimate(run.t, run[col] - run[cmd]), **style)
                mark_failure(ax, run, style["color"], style["label"] if len(runs) > 1 else "")
        ax.axhline(0.0, color="black", linewidth=0.6)
        _finish(ax, f"{col[0]} - {col[0]}_c (deg/s)", f"{title}: tracking error", xlabel=k == 2)
    fit(fig, top_in=1.0, hspace=0.45)
    title_and_legend(fig, "Tracking error of x2_c", axes)
    return fig


@styled
def plot_effector_cost(runs: Runs) -> Figure:
    """delta^T R delta, the weighted quadratic sum of effector deflection (Fig. 13)."""
    runs = as_runs(runs)
    fig = new_figure(9.0, 3.0)
    ax = fig.subplots()
    for i, run in enumerate(runs):
        style = _run_style(runs, i)
        _line(ax, run, "effector_cost", **style)
        mark_failure(ax, run, style["color"], style["label"] if len(runs) > 1 else "")
    units = _delta_units(runs[0])
    _finish(ax, f"$\\delta^T R \\delta$ ({units}$^2$)", "Weighted quadratic sum of effector deflection")
    ax.legend(loc="upper right")
    fit(fig, top_in=0.35)
    return fig


def _delta_units(run: RunResult) -> str:
    adp = ((run.config or {}).get("controller") or {}).get("adp") or {}
    return str(adp.get("delta_units", "deg"))


@styled
def plot_signal(runs: Runs, column: str, command: str | None = None, title: str | None = None) -> Figure:
    """One stored column (and optionally its command) against time, e.g. p under proportional (Fig. 14)."""
    runs = as_runs(runs)
    fig = new_figure(9.0, 2.8)
    ax = fig.subplots()
    for i, run in enumerate(runs):
        style = _run_style(runs, i)
        _line(ax, run, column, **style)
        mark_failure(ax, run, style["color"], style["label"] if len(runs) > 1 else "")
    if command and command in runs[0].data:
        _line(ax, runs[0], command, **COMMAND_STYLE, label="command")
    unit = column.rsplit("_", 1)[-1] if "_" in column else ""
    unit = {"dps": "deg/s", "deg": "deg", "ft": "ft", "fps": "ft/s", "lbf": "lbf"}.get(unit, unit)
    _finish(ax, f"{column.rsplit('_', 1)[0]} ({unit})" if unit else column, title or column)
    ax.legend(loc="upper right")
    fit(fig, top_in=0.35)
    return fig


def _effector_ylim(lo: float, hi: float, data: list[np.ndarray], zoom: bool) -> tuple[float, float]:
    """The limits with a margin; ``zoom``: the data range instead, widened to a limit the data come near."""
    margin = 0.08 * (hi - lo)
    vals = np.concatenate([d[np.isfinite(d)] for d in data]) if data else np.array([])
    if not zoom or vals.size == 0:
        return lo - margin, hi + margin
    dmin, dmax = float(vals.min()), float(vals.max())
    span = max(dmax - dmin, 0.02 * (hi - lo))
    bottom, top = dmin - 0.1 * span, dmax + 0.1 * span
    if dmin - lo < 0.5 * span:
        bottom = min(bottom, lo - 0.05 * span)
    if hi - dmax < 0.5 * span:
        top = max(top, hi + 0.05 * span)
    return bottom, top


@styled
def plot_effectors(runs: Runs, commands: bool = False, zoom: bool = True) -> Figure:
    """Every effector's deflection, deg (the ICE's 11, or an imported aircraft's), with position-limit lines
    (Figs. 15, 16, 24).

    Each panel is scaled to its data (deflections of a degree stay visible next to limits of tens), widened to
    show a position limit the data come near; every title gives the limits. ``zoom=False`` spans the limits
    instead. ``commands=True`` adds the commands (dashed).
    """
    runs = as_runs(runs)
    names, limits = _effector_set(runs[0])
    n_rows = -(-(len(names) + 1) // 3)  # the ICE's 11 and the legend: 4 x 3
    fig = new_figure(10.0, 8.5 * n_rows / 4)
    axes = fig.subplots(n_rows, 3, sharex=True, squeeze=False).ravel()
    for k, name in enumerate(names):
        ax = axes[k]
        lo, hi = limits[k]
        col, cmd = f"delta_{name}_deg", f"delta_c_{name}_deg"
        for i, run in enumerate(runs):
            style = _run_style(runs, i)
            _line(ax, run, col, **style)
            if commands:
                _line(ax, run, cmd, color=style["color"], linestyle="--", linewidth=0.8, label="command")
            mark_failure(ax, run, style["color"], style["label"] if len(runs) > 1 else "")
        ax.axhline(lo, **LIMIT_STYLE, label="position limit")
        ax.axhline(hi, **LIMIT_STYLE)
        ax.set_ylim(*_effector_ylim(lo, hi, [r[col] for r in runs if col in r.data], zoom))
        ax.set_title(f"{name}  [{lo:g}, {hi:g}] deg", fontsize=9, y=1.0)
        ax.set_ylabel("deflection (deg)")
        ax.yaxis.set_major_locator(MaxNLocator(5))
    for k in range(len(names), len(axes)):
        axes[k].axis("off")  # the legend's slot and any spare
    for k in range(len(names)):
        if k + 3 >= len(names):  # nothing drawn below it
            axes[k].xaxis.set_tick_params(labelbottom=True)
            axes[k].set_xlabel("t (s)")
    legend_ax = axes[-1]
    seen: dict = {}
    for ax in axes[:-1]:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    legend_ax.legend(list(seen.values()), list(seen), loc="center", fontsize=9)
    fit(fig, top_in=0.45, hspace=0.55, wspace=0.3)
    title = "Effector deflections, each axis scaled to its data" if zoom else "Effector deflections"
    title += " (limits in [ ] and drawn when in view)" if zoom else " with position limits"
    fig.suptitle(title, y=1 - 0.06 / (8.5 * n_rows / 4), va="top", fontsize=11)
    return fig


def _effector_set(run: RunResult) -> tuple[tuple[str, ...], list[tuple[float, float]]]:
    """The run's effector names (its columns) and position limits (deg): the ICE's schema, or its aircraft's."""
    names = schema.effectors_in(run.data)
    if names == schema.EFFECTORS or not names:
        return schema.EFFECTORS, list(zip(schema.EFFECTOR_MIN_DEG, schema.EFFECTOR_MAX_DEG, strict=True))
    from icelab.cfgutil import to_config
    from icelab.sim.setup import aircraft_from_config

    act = aircraft_from_config(to_config(run.config).aircraft).act
    return act.names, list(zip(act.min_deg, act.max_deg, strict=True))


def has_critic(run: RunResult) -> bool:
    """True when the run carries critic weights (ADP); other controllers store NaN."""
    return any(c in run.data and np.isfinite(run[c]).any() for c in WEIGHTS)


@styled
def plot_critic_weights(runs: Runs) -> Figure | None:
    """Critic NN weights W1..W7 against time (Figs. 17, 25-27), or None when no run has a critic.

    One run: one panel per weight (icelab.report.critic_plots), lambda_min(P) raw and normalised. Several runs:
    one panel per weight (and lambda_min(P)), runs overlaid. Runs without a critic are skipped.
    """
    runs = [r for r in as_runs(runs) if has_critic(r)]
    if not runs:
        return None
    if len(runs) == 1:
        from icelab.report.critic_plots import plot_weight_panels

        return plot_weight_panels(runs[0])
    cols = WEIGHTS + ("lambda_min_P",)
    fig = new_figure(10.0, 8.5)
    axes = fig.subplots(4, 2, sharex=True).ravel()
    for k, col in enumerate(cols):
        ax = axes[k]
        for i, run in enumerate(runs):
            style = _run_style(runs, i)
            _line(ax, run, col, **style)
            mark_failure(ax, run, style["color"], style["label"])
        _clip_to_completed(ax, runs, col)
        ylabel = col + " (-)" if col != "lambda_min_P" else r"$\lambda_{min}(P)$ (-)"
        _finish(ax, ylabel, col if col != "lambda_min_P" else "Smallest eigenvalue of P", xlabel=k >= 6)
    fit(fig, top_in=1.0, wspace=0.3)
    title_and_fitted_legend(fig, "Convergence of the critic NN weights", axes)
    return fig


def _clip_to_completed(ax, runs: Sequence[RunResult], col: str) -> None:
    """The panel spans the completed runs (icelab.report.overlay): where another run leaves it, a triangle at
    the edge marks the first sample beyond."""
    done = [r[col] for r in runs if r.status == "completed" and col in r.data]
    every = [r[col] for r in runs if col in r.data]
    if not done:
        return
    limits = robust_limits(np.concatenate(done), np.concatenate(every))
    if limits is None:
        return
    ax.set_ylim(*limits)
    for run in runs:
        y = run[col] if col in run.data else np.zeros(0)
        out = np.flatnonzero(np.isfinite(y) & ((y < limits[0]) | (y > limits[1])))
        if run.status != "completed" and out.size:
            mark_beyond(ax, run.t[out[:1]], y[out[:1]], limits)
