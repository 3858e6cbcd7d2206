"""Provenance for meta.json: versions, git state, host, times."""

from __future__ import annotations

import functools
import hashlib
import platform
import socket
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from icelab._version import __version__
from icelab.fingerprint import code_fingerprint, package_version

PACKAGES = ("numpy", "scipy", "pandas", "pyarrow", "hydra-core", "omegaconf", "numba", "typer", "distributed")


def utc_now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


def _git(*args: str) -> str | None:
    repo = Path(__file__).resolve().parents[2]  # icelab/store/provenance.py -> the checkout
    try:
        out = subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def git_state_from_status(text: str) -> dict[str, Any] | None:
    """Commit and dirty flag from `git status --porcelain=v2 --branch --untracked-files=no`: the commit is its
    branch.oid line (HEAD), dirty when it lists an entry (what --porcelain lists); None without a commit."""
    lines = text.splitlines()
    oid = next((ln.split()[2] for ln in lines if ln.startswith("# branch.oid ")), None)
    if oid is None or oid == "(initial)":
        return None
    return {"git_commit": oid, "git_dirty": any(ln and not ln.startswith("#") for ln in lines)}


@functools.lru_cache(maxsize=1)
def git_state() -> dict[str, Any]:
    """Commit and dirty flag of the icelab source tree, when it is a git checkout: one git call (a git older
    than 2.11 has no porcelain v2: rev-parse and status then)."""
    status = _git("status", "--porcelain=v2", "--branch", "--untracked-files=no")
    state = git_state_from_status(status) if status is not None else None
    if state is not None:
        return state
    commit = _git("rev-parse", "HEAD")
    if not commit:
        return {"git_commit": None, "git_dirty": None}
    status = _git("status", "--porcelain", "--untracked-files=no")
    return {"git_commit": commit, "git_dirty": bool(status) if status is not None else None}


SIMD_FLAGS = ("avx512f", "avx2", "fma", "sse4_2", "asimd", "sve")  # the ones numba's and BLAS's code paths follow


def cpu_from_cpuinfo(text: str) -> str:
    """'<model name> (<SIMD flags>)' from the text of /proc/cpuinfo; '' when it names no model."""
    fields: dict[str, str] = {}
    for line in text.splitlines():
        key, sep, value = line.partition(":")
        if sep and key.strip() not in fields:
            fields[key.strip()] = value.strip()
    model = fields.get("model name") or fields.get("Model") or fields.get("CPU part", "")
    flags = set((fields.get("flags") or fields.get("Features", "")).split())
    simd = [f for f in SIMD_FLAGS if f in flags]
    return f"{model} ({' '.join(simd)})" if model and simd else model


@functools.lru_cache(maxsize=1)
def cpu() -> str:
    """The processor, for meta.json: runs agree bit for bit on one CPU and library set, closely across CPUs
    (README, Reproducibility)."""
    try:
        described = cpu_from_cpuinfo(Path("/proc/cpuinfo").read_text(errors="replace"))
    except OSError:
        described = ""
    return described or platform.processor() or platform.machine()


@functools.lru_cache(maxsize=1)
def environment() -> dict[str, Any]:
    versions = {name: v for name in PACKAGES if (v := package_version(name)) is not None}
    return {
        "icelab_version": __version__,
        **git_state(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu": cpu(),
        "packages": versions,
    }


def host() -> str:
    return socket.gethostname()


@functools.lru_cache(maxsize=16)
def _file_sha256(path: str, mtime_ns: int, size: int) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def aero_fingerprint(source: str) -> str:
    """SHA-256 (16 hex) of the aero table file a config names ('surrogate': the shipped file)."""
    from icelab.aero.tables import surrogate_path

    path = surrogate_path() if str(source) == "surrogate" else Path(source).expanduser()
    try:
        st = path.stat()
    except OSError:
        return "missing"
    return _file_sha256(str(path), st.st_mtime_ns, st.st_size)


def reuse_key(config: dict[str, Any]) -> str:
    """What must match, besides the config hash, for a stored run to stand for a new one."""
    return f"{code_fingerprint()}-{aero_fingerprint(config.get('aircraft', {}).get('aero_db', 'surrogate'))}"
