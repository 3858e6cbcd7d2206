"""What the store keeps of a run's time series (the config's ``store`` group), and what a stored run holds.

The metrics are computed from every step of the run before it is stored (icelab.sim.loop.fly); the store then
keeps, per run, as its config's ``store`` section says (icelab.config.StoreConfig; conf/store/):

- ``every_steps``: every N-th row of the record (the ``t_s`` column gives each row's time);
- ``precision``: float64, or float32 for every column but ``t_s`` (float64 always: the time axis stays exact);
  the critic diagnostics (schema.TS_CRITIC_DIAG) are float32 in either case;
- ``columns``: the column groups of schema.TS_GROUPS kept, or ``all``.

A stored run says what it holds: ``meta.json["stored"]`` and the same JSON in the parquet file's key-value
metadata (``icelab.stored``): the groups, precision, rows, the record's rows kept (every_steps) and the rows'
spacing in s. The ``store`` section is not physics: it is left out of the config hash and the run's name
(icelab.store.runs.HASH_EXCLUDE), so the paper's runs and the study's runs of the same config are one run. A
stored run stands for a request when it holds at least what the request keeps (:func:`covers`): the paper's
full-rate runs serve the study, a thinned run never serves a request for more.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np

from icelab import schema
from icelab.choices import STORE_PRECISIONS

META_KEY = b"icelab.stored"  # the parquet file's key-value metadata
FULL = {"every_steps": 1, "precision": "float64", "columns": ["all"]}  # a run stored before the store group


def policy(config: Mapping[str, Any] | None) -> dict[str, Any]:
    """The store section of a resolved config (FULL where it has none), checked: raises ValueError (one line)."""
    raw = dict((config or {}).get("store") or {})
    out = {**FULL, **{k: raw[k] for k in FULL if k in raw}}
    every = out["every_steps"]
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ValueError(f"store.every_steps must be an integer >= 1, not {every!r}")
    if out["precision"] not in STORE_PRECISIONS:
        raise ValueError(f"store.precision must be one of {', '.join(STORE_PRECISIONS)}, not {out['precision']!r}")
    cols = [str(c) for c in (out["columns"] if isinstance(out["columns"], list | tuple) else [out["columns"]])]
    bad = [c for c in cols if c != "all" and c not in schema.TS_GROUPS]
    if bad or not cols:
        raise ValueError(f"store.columns: {bad or '[]'} not among all, {', '.join(schema.TS_GROUPS)}")
    out["columns"] = ["all"] if "all" in cols else [g for g in schema.TS_GROUPS if g in cols]
    return out


def kept_columns(data: Mapping[str, np.ndarray], groups: list[str]) -> list[str]:
    """The columns of data a store policy keeps, in schema order (columns outside the schema: with ``all``)."""
    cols = [c for c in schema.TIMESERIES_COLUMNS if c in data]
    cols += [c for c in data if c not in cols]
    if "all" in groups:
        return cols
    names = schema.effectors_in(data)  # the ICE's, or an imported aircraft's (delta_<name>_deg)
    own = {"delta": [f"delta_{e}_deg" for e in names], "delta_cmd": [f"delta_c_{e}_deg" for e in names]}
    keep = {"t_s", *(c for g in groups for c in (*schema.TS_GROUPS[g], *own.get(g, ())))}
    return [c for c in cols if c in keep]


def dtype_of(column: str, precision: str) -> type:
    if column in schema.TS_CRITIC_DIAG or (precision == "float32" and column != "t_s"):
        return np.float32
    return np.float64


def thinned(data: Mapping[str, np.ndarray], pol: Mapping[str, Any]) -> tuple[list[str], list[np.ndarray]]:
    """(names, contiguous arrays) of the time series as the policy stores them."""
    names = kept_columns(data, pol["columns"])
    every = int(pol["every_steps"])
    arrays = [np.ascontiguousarray(np.asarray(data[c])[::every], dtype=dtype_of(c, pol["precision"])) for c in names]
    return names, arrays


def holdings(pol: Mapping[str, Any], names: list[str], rows: int, t: np.ndarray | None, dt_s: float | None) -> dict:
    """What a stored time series holds (meta.json["stored"]): the policy's values, the columns and rows kept and
    the stored rows' spacing (s; None for fewer than two rows and no dt)."""
    every = int(pol["every_steps"])
    spacing = float(t[1] - t[0]) if t is not None and len(t) > 1 else (every * dt_s if dt_s else None)
    return {**dict(pol), "n_columns": len(names), "rows": int(rows), "row_dt_s": spacing}


def metadata_bytes(held: Mapping[str, Any]) -> dict[bytes, bytes]:
    return {META_KEY: json.dumps(dict(held), sort_keys=True).encode()}


def covers(held: Mapping[str, Any] | None, wanted: Mapping[str, Any] | None) -> bool:
    """A stored run holding ``held`` (meta.json["stored"]; None: stored in full) keeps at least what the policy
    ``wanted`` (None: in full) keeps: every wanted row, at the wanted precision or finer, every wanted group."""
    h, w = {**FULL, **(held or {})}, {**FULL, **(wanted or {})}
    if int(w["every_steps"]) % int(h["every_steps"]):
        return False
    if h["precision"] != "float64" and w["precision"] == "float64":
        return False
    return "all" in h["columns"] or ("all" not in w["columns"] and set(w["columns"]) <= set(h["columns"]))
