"""A cycle counter for compiled code (x86 TSC via llvm.readcyclecounter) and its rate, for ctrl_time_us."""

from __future__ import annotations

import time

import numpy as np
from numba import njit, types
from numba.extending import intrinsic


@intrinsic
def cycles(typingctx):
    """The CPU's time-stamp counter (0 on targets without one)."""
    from llvmlite import ir

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = builder.module.declare_intrinsic("llvm.readcyclecounter", fnty=fnty)
        return builder.call(fn, [])

    return types.int64(), codegen


@njit(cache=True)
def _read():
    return cycles()


def reading() -> tuple[int, float]:
    """(counter, perf_counter) now."""
    return _read(), time.perf_counter()


_RATE: list[float] = []  # the rate, once measured


def cycles_per_us(since: tuple[int, float] | None = None) -> float:
    """Counter ticks per microsecond, measured once per process against perf_counter over at least 20 ms; 0 if
    none. ``since``: an earlier reading() to measure from (icelab.fast.loop_nb.fast_run takes one before the
    run flies, so the interval is the flight's, not a wait); else from now."""
    if not _RATE:
        c0, t0 = reading() if since is None else since
        while time.perf_counter() - t0 < 0.02:
            pass
        c1, t1 = reading()
        _RATE.append(max(0.0, (c1 - c0) / ((t1 - t0) * 1e6)))
    return _RATE[0]


def to_us(ticks: np.ndarray, rate: float) -> None:
    """Counter ticks to microseconds in place at ``rate`` (cycles_per_us): ticks / rate, NaN without a counter
    (rate 0); the same values as dividing each step's ticks by the rate inside the kernel."""
    if rate > 0.0:
        ticks /= rate
    else:
        ticks[:] = np.nan
