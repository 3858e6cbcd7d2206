"""Fake tasks for the runner tests (importable by pool workers: pytest puts tests/ on sys.path).

Each takes a plain resolved config dict, as real tasks do. No tests here.
"""

import os
import time

import numpy as np

from icelab import schema
from icelab.result import RunResult


def fake_result(cfg: dict) -> RunResult:
    """A short, seed-determined RunResult with every schema column."""
    n = int(round(cfg["sim"]["duration_s"] / cfg["sim"]["dt_s"]))
    rng = np.random.default_rng(cfg["sim"]["seed"])
    t = np.arange(n) * cfg["sim"]["dt_s"]
    data = {c: np.sin(t * (1 + i % 7)) + 0.01 * rng.standard_normal(n) for i, c in enumerate(schema.TIMESERIES_COLUMNS)}
    data["t_s"] = t
    metrics = {
        "rms_alpha_err_deg": float(np.std(data["alpha_deg"])),
        "omp_threads": os.environ.get("OMP_NUM_THREADS"),
    }
    return RunResult(data=data, metrics=metrics, config=cfg, label="fake")


def fake_task(cfg: dict) -> RunResult:
    """delta_bar picks the behaviour: 13 raises, 66 kills its worker process, 99 diverges, else completes."""
    delta_bar = cfg["controller"]["adp"]["delta_bar"]
    if delta_bar == 13.0:
        raise RuntimeError("injected failure")
    if delta_bar == 66.0:
        os._exit(3)
    result = fake_result(cfg)
    if delta_bar == 99.0:
        result.status, result.reason, result.t_fail_s = "diverged", "body rate beyond limit", 0.1
    time.sleep(cfg["sim"].get("max_rate_dps", 0) == 123.0)  # max_rate_dps=123 makes a run take 1 s
    return result


def engine_task(cfg: dict) -> RunResult:
    """fake_task with the metrics' own "status" key first, as icelab.sim.metrics.compute_metrics writes it
    (a failed run raises, so it stores no metrics at all)."""
    result = fake_task(cfg)
    result.metrics = {"status": result.status, **result.metrics}
    return result


class KillOnce:
    """A task that completes like fake_result, but the first attempt of each run kills its worker process in
    the middle of storing the run (after the temp directory and its first files exist). marker_dir (shared by
    every worker) remembers the attempts: marker_dir/<seed> holds the pid of the killed worker."""

    def __init__(self, marker_dir: str) -> None:
        self.marker_dir = marker_dir

    def __call__(self, cfg: dict) -> RunResult:
        result = fake_result(cfg)
        marker = os.path.join(self.marker_dir, str(cfg["sim"]["seed"]))
        if not os.path.exists(marker):
            result.metrics["dies"] = _DieWhenSerialised(marker)  # metrics.json comes after three other files
        return result


class _DieWhenSerialised:
    """Kills its process when the store turns it into JSON (icelab.store.runs._json_default calls tolist)."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def tolist(self):
        with open(self.marker, "w") as fh:
            fh.write(str(os.getpid()))
        os._exit(9)


class _Marker:
    """Writes its file when the interpreter tears the module down (a worker that exits normally)."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __del__(self, _open=os.open, _write=os.write, _close=os.close, _flags=os.O_WRONLY | os.O_CREAT) -> None:
        fd = _open(self.path, _flags)  # bound at definition: builtins may be gone by the time teardown calls this
        _write(fd, b"torn down")
        _close(fd)


_KEPT: list = []


def leave_teardown_marker(path: str) -> int:
    """Keep a _Marker alive in this (worker) process until it exits; returns the worker's pid."""
    _KEPT.append(_Marker(path))
    return os.getpid()
