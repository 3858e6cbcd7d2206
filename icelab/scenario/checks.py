"""The value checks of the fault and sensor groups (icelab.scenario.faults, sensors), apart from their compiled
laws: composing a config calls them (icelab.composition.compose.check_scenario) without importing numba."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from icelab import choices, schema
from icelab.cfgutil import coerce
from icelab.config import FaultConfig, SensorConfig

FAULT_KINDS, SENSOR_KINDS = choices.FAULT_KINDS, choices.SENSOR_KINDS


class Fault(NamedTuple):
    """A resolved fault: kind, effector index, first faulty step, and its parameters."""

    kind: str
    index: int
    k_start: int
    position_deg: float | None
    factor: float
    controller_knows: bool


def resolve_fault(fault_cfg: Any, dt_s: float, n_steps: int) -> Fault | None:
    """The Fault of a `faults` config (None for kind none); a bad value raises a one-line ValueError."""
    cfg = coerce(FaultConfig, fault_cfg)
    if cfg.kind not in FAULT_KINDS:
        raise ValueError(f"faults.kind must be one of {FAULT_KINDS}, not {cfg.kind!r}")
    if cfg.kind == "none":
        return None
    if cfg.effector not in schema.EFFECTORS:
        raise ValueError(f"faults.effector must be one of {', '.join(schema.EFFECTORS)}, not {cfg.effector!r}")
    i = schema.EFFECTORS.index(cfg.effector)
    if not (np.isfinite(cfg.t_s) and cfg.t_s >= 0.0):
        raise ValueError(f"faults.t_s must be >= 0 (got {cfg.t_s})")
    if cfg.kind == "loe" and not (0.0 <= cfg.factor <= 1.0):
        raise ValueError(f"faults.factor must be in [0, 1] (got {cfg.factor})")
    pos = cfg.position_deg
    if cfg.kind == "stuck" and pos is not None:
        lo, hi = schema.EFFECTOR_MIN_DEG[i], schema.EFFECTOR_MAX_DEG[i]
        if not (lo <= pos <= hi):
            raise ValueError(f"faults.position_deg {pos} is outside {cfg.effector}'s limits [{lo:g}, {hi:g}]")
    k_start = min(int(np.ceil(cfg.t_s / dt_s - 1e-9)), n_steps)
    factor = {"stuck": 1.0, "loe": float(cfg.factor), "floating": 0.0}[cfg.kind]
    return Fault(cfg.kind, i, k_start, pos, factor, bool(cfg.controller_knows))


NONNEGATIVE = ("gyro_noise_dps_rthz", "gyro_bias_dps", "attitude_noise_deg", "airdata_noise_deg",
               "airspeed_noise_fps", "delay_steps")  # fmt: skip
POSITIVE = ("accel_filter_omega_rps", "accel_filter_zeta")


def check_sensors(sensor_cfg: Any) -> SensorConfig:
    """The SensorConfig of a `sensors` config, its values checked (by make_sensors, and when a config is
    composed); a bad value raises a one-line ValueError naming its key. Ideal sensors use none of them."""
    cfg = coerce(SensorConfig, sensor_cfg)
    if cfg.kind not in SENSOR_KINDS:
        raise ValueError(f"sensors.kind must be one of {SENSOR_KINDS}, not {cfg.kind!r}")
    if cfg.kind == "ideal":
        return cfg
    for key, ok in [(k, lambda v: v >= 0) for k in NONNEGATIVE] + [(k, lambda v: v > 0) for k in POSITIVE]:
        value = getattr(cfg, key)
        if not (np.isfinite(value) and ok(value)):
            raise ValueError(f"sensors.{key} must be {'>= 0' if key in NONNEGATIVE else '> 0'} (got {value})")
    return cfg
