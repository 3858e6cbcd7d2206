"""Figure plumbing: new figures without pyplot, plot-only decimation, run labels/colours, inline encoding.

Figures are built with ``matplotlib.figure.Figure`` directly (no pyplot state machine, no global
backend switch): a notebook user can display them, and the report encodes them with the Agg/SVG
canvases. Nothing here keeps state between calls.
"""

from __future__ import annotations

import base64
import functools
import io
import math
import re
from collections.abc import Callable, Sequence
from typing import ParamSpec, TypeVar

import matplotlib
import numpy as np
from markupsafe import Markup
from matplotlib.figure import Figure

from icelab.result import RunResult

P = ParamSpec("P")
R = TypeVar("R")

MAX_PLOT_POINTS = 1500  # per line, after min/max decimation (plot copies only)
MAX_SVG_BYTES = 1_500_000  # above this, the figure is inlined as a PNG data URI instead

# The paper's comparison colours stay the same on every page.
CONTROLLER_COLORS = {"adp": "#1f77b4", "indipi": "#d62728", "proportional": "#2ca02c"}
CYCLE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22")
COMMAND_STYLE = {"color": "black", "linestyle": "--", "linewidth": 1.0}
LIMIT_STYLE = {"color": "#e07b00", "linestyle": ":", "linewidth": 1.3}
FAIL_STYLE = {"color": "#b00020", "linestyle": "-.", "linewidth": 1.0}
ONSET_STYLE = {"color": "#6a1b9a", "linestyle": (0, (6, 2, 1, 2, 1, 2)), "linewidth": 1.1}

RC = {
    "svg.fonttype": "none",  # text stays text: small SVGs, the browser draws the glyphs
    "svg.hashsalt": None,
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "legend.fontsize": 8.0,
    "lines.linewidth": 1.2,
}


def as_runs(runs: RunResult | Sequence[RunResult]) -> list[RunResult]:
    """One run or several -> a list."""
    return [runs] if isinstance(runs, RunResult) else list(runs)


def styled(fn: Callable[P, R]) -> Callable[P, R]:
    """Run a plotting function under the report's rcParams (restored afterwards)."""

    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with matplotlib.rc_context(RC):
            return fn(*args, **kwargs)

    return wrapper


def new_figure(width_in: float, height_in: float) -> Figure:
    """A fresh figure, detached from pyplot (lay it out with ``fit``)."""
    return Figure(figsize=(width_in, height_in))


def fit(
    fig: Figure,
    top_in: float = 0.85,
    bottom_in: float = 0.5,
    left_in: float = 0.8,
    right_in: float = 0.2,
    hspace: float = 0.5,
    wspace: float = 0.25,
) -> None:
    """Fixed margins in inches. Much faster than constrained layout, and the figure sizes are fixed."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(
        left=left_in / w, right=1 - right_in / w, bottom=bottom_in / h, top=1 - top_in / h,
        hspace=hspace, wspace=wspace,
    )  # fmt: skip


def title_and_legend(fig: Figure, title: str, axes, ncols: int = 5) -> None:
    """Figure title on the first line, one legend for all panels below it (every label once)."""
    h = fig.get_size_inches()[1]
    fig.suptitle(title, y=1 - 0.06 / h, va="top", fontsize=11)
    seen: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    if seen:
        fig.legend(
            list(seen.values()), list(seen), loc="upper center", bbox_to_anchor=(0.5, 1 - 0.3 / h),
            ncols=legend_columns(list(seen), fig.get_size_inches()[0], ncols), frameon=False,
        )  # fmt: skip


def legend_columns(labels: list[str], width_in: float, most: int) -> int:
    """At most ``most`` columns, fewer when a row of the longest labels would be wider than the figure
    (a legend-font character about 0.07 in, a handle and its gaps about 0.6 in)."""
    sizes = sorted((0.07 * len(lab) + 0.6 for lab in labels), reverse=True)
    n = min(most, len(labels))
    while n > 1 and sum(sizes[:n]) > 0.95 * width_in:
        n -= 1
    return max(n, 1)


def run_label(run: RunResult, index: int = 0) -> str:
    """The run's label, else its controller name, else ``run N``."""
    if run.label:
        return run.label
    ctrl = (run.config.get("controller") or {}).get("name") if isinstance(run.config, dict) else None
    return str(ctrl) if ctrl else f"run {index + 1}"


def controller_of(run: RunResult) -> str:
    """The controller name: a label that names a known controller, else config controller.name."""
    if run.label.lower() in CONTROLLER_COLORS:
        return run.label.lower()
    ctrl = (run.config.get("controller") or {}).get("name") if isinstance(run.config, dict) else None
    return str(ctrl or "").lower()


def run_colors(runs: Sequence[RunResult]) -> list[str]:
    """The paper's controller colours when every run has a different known controller, else a cycle."""
    ctrls = [controller_of(r) for r in runs]
    if len(set(ctrls)) == len(ctrls) and all(c in CONTROLLER_COLORS for c in ctrls):
        return [CONTROLLER_COLORS[c] for c in ctrls]
    return [CYCLE[i % len(CYCLE)] for i in range(len(runs))]


def mpl_text(text: str) -> str:
    """Escape ``$`` so user text is never parsed as mathtext."""
    return str(text).replace("$", r"\$")


def decimate(t: np.ndarray, y: np.ndarray, max_points: int = MAX_PLOT_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """Min/max decimation for plotting: keeps each bucket's extremes, so chattering stays visible.

    Returns new arrays; the inputs (stored data) are never modified.
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    n = len(t)
    if n <= max_points:
        return t, y
    size = math.ceil(n / max(1, max_points // 2))
    pad = (-n) % size
    yb = np.concatenate([y, np.full(pad, np.nan)]).reshape(-1, size)
    filled = ~np.all(np.isnan(yb), axis=1)
    lo_hi = np.zeros((yb.shape[0], 2), dtype=int)
    lo_hi[filled, 0] = np.nanargmin(yb[filled], axis=1)
    lo_hi[filled, 1] = np.nanargmax(yb[filled], axis=1)
    idx = np.sort(lo_hi, axis=1) + (np.arange(yb.shape[0]) * size)[:, None]
    idx = np.minimum(idx.ravel(), n - 1)
    return t[idx], y[idx]


def run_stability(run: RunResult) -> dict:
    """The run's stability metrics (icelab.sim.stability): the stored ones, or for a run stored before they
    existed, computed from its time series ({} without one)."""
    if "stability" in run.metrics:
        return run.metrics
    t = run.data.get("t_s", np.zeros(0))
    if len(t) < 2 or not all(f"{a}_dps" in run.data for a in "pqr"):
        return {}
    from icelab.sim.stability import stability_metrics

    return stability_metrics(run.data, float(t[1] - t[0]), run.status)


def onset_text(m: dict) -> str:
    """'limit cycle onset 118.6 s, 6.2 Hz (p)', or '' without an onset."""
    if m.get("stability_onset_s") is None:
        return ""
    freq = m.get("limit_cycle_freq_hz")
    hz = f", {freq:.1f} Hz" if freq is not None else ""
    return f"limit cycle onset {m['stability_onset_s']:.1f} s{hz} ({m.get('limit_cycle_axis')})"


def mark_failure(ax, run: RunResult, color: str, label: str = "") -> None:
    """A vertical line where a diverged run lost control, a dash-dot-dot one at a limit-cycle onset
    (icelab.sim.stability) and a dotted one where an actuator fault began."""
    if run.status == "diverged" and run.t_fail_s is not None and math.isfinite(run.t_fail_s):
        text = f"diverged {mpl_text(label)} (t = {run.t_fail_s:g} s)".replace("  ", " ")
        ax.axvline(run.t_fail_s, **{**FAIL_STYLE, "color": color}, label=text)
    m = run_stability(run)
    if onset := onset_text(m):
        style = ONSET_STYLE if not label else {**ONSET_STYLE, "color": color}
        ax.axvline(m["stability_onset_s"], **style, label=f"{mpl_text(label)} {onset}".strip())
    fault = (run.config or {}).get("faults") or {}
    if fault.get("kind", "none") != "none" and fault.get("t_s") is not None:
        text = f"{fault['kind']} {mpl_text(str(fault.get('effector', '')))} (t = {float(fault['t_s']):g} s)"
        ax.axvline(float(fault["t_s"]), color=color, ls=":", lw=1.2, label=text)


_SVG_HEAD = re.compile(r"^.*?(?=<svg)", re.S)
_GROUP_ID = re.compile(r'<g id="[^"]*"')


def figure_to_svg(fig: Figure) -> str:
    """The figure as an ``<svg>`` element (XML prologue and DOCTYPE removed)."""
    buf = io.StringIO()
    with matplotlib.rc_context(RC):
        fig.savefig(buf, format="svg")
    svg = _SVG_HEAD.sub("", buf.getvalue(), count=1)
    # matplotlib names its groups figure_1, axes_1, ... in every figure: drop them, so the page's ids
    # stay unique (clip paths and markers keep their hashed ids, which are referenced).
    return _GROUP_ID.sub("<g", svg)


def figure_to_png_uri(fig: Figure, dpi: int = 110) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def figure_html(fig: Figure, alt: str, max_svg_bytes: int = MAX_SVG_BYTES) -> Markup:
    """Inline markup for a figure: SVG, or a PNG data URI when the SVG would be huge.

    ``alt`` is escaped here; the SVG is matplotlib's output, which escapes its own text.
    """
    svg = figure_to_svg(fig)
    if len(svg) <= max_svg_bytes:
        svg = svg.replace("<svg ", f'<svg role="img" aria-label="{Markup.escape(alt)}" ', 1)
        return Markup(svg)
    return Markup('<img src="{}" alt="{}">').format(figure_to_png_uri(fig), alt)
