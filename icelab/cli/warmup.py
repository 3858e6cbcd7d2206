"""`icelab warmup`: compile the fast engine's numba kernels into numba's on-disk cache, so that the first run
after an install does not spend about a minute compiling (make install runs it once)."""

from __future__ import annotations

import time
from collections.abc import Callable

# One short run per compiled path: the three controllers (sim1) and the sinusoidal disturbance (sim2).
WARMUP_RUNS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("sim1", ("controller=adp",)),
    ("sim1", ("controller=indipi",)),
    ("sim1", ("controller=proportional",)),
    ("sim2", ("delta_bar=17.8",)),
)
DURATION_S = 0.05


def warmup(say: Callable[[str], None] = lambda _m: None) -> dict[str, float]:
    """Fly WARMUP_RUNS for DURATION_S on the fast engine (nothing stored): numba compiles what its cache lacks
    and writes it there. -> {"wall_s": ..., "compile_s": ...} (compile_s: numba compiling, not cache loads)."""
    import numpy as np

    from icelab.batch.worker import compile_clock
    from icelab.composition import compose
    from icelab.fast.loop_nb import compile_pending
    from icelab.scenario.metrics import high_passed
    from icelab.sim.loop import simulate

    if compile_pending():
        say("compiling the fast engine (numba, about a minute of CPU, once; later runs load it from the cache) ...")
    t0 = time.perf_counter()
    with compile_clock() as compile_s:
        for experiment, overrides in WARMUP_RUNS:
            ov = [*overrides, f"sim.duration_s={DURATION_S}", "sim.engine=fast"]
            res = simulate(compose.to_plain(compose.compose_config(experiment, ov)))
            if res.status != "completed":  # pragma: no cover - a 0.05 s run from trim does not diverge
                raise RuntimeError(f"warm-up run {experiment} {' '.join(overrides)}: {res.status} ({res.reason})")
        high_passed(np.linspace(0.0, 1.0, 64), 0.01)  # the chatter metric's filter (runs of 64 rows and more)
    return {"wall_s": time.perf_counter() - t0, "compile_s": compile_s[0]}
