"""Keep numba's on-disk cache of the compiled laws and the fast engine consistent with their sources.

numba's ``cache=True`` keys each function on its own file only: a kernel compiled together with callees or
constants from another file (the aero kernels, the layout's offsets, schema sizes, atmosphere constants)
keeps the old ones after that file changes. `ensure_fresh` hashes every source the compiled code is built
from and, when the hash differs from the stamp left by the last check, deletes the cache files of MODULES so
they are rebuilt. It runs once per process before any of them is loaded: on importing icelab.aircraft,
icelab.dynamics (the plant's laws), icelab.control (the controllers' laws; the reference engine imports no
icelab.fast) or icelab.fast (`ensure_fresh_once`). A data-layer module (stdlib only), so that all may import it.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

PKG = Path(__file__).resolve().parent  # icelab/
SOURCES = (
    "schema.py",
    "layout.py",
    "choices.py",  # its choice lists' indices are constants of the kernels
    "units.py",
    "aircraft/atmosphere.py",
    "aircraft/params.py",
    "aircraft/actuators.py",
    "aircraft/kinematics.py",
    "dynamics/eom.py",
    "dynamics/plant.py",
    "dynamics/envelope.py",
    "aero/kernels.py",
    "control/allocation.py",  # the controllers' laws (icelab.control), compiled into the loop kernel
    "control/adp.py",
    "control/critic.py",
    "control/indipi.py",
    "control/ndi.py",
    "scenario/faults.py",  # scale_increment and the fault codes
    "scenario/sensors.py",  # sensor_step
    "scenario/butterworth.py",
    "scenario/shaping.py",
    "sim/critic_diag.py",
    "fast/simd.py",
    "fast/aero_values.py",
    "fast/plant_nb.py",
    "fast/control_nb.py",
    "fast/loop_nb.py",
    "fast/timing.py",
)
# the modules whose caches are dropped, icelab/<package>/<module>: every source in a package (the compiled ones are
# all among them, tests/test_fast_kernels.py checks; a source without compiled code has no cache files to drop)
MODULES = tuple(rel.removesuffix(".py") for rel in SOURCES if "/" in rel)
STAMP = "sources.sha256"


def sources_digest() -> str:
    h = hashlib.sha256()
    for rel in SOURCES:
        h.update(rel.encode())
        h.update((PKG / rel).read_bytes())
    return h.hexdigest()


def cache_dirs() -> list[Path]:
    """Where numba keeps MODULES' caches: __pycache__ beside the sources (the first holds the stamp), or under
    NUMBA_CACHE_DIR."""
    packages = dict.fromkeys(["fast", *(m.split("/")[0] for m in MODULES)])  # fast's first: it holds the stamp
    dirs = [PKG / pkg / "__pycache__" for pkg in packages]
    if os.environ.get("NUMBA_CACHE_DIR"):
        dirs.append(Path(os.environ["NUMBA_CACHE_DIR"]))
    return dirs


def ensure_fresh() -> bool:
    """Drop stale cache files; True if any were dropped. Never raises (a read-only tree just recompiles)."""
    try:
        digest = sources_digest()
        stamp = cache_dirs()[0] / STAMP
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return False
        dropped = False
        for d in cache_dirs():
            for mod in (m.rsplit("/", 1)[-1] for m in MODULES):
                for f in list(d.rglob(f"{mod}.*.nbi")) + list(d.rglob(f"{mod}.*.nbc")) if d.is_dir() else []:
                    f.unlink(missing_ok=True)
                    dropped = True
        stamp.parent.mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest + "\n")
        return dropped
    except OSError:
        return False


_CHECKED: list[bool] = []


def ensure_fresh_once() -> None:
    """ensure_fresh, the first time a process asks."""
    if not _CHECKED:
        _CHECKED.append(ensure_fresh())


def loop_kernel_cached() -> bool:
    """True when numba's cache holds the loop kernel compiled from these sources: the stamp of ensure_fresh
    matches them and an index file of run_loop_nb for this Python is there. A file check (no numba import), for
    a client that only wants to know whether its runs will compile first; False means "ask numba"."""
    try:
        stamp = cache_dirs()[0] / STAMP
        if not (stamp.is_file() and stamp.read_text().strip() == sources_digest()):
            return False
        pattern = f"loop_nb.run_loop_nb-*.py{sys.version_info.major}{sys.version_info.minor}.nbi"
        return any(next(d.rglob(pattern), None) is not None for d in cache_dirs() if d.is_dir())
    except OSError:
        return False
