"""Compose configs with Hydra's compose API: schemas in the ConfigStore, values in conf/.

Where conf/ is found (first that exists):

1. ``$ICELAB_CONF_DIR``, for a user's own config tree;
2. ``conf/`` beside the package, in a source checkout or an editable install (the canonical copy);
3. ``icelab/conf_pkg/`` inside an installed wheel, copied there from ``conf/`` at build time
   (``setup.py``).

Every problem a user can cause (unknown experiment, group option or key, wrong type, malformed sweep,
out-of-range value, bad aero file) raises :class:`ConfigError` with a one-line message, mapped from Hydra's and
OmegaConf's exception types (``_translate``), not from their text. Sweeps are in icelab.composition.sweep.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from icelab import choices
from icelab import config as schemas
from icelab.cfgutil import flatten, plain_copy, to_config
from icelab.config import ALIASES
from icelab.safe_text import escape_controls, text_problem
from icelab.schema import EFFECTORS, TIMESERIES_COLUMNS
from icelab.suggest import did_you_mean

if TYPE_CHECKING:
    from hydra.core.override_parser.types import Override
    from omegaconf import DictConfig

# Hydra and OmegaConf (~0.15 s of imports) are imported where a compose needs them: a run whose composed config
# comes from the cache (icelab.composition.cache) and is only validated here does not (tests/test_startup.py).

CONFIG_NAME = "config"
# Physical quantities and gains that must be > 0, and list-valued keys with their lengths.
POSITIVE = (
    "sim.dt_s",
    "sim.duration_s",
    "trim.V_fps",
    "initial.V_fps",
    "sim.max_rate_dps",
    "aircraft.weight_lbf",
    "aircraft.Ixx_slugft2",
    "aircraft.Iyy_slugft2",
    "aircraft.Izz_slugft2",
    "aircraft.span_ft",
    "aircraft.mac_ft",
    "aircraft.S_ft2",
    "aircraft.actuator_le_gain",
    "aircraft.actuator_fast_gain",
    "controller.adp.lam_per_s",
    "controller.adp.R",
    "controller.adp.Q",
    "controller.adp.K",
    "controller.adp.v_per_s",
    "controller.adp.k_filter_per_s",
    "controller.adp.converge_band",
    "controller.indipi.wls_gamma",
    "command.alpha_noise_sample_s",
)
LENGTHS = {
    "controller.ndi.K1_per_s": 3,
    "controller.indipi.K_rate_per_s": 3,
    "controller.adp.W0": 7,
    "disturbance.amplitude_rps2": 3,
    "disturbance.phase": 3,
}
MIN_DT_S, MAX_STEPS = 1e-4, 10_000_000
# A run holds its full-rate record in memory for the metrics: the columns' float64 arrays and their working copies
# (tests/test_input_faults.py measures the peak per step and holds this factor above it). Refused above
# MEMORY_SHARE of what the machine has available.
RECORD_COPIES, MEMORY_SHARE = 4, 0.8


def record_bytes(n_steps: int) -> int:
    """Estimated peak bytes of one run's time series in memory: steps x columns x float64 x copies."""
    return int(n_steps) * len(TIMESERIES_COLUMNS) * 8 * RECORD_COPIES


def available_bytes() -> int | None:
    """MemAvailable of /proc/meminfo (None where the file is missing or odd)."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


NOTICE_BYTES = 2**30


def memory_notice(plains: Sequence[dict[str, Any]], parallel: int = 1) -> str:
    """A line saying how much memory the largest run (times the runs flying at once) holds, above 1 GiB; else ''."""
    if not plains:
        return ""
    n = max(int(round(p["sim"]["duration_s"] / p["sim"]["dt_s"])) for p in plains)
    need = record_bytes(n) * max(1, min(parallel, len(plains)))
    if need < NOTICE_BYTES:
        return ""
    at_once = f" x {min(parallel, len(plains))} at once" if min(parallel, len(plains)) > 1 else ""
    return f"memory: about {need / 2**30:.1f} GiB for the time series ({n:,} steps per run{at_once})"


def check_memory(plain: dict[str, Any]) -> None:
    """A run whose record would not fit in memory is refused before it flies (it allocated 4.8 GiB unannounced).
    Not part of the cached validation: what is available changes from one call to the next."""
    dt_s, duration_s = plain["sim"]["dt_s"], plain["sim"]["duration_s"]
    n = int(round(duration_s / dt_s))
    need, have = record_bytes(n), available_bytes()
    if have is not None and need > MEMORY_SHARE * have:
        raise ConfigError(
            f"sim.duration_s={duration_s:g} at sim.dt_s={dt_s:g} is {n:,} steps: about {need / 2**30:.1f} GiB of time "
            f"series in memory, more than {MEMORY_SHARE:.0%} of the {have / 2**30:.1f} GiB available "
            "(shorten the run or raise sim.dt_s)"
        )


MAX_ABS = 1e15  # any float config value beyond this is refused (1e308 squared is inf)
_GROUP_SCHEMAS = {
    "aircraft": schemas.AircraftConfig,
    "controller": schemas.ControllerConfig,
    "disturbance": schemas.DisturbanceConfig,
    "interpolation": schemas.InterpolationConfig,
    "command": schemas.CommandConfig,
    "faults": schemas.FaultConfig,
    "sensors": schemas.SensorConfig,
    "sim": schemas.SimConfig,
    "store": schemas.StoreConfig,
}
_ALIAS_RE = re.compile(r"^(\+\+|\+|~)?([A-Za-z_][A-Za-z0-9_]*)(=.*)?$", re.DOTALL)


class ConfigError(ValueError):
    """Bad user input: the message is one line, fit for the terminal."""


def register_schemas() -> None:
    """Store the dataclass schemas of icelab/config.py.

    They live in a ``schema`` group of their own, and each option in conf/<group>/ starts from its
    schema (``defaults: [/schema/<group>@_here_]``). Keeping the schemas out of the option groups keeps them
    out of ``glob(*)`` sweeps and of the option lists in error messages. Done once, by hydra_context.
    """
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    cs.store(group="schema", name="config", node=schemas.Config)
    for group, node in _GROUP_SCHEMAS.items():
        cs.store(group="schema", name=group, node=node)
    _REGISTERED.append(True)


_REGISTERED: list[bool] = []


def override_groups() -> list[str]:
    """The config groups an override can pick an option of (controller=adp): conf/'s folders but experiment."""
    return sorted(p.name for p in conf_dir().iterdir() if p.is_dir() and p.name != "experiment")


def conf_dir() -> Path:
    """The config tree in use (see the module docstring for the search order)."""
    env = os.environ.get("ICELAB_CONF_DIR")
    if env:
        path = Path(env).expanduser().resolve()
        if not (path / f"{CONFIG_NAME}.yaml").is_file():
            raise ConfigError(f"ICELAB_CONF_DIR={env}: no {CONFIG_NAME}.yaml there")
        return path
    pkg = Path(__file__).resolve().parents[1]
    for candidate in (pkg.parent / "conf", pkg / "conf_pkg"):
        if (candidate / f"{CONFIG_NAME}.yaml").is_file() and (candidate / "experiment").is_dir():
            return candidate
    raise ConfigError(f"no icelab config tree found (looked in {pkg.parent / 'conf'} and {pkg / 'conf_pkg'})")


_ACTIVE: list[bool] = []


@contextmanager
def hydra_context():
    """Initialise Hydra on conf_dir() for the duration of the block; compose calls inside reuse it."""
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    if not _REGISTERED:
        register_schemas()
    path = conf_dir()
    if GlobalHydra.instance().is_initialized():
        GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(path), version_base=None, job_name="icelab"):
        _ACTIVE.append(True)
        try:
            yield GlobalHydra.instance().config_loader()
        finally:
            _ACTIVE.pop()


def group_options(group: str) -> list[str]:
    """Options of a config group as listed in conf/ (without the base_* schemas)."""
    path = conf_dir() / group
    return sorted(p.stem for p in path.glob("*.yaml")) if path.is_dir() else []


def experiments() -> list[str]:
    return group_options("experiment")


def expand_aliases(overrides: Sequence[str]) -> list[str]:
    """Rewrite short top-level names (``delta_bar=17.8``) to their full keys."""
    out = []
    for ov in overrides:
        m = _ALIAS_RE.match(ov)
        if m and m.group(2) in ALIASES:
            ov = (m.group(1) or "") + ALIASES[m.group(2)] + (m.group(3) or "")
        out.append(ov)
    return out


def one_line(exc: BaseException) -> str:
    """The first informative line of an exception and of its cause."""
    parts = []
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen and len(parts) < 2:
        seen.add(id(e))
        text = str(e).strip().splitlines()
        first = next((line.strip() for line in text if line.strip()), "")
        if first and first != "None" and all(first not in p for p in parts):
            parts.append(first)
        e = e.__cause__ or e.__context__
    return ": ".join(parts)


def _failed_override(parsed: Sequence[Override], full_key: Any) -> Override | None:
    """The parsed override an OmegaConf error's ``full_key`` belongs to (the key, a part of it, or inside it)."""
    key = str(full_key or "")
    for o in reversed(parsed):
        k = o.key_or_group
        if key == k or key.startswith((k + ".", k + "[")) or k.startswith(key + "."):
            return o
    return None


def _translate(exc: Exception, parsed: Sequence[Override]) -> ConfigError:
    """One line for a failed compose, chosen by the exception's type (Hydra 1.3, OmegaConf 2.3)."""
    from hydra.core.override_parser.types import OverrideType
    from hydra.errors import ConfigCompositionException, MissingConfigException, OverrideParseException
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError, OmegaConfBaseException

    if isinstance(exc, MissingConfigException) and "/" in (exc.missing_cfg_file or ""):
        group, option = exc.missing_cfg_file.rsplit("/", 1)
        avail = ", ".join(group_options(group)) or "none"
        if group == "experiment":
            return ConfigError(f"unknown experiment {option!r} (available: {avail})")
        return ConfigError(f"unknown option {group}={option} (available: {avail})")
    if isinstance(exc, OverrideParseException):
        return ConfigError(unparsable([o.input_line for o in parsed], exc))
    cause = exc.__cause__
    if isinstance(exc, ConfigCompositionException) and isinstance(cause, OmegaConfBaseException):
        o = _failed_override(parsed, getattr(cause, "full_key", None))
        first = str(cause).strip().splitlines()[0] if str(cause).strip() else type(cause).__name__
        unknown = isinstance(cause, ConfigAttributeError | ConfigKeyError)
        if o is not None and o.type in (OverrideType.CHANGE, OverrideType.ADD) and unknown:
            hint = did_you_mean(o.key_or_group, config_keys(), groups=override_groups())
            return ConfigError(f"unknown config key {o.key_or_group!r} ({first}){hint}")
        if o is not None:
            return ConfigError(f"bad value in {o.input_line}: {first}")
    return ConfigError(one_line(exc))


def unparsable(overrides: Sequence[str], exc: BaseException) -> str:
    """One line for overrides Hydra's parser refused: the first one it cannot parse and why, in words instead
    of the parser's token names (mismatched input '<EOF>' expecting {EQUAL, ...})."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = OverridesParser.create()
    for ov in overrides:
        try:
            parser.parse_overrides([ov])
        except Exception as one:  # noqa: BLE001 - the parser's exceptions are only worded here
            return f"cannot parse the override {ov!r}: {_parse_reason(ov, one_line(one))}"
    return f"cannot parse the overrides: {one_line(exc)}"


def _parse_reason(ov: str, text: str) -> str:
    if not ov.strip():
        return "it is empty (overrides are KEY=VALUE)"
    if "=" not in ov and not ov.startswith("~"):
        return "overrides are KEY=VALUE"
    if bad := re.search(r"token recognition error at: '(.+?)'", text):
        return f"{bad.group(1)!r} cannot stand there (quote a value with special characters: key='a b')"
    if "'<EOF>'" in text:
        return "it ends where a value should follow"
    if bad := re.search(r"(?:mismatched|extraneous) input '(.+?)'", text):
        return f"{bad.group(1)!r} cannot stand there (quote a value with special characters: key='a b')"
    return "not KEY=VALUE in Hydra's override syntax (docs/cli.md)"


def _parse(overrides: Sequence[str]) -> list[Override]:
    """Hydra's own parse of the overrides; a sweep outside a multirun is refused here, by its type."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import OverrideParseException

    try:
        parsed = OverridesParser.create().parse_overrides(list(overrides))
    except OverrideParseException as exc:
        raise ConfigError(unparsable(overrides, exc)) from None
    for o in parsed:
        if o.is_sweep_override():
            raise ConfigError(f"{o.input_line} is a sweep: add -m to run it as a multirun")
        if o.is_delete():  # Hydra drops the key or group; the schema puts its default back, so it did nothing
            raise ConfigError(
                f"{o.input_line}: deleting a key or group is not supported (every key has a value; set it instead, "
                "e.g. controller=indipi, and icelab show-config lists them)"
            )
    return parsed


def compose_config(experiment: str | None, overrides: Sequence[str] = ()) -> DictConfig:
    """Compose conf/ with an experiment preset and overrides; validate it. Raises ConfigError."""
    from hydra import compose
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    if experiment is not None and experiment not in experiments():
        raise ConfigError(f"unknown experiment {experiment!r} (available: {', '.join(experiments())})")
    refuse_unprintable(overrides)
    refuse_hydra_keys(overrides)
    full = ([f"experiment={experiment}"] if experiment else []) + expand_aliases(overrides)
    parsed = _parse(full)
    try:
        if _ACTIVE:
            cfg = compose(config_name=CONFIG_NAME, overrides=full)
        else:
            with hydra_context():
                cfg = compose(config_name=CONFIG_NAME, overrides=full)
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        raise _translate(exc, parsed) from None
    try:
        OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)
    except OmegaConfBaseException as exc:  # ${...} that does not resolve (a missing key, an unset variable)
        key = getattr(exc, "full_key", "") or ""
        raise ConfigError(f"cannot resolve {key + ': ' if key else ''}{one_line(exc)}") from None
    validate(cfg)
    return cfg


def check_numbers(node: Any, where: str = "") -> None:
    """Every number in a plain config is finite and at most MAX_ABS in magnitude. Raises ConfigError."""
    if isinstance(node, dict):
        for key, value in node.items():
            check_numbers(value, f"{where}.{key}" if where else str(key))
    elif isinstance(node, list | tuple):
        for i, value in enumerate(node):
            check_numbers(value, f"{where}[{i}]")
    elif isinstance(node, float) and not (math.isfinite(node) and abs(node) <= MAX_ABS):
        raise ConfigError(f"{where} must be a finite number of magnitude at most {MAX_ABS:g} (got {node})")


def refuse_unprintable(overrides: Sequence[str]) -> None:
    """An override holds printable UTF-8 text only: a control character (C0, DEL, C1) or a byte that is not
    UTF-8 would reach the store's files and every terminal that lists them. Raises ConfigError."""
    for ov in overrides:
        problem = text_problem(ov)
        if problem:
            raise ConfigError(f"override {escape_controls(ov)}: {problem}; overrides are printable text")


def refuse_hydra_keys(overrides: Sequence[str]) -> None:
    """Hydra's own settings (hydra.run.dir, hydra.sweep.dir, ...) do nothing in icelab: say so instead of
    ignoring them."""
    for ov in overrides:
        key = re.split(r"[=@]", ov.lstrip("+~"), maxsplit=1)[0]
        if key == "hydra" or key.startswith(("hydra.", "hydra/")):
            raise ConfigError(
                f"{ov}: icelab does not use Hydra's output directories or settings; "
                "runs go to --out DIR (default runs/), reports to --reports / --out"
            )


_KEYS: dict[str, list[str]] = {}


def config_keys() -> list[str]:
    """Every dotted key of the base config, and the short names (for 'did you mean')."""
    path = str(conf_dir())
    if path not in _KEYS:
        try:
            _KEYS[path] = [*flatten(to_plain(compose_config(None))), *ALIASES]
        except ConfigError:
            _KEYS[path] = list(ALIASES)
    return _KEYS[path]


def to_plain(cfg: DictConfig | dict[str, Any]) -> dict[str, Any]:
    """A resolved plain dict (what tasks take)."""
    if isinstance(cfg, dict):
        return cfg
    from omegaconf import OmegaConf

    return OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)  # type: ignore[return-value]


def _get(cfg: dict[str, Any], dotted: str) -> Any:
    node: Any = cfg
    for part in dotted.split("."):
        node = node[part]
    return node


def validate(cfg: DictConfig | dict[str, Any], schema: bool = True) -> None:
    """Numeric ranges and choices the schemas cannot express; the aero file. Raises ConfigError.

    ``schema=False`` skips the schema check, for a structured DictConfig changed only by OmegaConf (Composer)."""
    plain = to_plain(cfg)
    try:  # keys added with '+' and their types are checked against the schema here
        if schema:
            to_config(plain)
    except Exception as exc:
        from omegaconf.errors import ConfigAttributeError, ConfigKeyError

        unknown = isinstance(exc, ConfigKeyError | ConfigAttributeError) and isinstance(exc.key, str)
        if not unknown:
            raise ConfigError(one_line(exc)) from None
        key = str(getattr(exc, "full_key", "") or exc.key)
        hint = did_you_mean(key, config_keys(), groups=override_groups())
        raise ConfigError(f"unknown config key {key!r} (added with +, but the schema has no such key){hint}") from None
    check_numbers(plain)
    for key in POSITIVE:
        value = _get(plain, key)
        if not (math.isfinite(value) and value > 0):
            raise ConfigError(f"{key} must be > 0 (got {value})")
    for key, n in LENGTHS.items():
        value = _get(plain, key)
        if len(value) != n:
            raise ConfigError(f"{key} needs {n} values (got {len(value)}: {value})")
    if any(ph not in choices.DISTURBANCE_PHASES for ph in plain["disturbance"]["phase"]):
        raise ConfigError(f"disturbance.phase entries must be sin or cos (got {plain['disturbance']['phase']})")
    if plain["sim"]["dt_s"] < MIN_DT_S or plain["sim"]["duration_s"] / plain["sim"]["dt_s"] > MAX_STEPS:
        raise ConfigError(
            f"sim.dt_s={plain['sim']['dt_s']} with sim.duration_s={plain['sim']['duration_s']}: at least "
            f"{MIN_DT_S:g} s and at most {MAX_STEPS:,} steps"
        )
    nonneg = ("controller.adp.delta_bar", "sim.seed")
    for key in nonneg:
        value = _get(plain, key)
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(f"{key} must be >= 0 (got {value})")
    if plain["sim"]["dt_s"] > plain["sim"]["duration_s"]:
        raise ConfigError(f"sim.dt_s ({plain['sim']['dt_s']}) is longer than sim.duration_s")
    for key, allowed in choice_lists().items():
        value = _get(plain, key)
        if value not in allowed:
            raise ConfigError(f"{key}={value!r} is not one of {', '.join(allowed)}")
    check_scenario(plain)
    check_store(plain.get("store") or {})
    source = plain["aircraft"]["aero_db"]
    if source != "surrogate" and not Path(source).expanduser().is_file():
        what = "is a directory, not an .npz file" if Path(source).expanduser().is_dir() else "no such file"
        raise ConfigError(f"aircraft.aero_db: {source}: {what}")


def check_store(store: dict[str, Any]) -> None:
    """The store section (icelab.store.holdings): rows kept and column groups; its precision is a choice list."""
    from icelab.schema import TS_GROUPS

    every = store.get("every_steps", 1)
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ConfigError(f"store.every_steps must be an integer >= 1 (got {every!r})")
    cols = store.get("columns", ["all"])
    bad = [c for c in cols if c != "all" and c not in TS_GROUPS] if isinstance(cols, list) else [cols]
    if bad or not cols:
        raise ConfigError(f"store.columns: {bad or '[]'} not among: all, {', '.join(TS_GROUPS)}")


def check_scenario(plain: dict[str, Any]) -> None:
    """The fault, the sensors and an imported aircraft's effectors, by the checks the run makes (icelab.scenario:
    resolve_fault, check_sensors; icelab.aircraft.jsbsim.fcs.check_imported),
    so a bad value is refused before anything is stored; and a fault that would engage after the run's end."""
    from icelab.aircraft.uncertainty import check as check_plant_uncertainty
    from icelab.scenario.checks import check_sensors, resolve_fault

    dt_s, duration_s = plain["sim"]["dt_s"], plain["sim"]["duration_s"]
    try:
        fault = resolve_fault(plain["faults"], dt_s, int(round(duration_s / dt_s)))
        check_sensors(plain["sensors"])
        check_plant_uncertainty(plain["plant_uncertainty"])
        if plain["aircraft"].get("jsbsim"):  # an imported JSBSim aircraft: its effectors, no ICE-only option
            from icelab.aircraft.jsbsim.fcs import check_imported

            check_imported(plain)
    except ValueError as exc:
        raise ConfigError(one_line(exc)) from None
    if fault is not None and plain["faults"]["t_s"] >= duration_s:
        raise ConfigError(
            f"faults.t_s={plain['faults']['t_s']} is not before the run's end (sim.duration_s={duration_s}): "
            "the fault would never engage"
        )


def choice_lists() -> dict[str, tuple[str, ...]]:
    """Every choice-valued key and its allowed values: icelab.choices and the two registries."""
    from icelab.control.registry import ALLOCATORS, CONTROLLERS

    return {
        "controller.name": tuple(CONTROLLERS),
        **choices.BY_KEY,
        "controller.indipi.allocator": tuple(sorted(ALLOCATORS)),
        "faults.effector": EFFECTORS,  # the effector registry, icelab.schema
    }


_AERO_OK: set[str] = set()


def check_aero(cfg: DictConfig | dict[str, Any]) -> None:
    """Load the config's aero tables (once per source) so a corrupt file fails before any run starts."""
    source = to_plain(cfg)["aircraft"]["aero_db"]
    if source in _AERO_OK:
        return
    from icelab.aero import AeroFileError, load_tables

    try:
        load_tables(source)
    except AeroFileError as exc:
        raise ConfigError(f"aircraft.aero_db: {str(exc).splitlines()[0]}") from None
    _AERO_OK.add(source)


class Composer:
    """Compose many configs quickly: Hydra once per (experiment, group choices), value overrides applied after.

    A plain ``key=value`` override is parsed by Hydra's own override parser and set with OmegaConf, which is what
    Hydra does after the defaults list, so the result (and its config hash) equals compose_config's
    (tests/test_compose_cache.py). A value is set on the composed base, read back as OmegaConf converted and
    checked it, and the old value put back; the job's config is a copy of the base's plain dict with those values
    (no copy of the DictConfig per job: that was most of a job's time). An override of a whole node or a list
    item is merged into a copy of the base. Anything else (``+key``, ``~key``, a sweep) goes through
    compose_config. Use inside ``hydra_context()``. Returns validated plain dicts.
    """

    def __init__(self, cache: Any = None) -> None:
        """cache: where composed configs are kept across processes (a composition.cache.BatchCache; ``save``)."""
        from hydra.core.override_parser.overrides_parser import OverridesParser

        self._parser = OverridesParser.create()
        self._bases: dict[tuple[str | None, tuple[str, ...]], tuple[DictConfig, dict[str, Any]]] = {}  # and its plain
        self._cache = cache

    def save(self) -> None:
        """Write the batch cache (the configs used since it was loaded)."""
        if self._cache is not None:
            self._cache.save()

    def __call__(self, experiment: str | None, overrides: Sequence[str] = ()) -> dict[str, Any]:
        hit = self._cache.get(experiment, overrides) if self._cache is not None else None
        if hit is not None:
            validate(hit)  # what a composed config passes last; the aero file may have gone
            return hit
        plain = self._compose(experiment, overrides)
        if self._cache is not None:
            self._cache.put(experiment, overrides, plain)
        return plain

    def _compose(self, experiment: str | None, overrides: Sequence[str]) -> dict[str, Any]:
        from hydra.errors import HydraException

        refuse_unprintable(overrides)
        try:
            parsed = self._parser.parse_overrides(expand_aliases(overrides))
        except HydraException as exc:
            raise ConfigError(unparsable(expand_aliases(overrides), exc)) from None
        simple = all(not o.is_sweep_override() and o.type.name == "CHANGE" and o.package is None for o in parsed)
        if not simple or any("${" in str(o.value()) for o in parsed):  # interpolations: compose_config checks them
            return to_plain(compose_config(experiment, overrides))
        groups = tuple(o.input_line for o in parsed if "." not in o.key_or_group)
        values = [o for o in parsed if "." in o.key_or_group]
        key = (experiment, groups)
        if key not in self._bases:
            base = compose_config(experiment, list(groups))
            self._bases[key] = (base, to_plain(base))
        base, base_plain = self._bases[key]
        try:
            changes = [(o.key_or_group, _converted(base, o.key_or_group, o.value())) for o in values]
        except _WholeNode:
            return self._merged(experiment, overrides, base, values)
        except Exception:  # an unknown key or a bad type: compose_config raises Hydra's message, translated
            self._bases.pop(key, None)  # composed again next time, whatever a failed update left in it
            return to_plain(compose_config(experiment, overrides))
        plain = plain_copy(base_plain)
        for dotted, value in changes:
            _set_dotted(plain, dotted, value)
        validate(plain, schema=False)  # the base passed it; OmegaConf checked each value against the schema
        return plain

    @staticmethod
    def _merged(experiment: str | None, overrides: Sequence[str], base: Any, values: list) -> dict[str, Any]:
        """The overrides merged by OmegaConf into a copy of the base (an override of a whole node)."""
        import copy

        from omegaconf import OmegaConf

        cfg = copy.deepcopy(base)
        try:
            for o in values:
                OmegaConf.update(cfg, o.key_or_group, o.value(), merge=True)
        except Exception:
            return to_plain(compose_config(experiment, overrides))
        plain = to_plain(cfg)
        validate(plain, schema=False)
        return plain


class _WholeNode(Exception):
    """An override of a config node or a list item: merged by OmegaConf, not set as a value."""


_ABSENT = object()


def _converted(base: Any, dotted: str, value: Any) -> Any:
    """value as OmegaConf stores it at ``dotted`` in the structured base (its conversion and checks against the
    schema), as plain data: set on the base, read back, and the old value put back (no copy of the base)."""
    from omegaconf import DictConfig, OmegaConf

    if any(part.isdigit() or "[" in part for part in dotted.split(".")):
        raise _WholeNode(dotted)
    old = OmegaConf.select(base, dotted, default=_ABSENT)
    if old is _ABSENT:
        raise KeyError(dotted)  # unknown: compose_config words the error
    if isinstance(old, DictConfig) or isinstance(value, dict):
        raise _WholeNode(dotted)
    old_plain = OmegaConf.to_container(old) if OmegaConf.is_config(old) else old
    OmegaConf.update(base, dotted, value, merge=True)
    try:
        new = OmegaConf.select(base, dotted)
        return OmegaConf.to_container(new, resolve=True) if OmegaConf.is_config(new) else new
    finally:
        OmegaConf.update(base, dotted, old_plain, merge=False)


def _set_dotted(plain: dict[str, Any], dotted: str, value: Any) -> None:
    *parents, leaf = dotted.split(".")
    node = plain
    for part in parents:
        node = node[part]
    node[leaf] = value
