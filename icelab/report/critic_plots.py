"""The run page's critic diagnostics (icelab.sim.critic_diag): where each weight's change came from, the model's
e_dot error, the regressors' correlation and time on a stop. One run in, a Figure (or None) out, pure.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from icelab import schema
from icelab.report.figures import (
    LIMIT_STYLE,
    decimate,
    fit,
    mark_failure,
    mpl_text,
    new_figure,
    run_label,
    styled,
    title_and_legend,
)
from icelab.result import RunResult

WEIGHTS = tuple(f"W{i}" for i in range(1, 9))
SPLIT_GROUPS = (  # (label, side, terms): the split of the W_dot law
    (r"$\bar\delta^T R \bar\delta$ via measured Y", "measured", ("delta_bar",)),
    (r"$\bar\delta^T R \bar\delta$ via model-error Y", "model_error", ("delta_bar",)),
    ("rest via measured Y", "measured", ("tracking_cost", "effort_cost", "bellman_measured", "model_error")),
    ("rest via model-error Y", "model_error", ("tracking_cost", "effort_cost", "bellman_measured", "model_error")),
)
COLORS = ("#1f77b4", "#d62728", "#9ecae1", "#f4a3a8")


def _weights_of(run: RunResult) -> list[str]:
    return [c for c in WEIGHTS if c in run.data and np.isfinite(run[c]).any()]


@styled
def plot_weight_panels(run: RunResult) -> Figure | None:
    """Each weight on its own axis (readable when one is 100x the others), and lambda_min(P) raw and normalised."""
    cols = _weights_of(run)
    if not cols:
        return None
    n = len(cols) + 1
    fig = new_figure(10.0, 1.9 * ((n + 1) // 2) + 0.8)
    axes = fig.subplots((n + 1) // 2, 2, sharex=True).ravel()
    for ax, col in zip(axes, cols):
        ax.plot(*decimate(run.t, run[col]), color="#1f77b4", linewidth=1.0)
        ax.set_title(col, fontsize=9)
        ax.set_ylabel("(-)")
    ax = axes[len(cols)]
    shown = []
    if "lambda_min_P" in run.data and np.isfinite(run["lambda_min_P"]).any():
        shown.append(np.abs(run["lambda_min_P"]))
        ax.plot(*decimate(run.t, shown[-1]), color="black", linewidth=1.0, label="|raw|")
    norm = _normalised_lambda(run)
    if norm is not None:
        shown.append(np.abs(norm))
        ax.plot(*decimate(run.t, shown[-1]), color="#d62728", linewidth=1.0, label="|normalised|")
    if any((v > 0).any() for v in shown):  # NaN compares False
        ax.set_yscale("log")
    else:  # a run that does not learn keeps P = 0: a log axis would be empty (and matplotlib warns)
        zero = bool(shown) and all((v[np.isfinite(v)] == 0).all() for v in shown)
        note = "lambda_min = 0 over the run (P = 0)" if zero else "no lambda_min to show"
        ax.text(0.5, 0.5, note, ha="center", va="center", transform=ax.transAxes)
    ax.set_title(r"$|\lambda_{min}|$ of P and of $D^{-1/2} P D^{-1/2}$", fontsize=9)
    for extra in axes[n:]:
        fig.delaxes(extra)
    for ax in axes[:n]:
        ax.set_xlabel("t (s)")
        mark_failure(ax, run, "#b00020")
    fit(fig, top_in=0.8, hspace=0.6, wspace=0.3)
    title_and_legend(fig, f"Critic weights, one panel each: {mpl_text(run_label(run))}", axes[:n])
    return fig


def _config(run: RunResult):
    """The run's Config, or None when its stored config is not one (a synthetic or foreign run)."""
    from icelab.sim.setup import to_config

    try:
        return to_config(run.config)
    except Exception:  # noqa: BLE001 - any config that does not compose: no diagnostics drawn
        return None


def _normalised_lambda(run: RunResult) -> np.ndarray | None:
    """lambda_min of the normalised P per row (icelab.sim.critic_diag), for learning runs with the columns."""
    if "e_p_rps" not in run.data or not isinstance(run.config, dict) or not run.config or not run.every_step():
        return None  # P is a recurrence over every step: not from a thinned record (store.every_steps > 1)
    from icelab.sim.critic_diag import lambda_min_norm_series

    cfg = _config(run)
    if (
        cfg is None
        or cfg.controller.name != "adp"
        or not cfg.controller.adp.learn
        or not np.isfinite(run["e_p_rps"]).all()
    ):
        return None
    return lambda_min_norm_series(run.data, cfg)


@styled
def plot_weight_split(run: RunResult) -> Figure | None:
    """The integrated W_dot terms per weight (metrics W_dot_split), beside the recorded change of each weight."""
    split = (run.metrics or {}).get("W_dot_split")
    if not split:
        return None
    change = np.array([np.nan if v is None else v for v in split["W_change"]], dtype=float)
    nw = len(change)
    fig = new_figure(10.0, 1.6 * ((nw + 1) // 2) + 1.0)
    axes = fig.subplots((nw + 1) // 2, 2).ravel()
    for i in range(nw):
        ax = axes[i]
        for k, (label, side, terms) in enumerate(SPLIT_GROUPS):
            ax.barh(k, sum(split[side][t][i] or 0.0 for t in terms), color=COLORS[k], label=label)
        ax.axvline(change[i], color="black", linewidth=1.2, label="recorded change of the weight")
        ax.axvline(0.0, **LIMIT_STYLE)
        ax.set_yticks([])
        ax.xaxis.set_major_locator(MaxNLocator(4))
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-2, 3))
        ax.set_title(f"W{i + 1}: change {change[i]:.3g}", fontsize=9)
    for extra in axes[nw:]:
        fig.delaxes(extra)
    fit(fig, top_in=1.2, hspace=0.7, wspace=0.2)
    title_and_legend(fig, f"Where each weight's change came from: {mpl_text(run_label(run))}", axes[:1], ncols=3)
    return fig


@styled
def plot_model_error(run: RunResult) -> Figure | None:
    """e_dot_model - e_dot per axis (with its RMS and correlation with e), and time on a stop per effector."""
    m = run.metrics or {}
    rates = [f"{a}{c}_dps" for a in "pqr" for c in ("", "_c")]
    need = ("edot_model_p_rps2", *schema.TS_MOMENT, *schema.TS_DISTURBANCE, *rates)  # store.columns may drop some
    if "edot_model_err_rms_p_rps2" not in m or any(c not in run.data for c in need):
        return None
    from icelab.sim.critic_diag import measured_edot

    cfg = _config(run)
    if cfg is None:
        return None
    measured = measured_edot(run.data, cfg)
    fig = new_figure(10.0, 7.0)
    axes = fig.subplots(2, 2).ravel()
    for i, ax_name in enumerate("pqr"):
        ax = axes[i]
        err = run[f"edot_model_{ax_name}_rps2"] - measured[:, i]
        ax.plot(*decimate(run.t, measured[:, i]), color="black", linewidth=0.8, label="measured e_dot")
        ax.plot(*decimate(run.t, err), color="#d62728", linewidth=0.8, label="model e_dot - measured")
        corr = m.get(f"edot_model_err_corr_e_{ax_name}")
        ctext = f"{corr:.2f}" if corr is not None else "n/a"
        rms, rms_meas = m[f"edot_model_err_rms_{ax_name}_rps2"], m[f"edot_rms_{ax_name}_rps2"]
        ax.set_title(
            f"{ax_name}: error RMS {rms:.3g} vs e_dot RMS {rms_meas:.3g} rad/s², corr(err, e) {ctext}", fontsize=8
        )
        ax.set_xlabel("t (s)")
        ax.set_ylabel("rad/s²")
    _stops(axes[3], m)
    fit(fig, top_in=0.9, hspace=0.55, wspace=0.3)
    title_and_legend(fig, f"The critic's e_dot model (eq. 32) against the plant: {mpl_text(run_label(run))}", axes[:3])
    return fig


def _stops(ax, m: dict) -> None:
    """Fraction of the run on a stop per effector: frac_on_stop_<effector> when stored, else frac_at_limit_."""
    key = "frac_on_stop_" if any(k.startswith("frac_on_stop_") for k in m) else "frac_at_limit_"
    names = [k[len(key) :] for k in m if k.startswith(key)] or list(schema.EFFECTORS)  # the run's effectors
    vals = [m.get(f"{key}{e}") for e in names]
    ax.barh(range(len(vals)), [np.nan if v is None else v for v in vals], color="#7f7f7f")
    ax.set_yticks(range(len(vals)), names, fontsize=7)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel("fraction of the run")
    ax.set_title("time on a stop" if key == "frac_on_stop_" else "time at a limit (active effectors)", fontsize=9)


@styled
def plot_regressor_corr(run: RunResult) -> Figure | None:
    """The correlation matrix of the regressor Y over the run (metrics regressor_corr)."""
    corr = (run.metrics or {}).get("regressor_corr")
    if not corr:
        return None
    C = np.array([[np.nan if v is None else v for v in row] for row in corr], dtype=float)
    fig = new_figure(5.5, 4.8)
    ax = fig.subplots()
    im = ax.imshow(C, vmin=-1.0, vmax=1.0, cmap="RdBu_r")
    names = [f"Y{i + 1}" for i in range(len(C))]
    ax.set_xticks(range(len(C)), names)
    ax.set_yticks(range(len(C)), names)
    for i in range(len(C)):
        for j in range(len(C)):
            if np.isfinite(C[i, j]):
                ax.text(j, i, f"{C[i, j]:.2f}", ha="center", va="center", fontsize=7)
    fig.colorbar(im, ax=ax, shrink=0.8)
    fit(fig, top_in=0.5)
    fig.suptitle("Correlation of the regressors Y (eq. 32) over the run", y=0.99, va="top", fontsize=11)
    return fig
