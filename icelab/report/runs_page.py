"""reports/runs.html: every stored run in one sortable table (click a header), linked to its page or directory.

The page's only script sorts the table; its SHA-256 is in the page's Content-Security-Policy, so the browser
runs that script and nothing else. The page makes no network request.
"""

from __future__ import annotations

import base64
import hashlib
from pathlib import Path

from icelab.report.html import write_page
from icelab.report.index import build_index
from icelab.report.pages import data_links, run_href
from icelab.report.tables import format_value, status_summary

PAGE = "runs.html"
HEADLINE = ("rms_alpha_err_deg", "rms_mu_err_deg", "rms_beta_err_deg", "effector_cost_integral", "t_fail_s")
SORT_JS = """
document.querySelectorAll('table.sortable th').forEach((th, i) => th.addEventListener('click', () => {
  const body = th.closest('table').tBodies[0];
  const dir = th.dataset.dir === 'asc' ? -1 : 1;
  th.closest('tr').querySelectorAll('th').forEach(h => { delete h.dataset.dir; });
  th.dataset.dir = dir === 1 ? 'asc' : 'desc';
  const key = r => { const t = r.cells[i].textContent.trim(); const n = Number(t);
                     return t !== '' && Number.isFinite(n) ? n : t; };
  const rows = [...body.rows].sort((a, b) => {
    const x = key(a), y = key(b);
    if (typeof x === 'number' && typeof y === 'number') return dir * (x - y);
    if (typeof x === 'number') return -1;
    if (typeof y === 'number') return 1;
    return dir * String(x).localeCompare(String(y));
  });
  rows.forEach(r => body.appendChild(r));
}));
"""


def script_hash(script: str) -> str:
    """The CSP source for an inline script: 'sha256-<base64 digest>'."""
    return "'sha256-" + base64.b64encode(hashlib.sha256(script.encode()).digest()).decode() + "'"


def write_runs_page(store: str | Path, out_dir: str | Path = "reports") -> Path:
    """Write ``out_dir/runs.html`` for every run under ``store`` and rebuild the index (which links it)."""
    from icelab.store.table import runs_frame

    out_path = Path(out_dir) / PAGE
    frame = runs_frame(store, config="none")
    metrics = [m for m in HEADLINE if m in frame.columns]
    header = ["run", "status", "experiment", "overrides", *metrics, "wall_s", "date", "files"]
    rows = []
    for r in frame.to_dict("records"):
        files = data_links(r["path"], out_path, ("config.yaml", "timeseries.parquet", "meta.json"))
        rows.append(
            {
                "id": r["run_id"],
                "href": run_href(r["run_id"], r["path"], out_path),
                "bad": r["status"] != "completed",
                "cells": [r["status"], r["experiment"] or "-", r["overrides"] or "-"]
                + [format_value(r[m]) if r[m] == r[m] and r[m] is not None else "" for m in metrics]
                + [format_value(r["wall_s"]) if r["wall_s"] == r["wall_s"] else "", str(r["started_at"] or "")[:19]],
                "files": files,
            }
        )
    statuses = list(frame["status"]) if len(frame) else []
    page_meta = {
        "kind": "runs",
        "title": f"Every stored run ({len(rows)}) in {store}",
        "experiment": "",
        "status": status_summary(statuses),
        "bad": any(s != "completed" for s in statuses),
    }
    write_page(
        PAGE,
        out_path,
        page_meta,
        header=header,
        rows=rows,
        script=SORT_JS,
        csp_script="; script-src " + script_hash(SORT_JS),
    )
    build_index(out_dir)
    return out_path
