"""Executors for the batch runner: a process pool (default), in-process, or a dask.distributed cluster.

Each factory returns a zero-argument callable that makes a fresh executor: the runner needs one to
replace a process pool broken by a worker that died.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future
from contextlib import contextmanager
from pathlib import Path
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
    """Spawned workers (a clean interpreter: no inherited threads, BLAS limited before numpy loads).
    multiprocessing is imported here: a single run in process does not need it."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    ctx = multiprocessing.get_context("spawn")

    def make() -> Executor:
        return ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=init_worker, initargs=(os.getpid(),))

    make.warmable = True  # type: ignore[attr-defined]  # its workers are this machine's: prestarted() helps
    return make


class Prestarted:
    """A factory whose first executor is made at once, each worker warming up (imports, numba cache, trim: about
    1.5 s) on a two-step run of one config of the sweep while the client still prepares; later calls make
    fresh executors. discard() shuts the first one down if nobody took it."""

    def __init__(self, factory: Callable[[], Executor], jobs: int, config: dict[str, Any]) -> None:
        from icelab.batch.worker import warm_up

        self.factory, self.first = factory, factory()
        for _ in range(jobs):
            self.first.submit(warm_up, config)

    def __call__(self) -> Executor:
        if self.first is not None:
            ex, self.first = self.first, None
            return ex
        return self.factory()

    def discard(self) -> None:
        if self.first is not None:
            terminate_workers(self.first)
            shutdown(self.first)
            self.first = None


def prestarted(factory: Callable[[], Executor], jobs: int, config: dict[str, Any]) -> Prestarted:
    return Prestarted(factory, jobs, config)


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


SHARED_MODES = ("auto", "yes", "no")


CONNECT_TIMEOUT_S = 10.0


def probe_scheduler(address: str, timeout_s: float | None = None) -> None:
    """Raise OSError unless a dask scheduler answers the handshake at address within timeout_s (ValueError for an
    address dask cannot parse). distributed's own connect waits for the handshake without a bound, so a port
    held by another service (an HTTP server) hung for minutes, and a failed Client printed a traceback later."""
    import asyncio

    from distributed.comm import connect
    from distributed.comm.addressing import parse_address
    from distributed.comm.registry import get_backend

    timeout_s = CONNECT_TIMEOUT_S if timeout_s is None else timeout_s
    try:
        get_backend(parse_address(address)[0])
    except ValueError as exc:
        raise ValueError(f"--address {address}: {exc}") from None

    async def handshake() -> None:
        comm = await asyncio.wait_for(connect(address, timeout=timeout_s), timeout_s + 1.0)
        await comm.close()

    try:
        asyncio.run(handshake())
    except asyncio.TimeoutError:
        raise OSError(f"no dask scheduler answered within {timeout_s:g} s (is this a dask scheduler's port?)") from None


class DaskExecutor:
    """Owns a distributed.Client and hands out its executor; close() closes the client.

    remote: its workers may run on other machines. prepare(root) decides whether they share the store: the
    client writes a random token file into <root>/.share/ and every worker checks that it sees it at the same
    absolute path (shared="auto": they store their runs there when all do; "yes": refuse otherwise; "no": never).
    Each task checks the token again, so a worker that joins later and does not see the store sends its
    result back whole. Workers must have one thread each (runs are CPU-bound): more is refused in one line.
    """

    remote = True

    def __init__(self, address: str, shared: str = "auto") -> None:
        from distributed import Client

        if shared not in SHARED_MODES:
            raise ValueError(f"--shared-store must be one of {', '.join(SHARED_MODES)}, not {shared!r}")
        self.want, self.share, self.mode_line, self._token_file = shared, None, "", None
        probe_scheduler(address)  # a bad scheme or a port that is not dask: one line, and no client left open
        self.client = Client(address, set_as_default=False, timeout=f"{CONNECT_TIMEOUT_S}s")
        try:
            self._check_threads()
        except ValueError:
            self.client.close()
            raise

    def _workers(self) -> dict[str, Any]:
        return self.client.scheduler_info(n_workers=-1)["workers"]

    def _check_threads(self) -> None:
        many = {a: w.get("nthreads", 1) for a, w in self._workers().items() if w.get("nthreads", 1) > 1}
        if many:
            addr, n = next(iter(many.items()))
            raise ValueError(
                f"dask worker {addr} has {n} threads: icelab runs are CPU-bound, start workers with --nthreads 1 "
                "(and --nworkers N for N processes)"
            )

    def __call__(self) -> Executor:
        return self.client.get_executor(pure=False)

    def n_workers(self) -> int:
        return max(1, sum(w.get("nthreads", 1) for w in self._workers().values()))

    def prepare(self, root: Path) -> DaskExecutor:
        """Decide once whether the workers share the store at root (see the class docstring); sets share (the
        token the tasks check, None when results come back whole) and mode_line. Raises ValueError."""
        if self.mode_line:
            return self
        root = Path(root).resolve()
        if self.want == "no":
            self.mode_line = f"store: {root} on this machine; results come back whole (--shared-store no)"
            return self
        from icelab.batch.worker import SHARE_DIR, drop_stale_tokens, sees_store, token_text
        from icelab.store.atomic import token

        share = token()
        self._token_file = root / SHARE_DIR / share
        self._token_file.parent.mkdir(parents=True, exist_ok=True)
        drop_stale_tokens(self._token_file.parent)  # left by killed clients of this host
        self._token_file.write_text(token_text())
        seen: dict[str, bool] = {}
        for wait_s in (0.0, 1.0):  # a network file system may show a new file late
            time.sleep(wait_s)
            seen = self.client.run(sees_store, str(root), share)
            if seen and all(seen.values()):
                break
        blind = sorted(a for a, ok in seen.items() if not ok)
        if not seen or blind:
            self._drop_token()
            who = f"{len(blind)} of {len(seen)} workers do not see" if seen else "no worker sees"
            if self.want == "yes":
                raise ValueError(f"--shared-store yes: {who} {root} (give --out a path every worker mounts)")
            self.mode_line = f"store: {root} on this machine; {who} it, so results come back whole"
            return self
        self.share = share
        self.mode_line = f"store: shared, {len(seen)} workers write their runs into {root} (results stay there)"
        return self

    def _drop_token(self) -> None:
        if self._token_file is not None:
            self._token_file.unlink(missing_ok=True)
            self._token_file = None

    def close(self) -> None:
        self._drop_token()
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


class SessionPool:
    """One process pool for several batches (a paper run, its study, the scenarios): each batch borrows the live
    pool (BorrowedExecutor), so the workers start once; a pool broken by a worker that died is replaced at the
    next borrow, as the runner needs to rerun the culprit alone. close() shuts the live pool down."""

    def __init__(self, factory: Callable[[], Executor]) -> None:
        self.factory, self.live, self.made = factory, None, 0

    def __call__(self) -> Executor:
        if self.live is not None and getattr(self.live, "_broken", False):
            shutdown(self.live)
            self.live = None
        if self.live is None:
            self.live, self.made = self.factory(), self.made + 1
        return BorrowedExecutor(self.live)

    def close(self) -> None:
        if self.live is not None:
            shutdown(self.live)
            self.live = None


@contextmanager
def session_pool(executor: Any, jobs: int) -> Iterator[Any]:
    """The caller's executor as it is, or (None) one SessionPool of `jobs` process workers for the block."""
    if executor is not None:
        yield executor
        return
    pool = SessionPool(process_pool(jobs))
    try:
        yield pool
    finally:
        pool.close()


def as_factory(executor: Executor | Callable[[], Executor] | None, jobs: int) -> tuple[Callable[[], Executor], bool]:
    """(factory, renewable): a fresh executor per call, or the caller's own one (not renewable)."""
    if executor is None:
        return process_pool(jobs), True
    if isinstance(executor, Executor):
        return (lambda: BorrowedExecutor(executor)), False
    return executor, True


IN_FLIGHT_PER_JOB = 2  # with 1, a worker idled ~9 ms a run while the client recorded the last and sent the next


def in_flight(executor: Any, jobs: int) -> int:
    """How many runs the runner hands out at once: two per job, so that a worker starts its next run while the
    client records the last; one for the serial executor (it runs each task as it is handed out). The price: when
    a worker dies, twice as many runs are in flight, and each is rerun alone to find the culprit."""
    if executor is SerialExecutor or isinstance(executor, SerialExecutor):
        return 1
    return IN_FLIGHT_PER_JOB * max(1, jobs)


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


def make_executor(
    kind: str, jobs: int, address: str | None = None, root: Path | None = None, shared: str = "auto"
) -> tuple[Callable[[], Executor], Any, int]:
    """(executor factory, close function or None, how many runs at once: run_batch's jobs) for --executor. With dask
    and a root, the shared-store question is settled here (DaskExecutor.prepare; its mode_line says the answer)."""
    if kind == "process":
        return process_pool(jobs), None, jobs
    if kind == "serial":
        return SerialExecutor, None, 1
    if kind == "dask":
        if not address:
            raise ValueError("--executor dask needs --address tcp://HOST:PORT (the scheduler)")
        try:
            dask = DaskExecutor(address, shared)
        except ImportError:
            raise ValueError("--executor dask needs the distributed extra: pip install 'icelab[distributed]'") from None
        except OSError as exc:
            raise ValueError(f"cannot reach the dask scheduler at {address}: {exc}") from None
        if root is not None:
            try:
                dask.prepare(root)
            except (ValueError, OSError) as exc:
                dask.close()
                raise ValueError(str(exc)) from None
        return dask, dask.close, max(jobs, dask.n_workers())  # run_batch keeps two runs per worker in flight
    raise ValueError(f"--executor must be one of {', '.join(EXECUTORS)}, not {kind!r}")
