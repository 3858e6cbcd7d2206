"""The run store: run directories (icelab.store.runs) and sweep directories (icelab.store.sweep)."""

from icelab.store.runs import (
    FINISHED,
    StoredRun,
    StoreError,
    StoreWriteError,
    commit_run,
    config_hash,
    ensure_writable,
    list_runs,
    load_run,
    make_run_id,
    read_run,
    resolve_run,
    write_run,
)
from icelab.store.sweep import SweepDir, list_sweeps, load_sweep

__all__ = [
    "FINISHED",
    "StoreError",
    "StoreWriteError",
    "commit_run",
    "StoredRun",
    "SweepDir",
    "config_hash",
    "ensure_writable",
    "list_runs",
    "list_sweeps",
    "load_run",
    "load_sweep",
    "make_run_id",
    "read_run",
    "resolve_run",
    "write_run",
]
