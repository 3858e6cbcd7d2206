"""The code fingerprint: which icelab sources and numeric package versions made a result (stored runs, caches).

Its own module, in the lowest layer, so that every cache (composition, figures) and the store key on the same
fingerprint without importing each other.
"""

from __future__ import annotations

import functools
import hashlib
from importlib import metadata
from pathlib import Path

NUMERIC_PACKAGES = ("numpy", "scipy", "numba", "llvmlite")


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 (16 hex) of every icelab source file and the numerical packages' versions.

    A stored run is reused only if it was made by the same code: a bug fix makes old results stale.
    """
    h = hashlib.sha256()
    root = Path(__file__).parent  # the icelab package
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    for name in NUMERIC_PACKAGES:
        try:
            h.update(f"{name}={metadata.version(name)}".encode())
        except metadata.PackageNotFoundError:
            pass
    return h.hexdigest()[:16]
