"""The code fingerprint: which icelab sources and numeric package versions made a result (stored runs, caches).

Its own module, in the lowest layer, so that every cache (composition, figures) and the store key on the same
fingerprint without importing each other.
"""

from __future__ import annotations

import email
import functools
import hashlib
import os
from importlib import metadata
from pathlib import Path

NUMERIC_PACKAGES = ("numpy", "scipy", "numba", "llvmlite")


@functools.cache
def package_version(name: str) -> str | None:
    """importlib.metadata.version(name), or None when it is not installed; once per process (the fingerprint,
    the caches' keys and the provenance ask for the same packages). The metadata is parsed up to the first empty
    line, where its headers end: the description after it (60 KB for scipy) made each call cost milliseconds."""
    try:
        dist = metadata.distribution(name)
    except metadata.PackageNotFoundError:
        return None
    text = dist.read_text("METADATA") or dist.read_text("PKG-INFO") or dist.read_text("") or ""
    return email.message_from_string(text.partition("\n\n")[0])["Version"]


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 (16 hex) of every icelab source file and the numerical packages' versions.

    A stored run is reused only if it was made by the same code: a bug fix makes old results stale.
    """
    h = hashlib.sha256()
    root = Path(__file__).parent  # the icelab package
    for path in sources(root):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())
    for name in NUMERIC_PACKAGES:
        if (version := package_version(name)) is not None:
            h.update(f"{name}={version}".encode())
    return h.hexdigest()[:16]


def sources(root: Path) -> list[Path]:
    """sorted(root.rglob("*.py")) without walking the __pycache__ directories, which hold no sources but
    thousands of cache files (numba's, the figures')."""
    found = []
    for folder, dirs, files in os.walk(root):
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        found.extend(Path(folder, f) for f in files if f.endswith(".py"))
    return sorted(found)
