"""Sweeps (``icelab run -m``): Hydra's multirun syntax expanded with its public override parser.

Comma lists, range(), choice() and glob() are expanded by ``Override.sweep_string_iterator`` and combined as a
product, a key given twice counting once (the last one wins), as Hydra 1.3's BasicSweeper does.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import ChoiceSweep, Override, RangeSweep, Sweep
from hydra.errors import HydraException

from icelab.composition.compose import (
    Composer,
    ConfigError,
    expand_aliases,
    hydra_context,
    one_line,
    refuse_hydra_keys,
    refuse_unprintable,
    unparsable,
)

MAX_JOBS = 5000  # default of `icelab run -m --max-jobs`


def _job_values(override: Override) -> list[str]:
    """The ``key=value`` lines one parsed override contributes to the product."""
    key = override.get_key_element()
    if not override.is_sweep_override():
        return [f"{key}={override.get_value_element_as_str()}"]
    _check(override)
    if not override.is_discrete_sweep():  # interval(): a range of reals, nothing to list
        raise ConfigError(f"bad sweep: {override.input_line}: an interval has no list of values to run")
    return [f"{key}={value}" for value in override.sweep_string_iterator()]


def _check(override: Override) -> None:
    """What Hydra's expansion would crash on, refused in one line: a range of step 0 or of a bound that is not
    finite, a sweep inside a list of values (``choice(1,2),choice(3)``)."""
    value = override.value()
    if isinstance(value, RangeSweep):
        bounds = (float(value.start), float(value.stop), float(1 if value.step is None else value.step))
        if bounds[2] == 0 or not all(map(math.isfinite, bounds)):
            raise ConfigError(f"bad sweep: {override.input_line}: a range needs finite bounds and a step other than 0")
    elif isinstance(value, ChoiceSweep) and any(isinstance(v, Sweep) for v in value.list):
        raise ConfigError(f"bad sweep: {override.input_line}: a sweep inside a list of values (one sweep per key)")


def _per_key(overrides: list[str], of: Callable[[Override], Any]) -> dict[str, Any]:
    """{key: of(parsed override)} by Hydra's override parser (a key given twice: the last one wins)."""
    refuse_unprintable(overrides)
    try:
        with hydra_context() as loader:
            parsed = OverridesParser.create(config_loader=loader).parse_overrides(overrides)
            return {o.get_key_element(): of(o) for o in parsed}
    except HydraException as exc:
        from hydra.errors import OverrideParseException

        why = unparsable(overrides, exc) if isinstance(exc, OverrideParseException) else one_line(exc)
        raise ConfigError(f"bad sweep: {why}") from None


def expand_sweep(experiment: str | None, overrides: Sequence[str]) -> list[list[str]]:
    """Hydra's multirun expansion (comma lists, range, choice, glob; products): one override list per job."""
    per_key = _per_key(list(overrides), _job_values)
    jobs = [list(job) for job in itertools.product(*per_key.values())]
    if not jobs:
        raise ConfigError(f"the sweep {' '.join(overrides)} expands to no runs")
    return jobs


def _sweep_length(override: Override) -> int:
    """How many values one parsed override takes, without listing a range (shuffled or not)."""
    if not override.is_sweep_override():
        return 1
    _check(override)
    value = override.value()
    if isinstance(value, RangeSweep):
        start, stop, step = float(value.start), float(value.stop), float(1 if value.step is None else value.step)
        return max(0, math.ceil((stop - start) / step))
    return sum(1 for _ in override.sweep_string_iterator())


def count_sweep(overrides: Sequence[str]) -> int:
    """The number of jobs a sweep expands to (the product of the swept lengths), without expanding it.
    A key given twice counts once (the last one wins), as in expand_sweep."""
    return math.prod(_per_key(expand_aliases(overrides), _sweep_length).values())


def check_sweep_size(overrides: Sequence[str], max_jobs: int = MAX_JOBS) -> int:
    """count_sweep, refused above max_jobs (before anything is composed). Raises ConfigError."""
    n = count_sweep(overrides)
    if n > max_jobs:
        raise ConfigError(f"the sweep has {n:,} jobs, more than --max-jobs {max_jobs:,}: narrow it or raise --max-jobs")
    if n == 0:
        raise ConfigError(f"the sweep {' '.join(overrides)} expands to no runs")
    return n


def compose_sweep(experiment: str | None, overrides: Sequence[str]) -> list[tuple[list[str], dict[str, Any]]]:
    """Expand a sweep and compose + validate every job (Composer: Hydra once per group choice) before anything
    runs; the configs come back as plain dicts."""
    out = []
    refuse_hydra_keys(overrides)
    jobs = expand_sweep(experiment, overrides)
    with hydra_context():
        composer = Composer()
        for job in jobs:
            try:
                out.append((job, composer(experiment, job)))
            except ConfigError as exc:
                raise ConfigError(f"{' '.join(job)}: {exc}") from None
    return out
