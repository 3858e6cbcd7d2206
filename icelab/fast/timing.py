"""A cycle counter for compiled code (x86 TSC via llvm.readcyclecounter) and its rate, for ctrl_time_us."""

from __future__ import annotations

import functools
import time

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


@functools.lru_cache(maxsize=1)
def cycles_per_us() -> float:
    """Counter ticks per microsecond, measured once per process against perf_counter (~20 ms); 0 if none."""
    c0, t0 = _read(), time.perf_counter()
    while time.perf_counter() - t0 < 0.02:
        pass
    c1, t1 = _read(), time.perf_counter()
    return max(0.0, (c1 - c0) / ((t1 - t0) * 1e6))
