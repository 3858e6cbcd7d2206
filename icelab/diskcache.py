"""What the disk caches under icelab/__pycache__/ share: each keeps its most recently used entries.

A cache entry's time (mtime) is its last use: a write sets it, a hit sets it again (`mark_used`). When a write
leaves more than `max_entries` entries in its directory, the least recently used go, down to `keep` (so the
next removal waits for max_entries - keep new entries). Keys hold the code fingerprint, so
without a bound every code change (or, for the aero models, every table file a test writes) would leave its
entries behind for good. Errors are ignored: a read-only install only loses the cache.
"""

from __future__ import annotations

import os
from pathlib import Path


def mark_used(path: Path) -> None:
    """A hit: set the entry's time to now, so that a full cache drops the entries used least recently."""
    try:
        os.utime(path)
    except OSError:  # a read-only cache: still a hit
        pass


def bound(directory: Path, suffix: str, max_entries: int, keep: int) -> None:
    """Past max_entries entries named ``*<suffix>`` in directory, remove the least recently used down to keep."""
    try:
        with os.scandir(directory) as it:
            names = [e.name for e in it if e.name.endswith(suffix) and not e.name.startswith(".")]
        if len(names) <= max_entries:
            return
        entries = []
        for name in names:
            try:
                entries.append((os.stat(directory / name).st_mtime_ns, name))
            except OSError:  # removed by another process meanwhile
                pass
        for _, name in sorted(entries)[: max(len(entries) - keep, 0)]:
            (directory / name).unlink(missing_ok=True)
    except OSError:
        pass
