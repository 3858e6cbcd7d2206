"""Every stored run as one table row: id, name, experiment, status, overrides, the config values that vary
across the runs (dotted keys), scalar metrics, dates and times. Behind `icelab list`, `icelab.load_runs` and
the runs page."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from icelab.store.naming import flatten, run_name
from icelab.store.runs import StoredRun, list_runs

FIXED = ("run_id", "name", "experiment", "status", "reason", "overrides")
TAIL = ("started_at", "wall_s", "compile_s", "path")
STORE_COLUMNS = frozenset((*FIXED, *TAIL))  # the store's own: a metric of the same name (metrics.json has a
# "status", the flight's) never overwrites them, so a damaged or failed run reads as such
_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _config(run: StoredRun) -> dict[str, Any]:
    try:
        return flatten(yaml.load((run.path / "config.yaml").read_text(encoding="utf-8"), Loader=_Loader) or {})
    except (OSError, yaml.YAMLError):
        return {}


def _cell(value: Any) -> Any:
    return value if isinstance(value, str | int | float | bool) or value is None else str(value)


def _scalar(value: Any) -> bool:
    return isinstance(value, int | float | bool | str) or value is None


def runs_frame(root: str | Path, config: str = "varying") -> pd.DataFrame:
    """One row per stored run under root, oldest first. ``config``: "varying" adds the config keys whose values
    differ between runs, "all" every key, "none" none."""
    runs = list_runs(Path(root))
    configs = [_config(r) for r in runs] if config != "none" else [{} for _ in runs]
    keys = list(dict.fromkeys(k for c in configs for k in c))
    if config == "varying":
        keys = [k for k in keys if len({repr(c.get(k)) for c in configs}) > 1]
    metric_keys = list(
        dict.fromkeys(k for r in runs for k, v in r.metrics.items() if _scalar(v) and k not in STORE_COLUMNS)
    )
    rows = []
    for run, cfg in zip(runs, configs, strict=True):
        row = {
            "run_id": run.run_id,
            "name": run_name(run.run_id),
            "experiment": run.overrides.get("experiment") or run.meta.get("experiment") or "",
            "status": run.status.get("status", "?"),
            "reason": run.status.get("reason", "") or "",
            "overrides": " ".join(run.overrides.get("overrides") or []),
        }
        row.update({k: _cell(cfg.get(k)) for k in keys})
        row.update({k: run.metrics.get(k) for k in metric_keys})
        row.update({k: run.meta.get(k) for k in TAIL[:-1]})
        row["path"] = str(run.path)
        rows.append(row)
    columns = [*FIXED, *keys, *metric_keys, *TAIL]
    return pd.DataFrame(rows, columns=list(dict.fromkeys(columns)))
