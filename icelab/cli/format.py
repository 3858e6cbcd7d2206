"""Plain-text tables for the terminal: stored runs, one run, a trim point."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from icelab.batch.experiment import HEADLINE
from icelab.store import StoredRun, list_runs

KEY_OVERRIDES_WIDTH = 40


def _fmt(v: Any) -> str:
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def table(header: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)).rstrip()]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    return "\n".join(lines)


def _key_overrides(run: StoredRun) -> str:
    text = " ".join(run.overrides.get("overrides", []) or []) or "-"
    return text if len(text) <= KEY_OVERRIDES_WIDTH else text[: KEY_OVERRIDES_WIDTH - 3] + "..."


def runs_table(root: Path, all_metrics: bool = False) -> str:
    """id, experiment, key overrides, status, headline metrics, date; one row per stored run."""
    runs = list_runs(root)
    if not runs:
        return f"no runs in {root}"
    metric_cols = list(HEADLINE)
    if all_metrics:
        for r in runs:
            metric_cols += [k for k, v in r.metrics.items() if isinstance(v, int | float) and k not in metric_cols]
    header = ["id", "experiment", "overrides", "status", *metric_cols, "date"]
    rows = []
    for r in runs:
        status = r.status.get("status", "?")
        rows.append(
            [
                r.run_id,
                str(r.overrides.get("experiment") or r.meta.get("experiment") or "-"),
                _key_overrides(r),
                status,
                *(_fmt(r.metrics.get(k, "")) for k in metric_cols),
                str(r.meta.get("started_at", ""))[:19].replace("T", " "),
            ]
        )
    n_damaged = sum(r.damaged for r in runs)
    damaged = f" ({n_damaged} damaged: icelab check {root})" if n_damaged else ""
    return table(header, rows) + f"\n{len(runs)} runs in {root}{damaged}" + _sweeps_note(root)


def _sweeps_note(root: Path) -> str:
    """The sweep directories under root, newest last, with how to report them."""
    from icelab.store import list_sweeps

    sweeps = list_sweeps(root)
    if not sweeps:
        return ""
    lines = [f"\n{len(sweeps)} sweeps (icelab report SWEEP_DIR):"] + [f"  {p}" for p in sweeps[-10:]]
    if len(sweeps) > 10:
        lines.insert(1, f"  ... {len(sweeps) - 10} older")
    return "\n".join(lines)


def describe_run(run: StoredRun) -> str:
    m = run.meta
    lines = [
        f"run        {run.run_id}",
        f"path       {run.path}",
        f"status     {run.status.get('status')}"
        + (f" ({run.status.get('reason')})" if run.status.get("reason") else ""),
        f"experiment {run.overrides.get('experiment')}",
        f"overrides  {' '.join(run.overrides.get('overrides') or []) or '-'}",
        "",
        "provenance",
    ]
    for key in (
        "icelab_version",
        "git_commit",
        "git_dirty",
        "seed",
        "config_hash",
        "host",
        "python",
        "started_at",
        "ended_at",
        "wall_s",
    ):
        lines.append(f"  {key:15s} {_fmt(m.get(key))}")
    lines.append(f"  {'packages':15s} " + " ".join(f"{k}={v}" for k, v in (m.get("packages") or {}).items()))
    lines += ["", "metrics"]
    for key, value in run.metrics.items():
        text = _fmt(value) if not isinstance(value, list | dict) else json.dumps(value)
        lines.append(f"  {key:28s} {text}")
    return "\n".join(lines)


def describe_trim(tp: dict[str, Any]) -> str:
    lines = [
        "trimmed state",
        f"  V_fps          {tp['V_fps']:.3f}",
        f"  h_ft           {tp['h_ft']:.1f}",
        f"  alpha_deg      {tp['alpha_deg']:.6f}",
        f"  beta_deg       {tp['beta_deg']:.6f}",
        f"  mu_deg         {tp['mu_deg']:.6f}",
        f"  thrust_lbf     {tp['thrust_lbf']:.3f}",
        "deflections (deg)",
    ]
    lines += [f"  {name:14s} {value:+.6f}" for name, value in tp["delta_deg"].items()]
    lines.append(f"residual |x_dot| {tp['residual_norm']:.3e}")
    return "\n".join(lines)
