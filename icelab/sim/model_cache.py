"""A disk cache of the built aero models, so a fresh process does not import scipy.interpolate and refit the
cubic spline coefficients (~0.3-0.5 s) before its first run.

The key hashes everything the models are built from: the table file's bytes, the sources of icelab/aero that
build them, and the numpy and scipy versions. A hit is the pickled models of an earlier build of the same key
(the same arrays, bit for bit); a miss, an unreadable entry or an unwritable directory builds them as before.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from pathlib import Path
from typing import Any

from icelab.diskcache import bound, mark_used
from icelab.fingerprint import package_version

PKG = Path(__file__).resolve().parents[1]  # icelab/
SOURCES = ("aero/model.py", "aero/kernels.py", "aero/tables.py", "schema.py")
CACHE_DIR = PKG / "__pycache__" / "aero_models"
MAX_ENTRIES, KEEP = 8, 6  # ~3.4 MB an entry; every table file a test writes makes one (icelab.diskcache.bound)


def _version(name: str) -> str:
    version = package_version(name)
    return "-" if version is None else version


def cache_key(table_file: Path, kinds: tuple[str, ...]) -> str:
    h = hashlib.sha256()
    h.update(table_file.read_bytes())
    for rel in SOURCES:
        h.update(rel.encode())
        h.update((PKG / rel).read_bytes())
    h.update(f"{kinds}|numpy {_version('numpy')}|scipy {_version('scipy')}|v1".encode())
    return h.hexdigest()[:32]


def cached_models(tables: Any, table_file: Path, kinds: tuple[str, ...], build) -> dict[str, Any]:
    """{kind: build(tables, kind)}, from the cache when an entry of this key is there; stores a new build.
    ``tables`` may be a function that loads them: called on a miss only (a hit was built from the same bytes,
    loaded and validated then, and the loader's source is part of the key)."""
    if callable(tables):
        load = tables
    else:

        def load():
            return tables

    try:
        path = CACHE_DIR / f"{cache_key(table_file, kinds)}.pkl"
    except OSError:
        tables = load()
        return {k: build(tables, k) for k in kinds}
    try:
        with open(path, "rb") as fh:
            models = pickle.load(fh)
        if isinstance(models, dict) and set(models) == set(kinds):
            mark_used(path)
            return models
    except Exception:  # noqa: BLE001 - a missing, truncated or stale entry: rebuild below
        pass
    tables = load()
    models = {k: build(tables, k) for k in kinds}
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        with open(tmp, "wb") as fh:
            pickle.dump(models, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except OSError:  # a read-only install: build every time
        return models
    bound(CACHE_DIR, ".pkl", MAX_ENTRIES, KEEP)
    return models
