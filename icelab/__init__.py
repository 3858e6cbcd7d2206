"""icelab: a workbench for flight-control research on the ICE tailless aircraft.

The notebook API (imported on first use, so ``import icelab`` stays fast)::

    import icelab
    cfg = icelab.compose("sim2", ["delta_bar=17.8"])         # the resolved config, a plain dict
    res = icelab.simulate("sim2", ["delta_bar=17.8"])        # one run -> RunResult (res["alpha_deg"], res.metrics)
    res = icelab.simulate("sim2", ["seed=3"], store="runs")  # through the run store (reused when stored)
    runs = icelab.load_runs("runs")                          # pandas.DataFrame, one row per stored run
    run = icelab.load_run("sim2-adp-db5.6")                  # a stored run by id, name or unique prefix
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from icelab._version import __version__ as __version__  # re-exported

# One BLAS thread unless the user chose otherwise: a run is serial by design (sweeps parallelise over processes),
# and OpenBLAS's idle worker threads otherwise spin on another core through a whole run with sensors, taking it
# from the pool's other worker (docs/performance.md). Read by numpy when it loads: a process that imported numpy
# before icelab keeps its own setting.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

__all__ = ["compose", "load_run", "load_runs", "simulate"]

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from icelab.result import RunResult


def compose(experiment: str | None, overrides: Sequence[str] = ()) -> dict[str, Any]:
    """The resolved config of an experiment (sim1, sim2, or None) with Hydra overrides, as a plain dict.
    Raises icelab.composition.compose.ConfigError (one line) on bad input."""
    from icelab.composition import compose as _compose

    return _compose.to_plain(_compose.compose_config(experiment, list(overrides)))


def simulate(
    experiment: str | None, overrides: Sequence[str] = (), *, store: str | Path | None = None, force: bool = False
) -> RunResult:
    """Fly one run and return its RunResult. With ``store`` (a run store directory, e.g. "runs") the run goes
    through the store like `icelab run`: stored, or reused when an identical config is there (``force`` reruns)."""
    from icelab.composition import compose as _compose

    overrides = list(overrides)
    config = compose(experiment, overrides)
    _compose.check_aero(config)
    if store is None:
        from icelab.sim.loop import simulate as _simulate

        return _simulate(config)
    from icelab.batch.experiment import run_single
    from icelab.store import load_run as _load

    rec = run_single(experiment, overrides, config, Path(store), force=force)
    if rec.path is None:  # pragma: no cover - the runner always stores
        raise RuntimeError(f"run {rec.spec.run_id} was not stored: {rec.reason}")
    return _load(rec.path)


def load_runs(store: str | Path = "runs", config: str = "varying") -> pd.DataFrame:
    """Every stored run as a row: run_id, name, experiment, status, overrides, the config values that vary
    between runs (dotted keys; ``config="all"`` for every key), scalar metrics, started_at, wall_s, path.
    A store without runs gives an empty frame; a directory that does not exist raises FileNotFoundError (a file:
    NotADirectoryError), as `icelab list DIR` refuses it."""
    from icelab.store.runs import not_a_store
    from icelab.store.table import runs_frame

    if error := not_a_store(Path(store)):
        raise error
    return runs_frame(store, config=config)


def load_run(run: str | Path, store: str | Path = "runs") -> RunResult:
    """A stored run by directory, id, name (the id without its hash) or unique id prefix."""
    from icelab.store import load_run as _load
    from icelab.store import resolve_run

    return _load(resolve_run(run, Path(store)))
