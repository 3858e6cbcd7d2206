"""The run store: one directory per run, written atomically, read back into a RunResult.

Layout of ``<root>/<run_id>/`` (root is ``runs/`` unless ``--out`` says otherwise)::

    config.yaml         the resolved config
    overrides.yaml      experiment and overrides as the user typed them
    meta.json           provenance: icelab version, git commit and dirty flag, seed, host, Python and
                        package versions, config hash, start/end time (UTC, ISO 8601), wall time (s)
    timeseries.parquet  columns of schema.TIMESERIES_COLUMNS, units in the names (zstd); absent if failed
    metrics.json        the run's metrics (icelab.sim.metrics)
    status.json         {"status": completed|diverged|failed, "reason", "t_fail_s", "finished_at"}
    run.log             what the run logged, and the traceback of a failure

A run is written into ``<root>/.tmp-<run_id>-<pid>/`` and renamed into place when every file is there,
so a directory named like a run is always complete. The run id is
``<experiment>-<controller>[-<settings>]-<hash10>`` (icelab.store.naming), where the hash is :func:`config_hash`
of the resolved config: asking for the same config finds the same run (dedup).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from icelab.result import RunResult
from icelab.store.naming import HASH_LEN, run_name

FINISHED = ("completed", "diverged")  # deterministic outcomes: reused unless --force
HASH_EXCLUDE = ("hydra", "out", "output_dir")  # top-level keys that are paths, not physics
# byte_stream_split makes float64 compress well (a noisy 50 s run: 2.6 MB -> 1.9 MB); see tests/test_store.py
PARQUET = {
    "compression": "zstd",
    "compression_level": 9,
    "use_byte_stream_split": True,
    "use_dictionary": False,
}


class StoreError(ValueError):
    """A store path that cannot be used (one line)."""


def _canonical(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, list | tuple):
        return [_canonical(v) for v in obj]
    if isinstance(obj, float):
        return repr(obj) if not math.isfinite(obj) else float(obj)
    return obj


def config_hash(config: dict[str, Any]) -> str:
    """SHA-256 of the canonical JSON of a resolved config, without output paths (HASH_EXCLUDE)."""
    body = {k: v for k, v in config.items() if k not in HASH_EXCLUDE}
    text = json.dumps(_canonical(body), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def make_run_id(config: dict[str, Any], digest: str | None = None, tag: str = "") -> str:
    """``<experiment>-<controller>[-<tag>]-<hash10>``; ``tag`` is naming.settings_tag (the distinguishing settings)."""
    digest = digest or config_hash(config)
    exp = str(config.get("experiment", "custom"))
    ctrl = str(config.get("controller", {}).get("name", "run"))
    return "-".join(p for p in (exp, ctrl, tag, digest[:HASH_LEN]) if p)


def _json_default(obj: Any) -> Any:
    if hasattr(obj, "tolist"):
        return obj.tolist()
    if hasattr(obj, "item"):
        return obj.item()
    return str(obj)


def write_json(path: Path, obj: Any) -> None:
    write_text(path, json.dumps(obj, indent=2, default=_json_default, allow_nan=True) + "\n")


def write_text(path: Path, text: str) -> None:
    """Write via a temp file in the same directory, then rename (atomic on POSIX)."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


@dataclass
class StoredRun:
    """What one run directory says about itself, without reading its time series."""

    path: Path
    status: dict[str, Any]
    meta: dict[str, Any]
    overrides: dict[str, Any]
    metrics: dict[str, Any] = field(default_factory=dict)

    @property
    def run_id(self) -> str:
        return self.path.name

    @property
    def finished(self) -> bool:
        return self.status.get("status") in FINISHED


def ensure_writable(root: Path, flag: str = "--out") -> Path:
    """Check that runs can be stored under root (created only when a run is written). Raises StoreError."""
    if not str(root).strip():
        raise StoreError(f"{flag} needs a directory (got an empty path)")
    root = Path(root)
    probe = root
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise StoreError(f"{flag} {root}: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise StoreError(f"{flag} {root}: {probe} is not writable")
    try:  # os.access trusts permission bits; root may still be refused (read-only or virtual file systems)
        tempfile.TemporaryDirectory(dir=probe, prefix=".icelab-probe-").cleanup()
    except OSError as exc:
        raise StoreError(f"{flag} {root}: cannot write in {probe} ({exc.strerror or exc})") from None
    return root


def write_run(
    root: Path,
    run_id: str,
    *,
    config: dict[str, Any],
    overrides: dict[str, Any],
    meta: dict[str, Any],
    status: dict[str, Any],
    log: str = "",
    result: RunResult | None = None,
) -> Path:
    """Write one run directory atomically; an existing run with this id is replaced."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    final = root / run_id
    tmp = root / f".tmp-{run_id}-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    try:
        write_text(tmp / "config.yaml", yaml.safe_dump(config, sort_keys=False))
        write_text(tmp / "overrides.yaml", yaml.safe_dump(overrides, sort_keys=False))
        write_json(tmp / "meta.json", meta)
        write_json(tmp / "metrics.json", result.metrics if result is not None else {})
        if result is not None and result.data:
            result.to_frame().to_parquet(tmp / "timeseries.parquet", index=False, **PARQUET)
        write_text(tmp / "run.log", log)
        write_json(tmp / "status.json", status)
        _swap_into_place(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return final


def _swap_into_place(tmp: Path, final: Path) -> None:
    if final.exists():
        old = final.with_name(f".old-{final.name}-{os.getpid()}")
        os.replace(final, old)
        os.replace(tmp, final)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, final)


def remove_stale_tmp(root: Path, run_id: str) -> None:
    """Remove temp dirs of this run left by dead processes (an interrupted earlier attempt)."""
    for tmp in Path(root).glob(f".tmp-{run_id}-*"):
        pid = tmp.name.rsplit("-", 1)[-1]
        if pid.isdigit() and (int(pid) == os.getpid() or not _alive(int(pid))):
            shutil.rmtree(tmp, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def read_run(path: Path) -> StoredRun | None:
    """The stored run at path, or None if path is not a complete run directory."""
    path = Path(path)
    status = _read_json(path / "status.json")
    if not status:
        return None
    try:
        overrides = yaml.safe_load((path / "overrides.yaml").read_text()) or {}
    except (OSError, yaml.YAMLError):
        overrides = {}
    return StoredRun(path, status, _read_json(path / "meta.json"), overrides, _read_json(path / "metrics.json"))


def find_finished(root: Path, run_id: str, digest: str, reuse_key: str | None = None) -> StoredRun | None:
    """A completed or diverged run with exactly this config hash (and, if given, made by the same code on the
    same aero file: the reuse key), if stored. A run made by other code is stale and is run again."""
    run = read_run(Path(root) / run_id)
    if run is None:  # stored under another name (names made by an older icelab): the hash decides
        named = sorted(p for p in Path(root).glob(f"*-{digest[:HASH_LEN]}") if not p.name.startswith("."))
        run = next((r for p in named if (r := read_run(p)) and r.meta.get("config_hash") == digest), None)
    if run is None or not run.finished or run.meta.get("config_hash") != digest:
        return None
    if reuse_key is not None and run.meta.get("reuse_key") != reuse_key:
        return None
    return run


def list_runs(root: Path) -> list[StoredRun]:
    """Every complete run directory directly under root, oldest first."""
    root = Path(root)
    if not root.is_dir():
        return []
    runs = [r for p in root.iterdir() if p.is_dir() and not p.name.startswith(".") and (r := read_run(p))]
    return sorted(runs, key=lambda r: (r.meta.get("started_at", ""), r.run_id))


def resolve_run(ref: str | Path, root: Path = Path("runs")) -> Path:
    """A run directory from a path, an exact run id, an exact name (the id without its hash), or a unique
    id prefix under root. Raises StoreError, listing the candidates when several match."""
    path = Path(ref)
    if (path / "status.json").is_file():
        return path
    if (Path(root) / str(ref) / "status.json").is_file():
        return Path(root) / str(ref)
    runs = list_runs(root)
    named = [r for r in runs if run_name(r.run_id) == str(ref)]
    for matches in (named, [r for r in runs if r.run_id.startswith(str(ref))]):
        if len(matches) == 1:
            return matches[0].path
        if matches:
            more = f" and {len(matches) - 8} more" if len(matches) > 8 else ""
            shown = ", ".join(m.run_id for m in matches[:8]) + more
            raise StoreError(f"run {ref!r} matches {len(matches)} runs in {root}: {shown}")
    raise StoreError(f"no run {ref!r} in {root} (icelab list shows the stored runs)")


def load_run(path: str | Path) -> RunResult:
    """Read a run directory back into a RunResult, with status, reason, metrics and config filled in."""
    import pandas as pd

    path = Path(path)
    run = read_run(path)
    if run is None:
        raise StoreError(f"{path}: not a complete run directory (no status.json)")
    config = yaml.safe_load((path / "config.yaml").read_text()) or {}
    ts = path / "timeseries.parquet"
    frame = pd.read_parquet(ts) if ts.is_file() else pd.DataFrame()
    return RunResult.from_frame(
        frame,
        status=run.status.get("status", "failed"),
        t_fail_s=run.status.get("t_fail_s"),
        reason=run.status.get("reason", ""),
        metrics=run.metrics,
        config=config,
        label=run_name(run.run_id),
    )
