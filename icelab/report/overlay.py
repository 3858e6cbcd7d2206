"""Overlays where some runs diverged: axis limits from the runs that completed, what lies beyond drawn at the
axis edge and named in the legend, and a legend above the panels that fits the figure.

A diverged run's weights can reach 1e4 while the others stay below 10; autoscaled, every other line is flat.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from icelab.report.figures import legend_columns

PAD = 0.08  # of the completed runs' span, above and below
BEYOND_LABEL = "beyond the axis (drawn at its edge)"
BEYOND_STYLE = {"color": "#b00020", "markersize": 7, "linestyle": "none", "zorder": 20, "clip_on": False}
# Legend geometry (inches): a row, the title's band (the columns: icelab.report.figures.legend_columns).
ROW_IN, TITLE_IN = 0.19, 0.35


def _finite(values: Sequence[float] | np.ndarray) -> np.ndarray:
    arr = np.asarray(values, dtype=float).ravel()
    return arr[np.isfinite(arr)]


def robust_limits(completed: Sequence[float] | np.ndarray, every: Sequence[float] | np.ndarray):
    """(lo, hi) spanning the completed runs' values with a margin, when some value of ``every`` lies beyond
    them; None when nothing would be cut (or no completed value is finite): let the axis autoscale."""
    ok, all_ = _finite(completed), _finite(every)
    if ok.size == 0 or all_.size == 0:
        return None
    lo, hi = float(ok.min()), float(ok.max())
    span = hi - lo or 0.1 * max(abs(hi), 1.0)
    lo, hi = lo - PAD * span, hi + PAD * span
    if all_.min() >= lo and all_.max() <= hi:
        return None
    return lo, hi


def mark_beyond(ax, x: np.ndarray, y: np.ndarray, limits: tuple[float, float] | None) -> int:
    """Values of y outside ``limits`` as triangles at the axis edge (one legend entry); returns how many."""
    if limits is None:
        return 0
    lo, hi = limits
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    above, below = np.isfinite(y) & (y > hi), np.isfinite(y) & (y < lo)
    if above.any():
        ax.plot(x[above], np.full(above.sum(), hi), "^", **BEYOND_STYLE, label=BEYOND_LABEL)
    if below.any():
        ax.plot(x[below], np.full(below.sum(), lo), "v", **BEYOND_STYLE, label=BEYOND_LABEL)
    return int(above.sum() + below.sum())


def title_and_fitted_legend(fig: Figure, title: str, axes, most: int = 5) -> None:
    """The figure title, then one legend of every label once, in as many rows as fit the figure's width;
    the panels' top moves down to make room for the rows."""
    w, h = fig.get_size_inches()
    fig.suptitle(title, y=1 - 0.06 / h, va="top", fontsize=11)
    seen: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(label, handle)
    rows = 0
    if seen:
        ncols = legend_columns(list(seen), w, most)
        rows = math.ceil(len(seen) / ncols)
        fig.legend(
            list(seen.values()), list(seen), loc="upper center", bbox_to_anchor=(0.5, 1 - TITLE_IN / h),
            ncols=ncols, frameon=False,
        )  # fmt: skip
    top_in = TITLE_IN + rows * ROW_IN + 0.3  # and the panel titles
    fig.subplots_adjust(top=min(fig.subplotpars.top, 1 - top_in / h))
