"""A content-hash cache of rendered figures: a figure whose inputs have not changed is not drawn again.

The key of a figure hashes its id, the plotting function (module and name), the code (every icelab source and
the numeric packages' versions: icelab.fingerprint.code_fingerprint), matplotlib's version and the data
it is drawn from, byte for byte: RunResults (every time-series array, status, metrics, config, label), numpy
arrays, mappings, sequences and scalars. Arguments of any other type make no key (the figure is drawn). An
entry is the figure's inline HTML (icelab.report.figures.figure_html), or a marker for "no figure".
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from icelab.diskcache import bound, mark_used

CACHE_DIR = Path(__file__).resolve().parents[1] / "__pycache__" / "figures"
MAX_ENTRIES = 2000  # beyond this, the least recently used are removed down to PRUNE_TO
PRUNE_TO = 1800  # pruning then waits for the next 200 new entries (it reads the times of every entry)
NONE = "\0no figure\0"


class _Unhashable(Exception):
    pass


def _feed(h, obj: Any) -> None:
    if obj is None or isinstance(obj, bool | int | float | str):
        h.update(f"{type(obj).__name__}:{obj!r};".encode())
    elif isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        h.update(f"nd:{a.dtype.str}:{a.shape};".encode())
        h.update(a.tobytes())
    elif isinstance(obj, np.generic):
        _feed(h, obj.item())
    elif isinstance(obj, Mapping):
        h.update(f"map:{len(obj)};".encode())
        for k, v in obj.items():
            _feed(h, k)
            _feed(h, v)
    elif isinstance(obj, list | tuple):
        h.update(f"seq:{len(obj)};".encode())
        for v in obj:
            _feed(h, v)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        h.update(f"dc:{type(obj).__module__}.{type(obj).__qualname__};".encode())
        for f in dataclasses.fields(obj):
            h.update(f.name.encode())
            _feed(h, getattr(obj, f.name))
    else:
        raise _Unhashable(type(obj).__name__)


@functools.lru_cache(maxsize=1)
def _matplotlib_version() -> str:
    """Looked up once per process (importlib.metadata reads the installed distributions: ~5 ms a call)."""
    try:
        return metadata.version("matplotlib")
    except metadata.PackageNotFoundError:  # pragma: no cover - a dependency
        return "-"


def figure_key(fig_id: str, fn: Any, *args: Any) -> str | None:
    """The cache key of fn(*args) drawn as figure fig_id, or None when an argument cannot be hashed."""
    from icelab.fingerprint import code_fingerprint

    h = hashlib.sha256()
    mpl = _matplotlib_version()
    h.update(json.dumps([fig_id, getattr(fn, "__module__", ""), getattr(fn, "__qualname__", repr(fn))]).encode())
    h.update(f"{code_fingerprint()}|matplotlib {mpl}".encode())
    try:
        _feed(h, list(args))
    except _Unhashable:
        return None
    return h.hexdigest()[:40]


def load(key: str) -> tuple[bool, str | None]:
    """(hit, html or None for a figure that was not drawn). A hit is marked used (its time set to now), so a full
    cache drops the figures used least recently, not the oldest drawn (the demo's, say, which every report uses)."""
    path = CACHE_DIR / f"{key}.html"
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError):
        return False, None
    mark_used(path)
    return True, (None if text == NONE else text)


def store(key: str, html: str | None) -> None:
    try:
        CACHE_DIR.mkdir(parents=True, exist_ok=True)
        tmp = CACHE_DIR / f".{key}.{os.getpid()}.tmp"
        tmp.write_text(NONE if html is None else str(html))
        os.replace(tmp, CACHE_DIR / f"{key}.html")
        bound(CACHE_DIR, ".html", MAX_ENTRIES, PRUNE_TO)
    except OSError:  # a read-only install: draw every time
        pass
