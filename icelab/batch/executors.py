"""Executors for the batch runner: a process pool (default), in-process, or a dask.distributed cluster.

Each factory returns a zero-argument callable that makes a fresh executor: the runner needs one to
replace a process pool broken by a worker that died.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any

from icelab.batch.worker import init_worker

EXECUTORS = ("process", "serial", "dask")


class SerialExecutor(Executor):
    """Runs each task in the calling process when it is submitted (debugging, tests, --executor serial)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:
            if isinstance(exc, KeyboardInterrupt | SystemExit):
                raise
            fut.set_exception(exc)
        return fut


def process_pool(jobs: int) -> Callable[[], Executor]:
    """Spawned workers (a clean interpreter: no inherited threads, BLAS limited before numpy loads)."""
    ctx = multiprocessing.get_context("spawn")
    return lambda: ProcessPoolExecutor(
        max_workers=jobs, mp_context=ctx, initializer=init_worker, initargs=(os.getpid(),)
    )


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM (what `timeout`, `kill` and batch schedulers send) handled like Ctrl-C for the block: it
    raises KeyboardInterrupt in the main thread, so workers are reaped and the finished runs reported."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):  # noqa: ANN001
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class DaskExecutor:
    """Owns a distributed.Client and hands out its executor; close() closes the client.

    remote: its workers may not share this machine's file system, so results come back to be stored here.
    """

    remote = True

    def __init__(self, address: str) -> None:
        from distributed import Client

        self.client = Client(address, set_as_default=False, timeout="10s")

    def __call__(self) -> Executor:
        return self.client.get_executor(pure=False)

    def n_workers(self) -> int:
        return max(1, sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()))

    def close(self) -> None:
        self.client.close()


class BorrowedExecutor(Executor):
    """An executor the caller owns, seen through a proxy: the runner submits to it but never shuts it down."""

    def __init__(self, inner: Executor) -> None:
        self.inner = inner

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        return self.inner.submit(fn, *args, **kwargs)

    @property
    def _processes(self) -> Any:
        return getattr(self.inner, "_processes", None)


def as_factory(executor: Executor | Callable[[], Executor] | None, jobs: int) -> tuple[Callable[[], Executor], bool]:
    """(factory, renewable): a fresh executor per call, or the caller's own one (not renewable)."""
    if executor is None:
        return process_pool(jobs), True
    if isinstance(executor, Executor):
        return (lambda: BorrowedExecutor(executor)), False
    return executor, True


def shutdown(ex: Executor) -> None:
    try:
        ex.shutdown(wait=True, cancel_futures=True)
    except TypeError:  # distributed's ClientExecutor has no cancel_futures
        ex.shutdown(wait=True)


def terminate_workers(executor: Executor) -> None:
    """Stop a process pool's workers now (after Ctrl-C); a no-op for other executors."""
    procs = list((getattr(executor, "_processes", None) or {}).values())
    for proc in procs:
        try:
            proc.terminate()
        except Exception:  # already gone
            pass
    for proc in procs:  # reap them, so their half-written temp dirs can be told stale
        try:
            proc.join(timeout=5)
        except Exception:
            pass


def make_executor(kind: str, jobs: int, address: str | None = None) -> tuple[Callable[[], Executor], Any, int]:
    """(executor factory, close function or None, how many runs to keep in flight) for --executor."""
    if kind == "process":
        return process_pool(jobs), None, jobs
    if kind == "serial":
        return SerialExecutor, None, 1
    if kind == "dask":
        if not address:
            raise ValueError("--executor dask needs --address tcp://HOST:PORT (the scheduler)")
        try:
            dask = DaskExecutor(address)
        except ImportError:
            raise ValueError("--executor dask needs the distributed extra: pip install 'icelab[distributed]'") from None
        except OSError as exc:
            raise ValueError(f"cannot reach the dask scheduler at {address}: {exc}") from None
        return dask, dask.close, max(jobs, dask.n_workers())
    raise ValueError(f"--executor must be one of {', '.join(EXECUTORS)}, not {kind!r}")
