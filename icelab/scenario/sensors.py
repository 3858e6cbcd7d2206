"""What the controllers measure (`sensors.kind`): ideal (the true state and its exact derivative, the paper's)
or imu: the models below, applied in this order at every step k (docs/interpretation.md, Scenarios).

1. Sample: p, q, r + a constant bias b (N(0, gyro_bias_dps) per axis, drawn once) + white noise of sigma
   gyro_noise_dps_rthz / sqrt(dt) (a noise density sampled every dt); mu + N(0, attitude_noise_deg);
   alpha, beta + N(0, airdata_noise_deg); V + N(0, airspeed_noise_fps). Actuator positions, chi_dot and
   gamma_dot are exact. Every random number comes from numpy's Generator seeded with (sim.seed, SENSOR_STREAM),
   drawn once for the whole run, so a run is reproducible from its seed.
2. Delay: the controller sees the sample taken `delay_steps` steps earlier (the first sample before that).
3. Filter: the measured rates go through w^2/(s^2 + 2 zeta w s + w^2), discretised exactly with the input
   held over each step (ZOH); the filter's state (y, y_dot) is updated with the current sample first. The
   angular acceleration the controllers see (xdot[6:9]) is the backward difference of the filtered rate,
   (y_k - y_(k-1)) / dt (as flight INDI implementations take it; exact for a ramp in steady state, zero at the
   first sample). The actuator positions pass through the same
   filter, and with `sync_actuators` INDIPI's delta_0 is that filtered position (Measurement.delta_sync_deg),
   so the increment compares signals of the same lag. The filter starts at rest at the first sample.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from icelab import choices, schema
from icelab.cfgutil import coerce
from icelab.config import SensorConfig
from icelab.control.base import Measurement

KINDS = choices.SENSOR_KINDS
SENSOR_STREAM = 0x5E45  # the second word of the sensor noise seed (the command noise uses the seed alone)
DEG = np.pi / 180.0
I_RATES = slice(6, 9)


def second_order_zoh(omega_rps: float, zeta: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi (2, 2), gam (2,)) of [y, y_dot]' = [[0, 1], [-w^2, -2 zeta w]] [y, y_dot] + [0, w^2] u, exact ZOH."""
    A = np.array([[0.0, 1.0], [-(omega_rps**2), -2.0 * zeta * omega_rps]])
    import scipy.linalg as sl  # here: only non-ideal sensors need it

    M = sl.expm(np.block([[A, np.array([[0.0], [omega_rps**2]])], [np.zeros((1, 3))]]) * dt_s)
    return M[:2, :2], M[:2, 2].copy()


class SensorModel(NamedTuple):
    """Precomputed noise (the whole run) and filter matrices of one run's sensors."""

    noise: np.ndarray  # (n, N_RIGID): what is added to the sampled rigid state at step k (rad, rad/s, ft/s)
    delay_steps: int
    Phi: np.ndarray
    gam: np.ndarray
    sync_actuators: bool
    dt_s: float


class SensorState(NamedTuple):
    history: tuple  # the last delay_steps + 1 samples (x, xdot), newest last
    rates: np.ndarray | None  # (2, 3): filter state [y; y_dot] of p, q, r
    pos: np.ndarray | None  # (2, 11): the same filter on the actuator positions


NONNEGATIVE = ("gyro_noise_dps_rthz", "gyro_bias_dps", "attitude_noise_deg", "airdata_noise_deg",
               "airspeed_noise_fps", "delay_steps")  # fmt: skip
POSITIVE = ("accel_filter_omega_rps", "accel_filter_zeta")


def check_sensors(sensor_cfg: Any) -> SensorConfig:
    """The SensorConfig of a `sensors` config, its values checked (by make_sensors, and when a config is
    composed); a bad value raises a one-line ValueError naming its key. Ideal sensors use none of them."""
    cfg = coerce(SensorConfig, sensor_cfg)
    if cfg.kind not in KINDS:
        raise ValueError(f"sensors.kind must be one of {KINDS}, not {cfg.kind!r}")
    if cfg.kind == "ideal":
        return cfg
    for key, ok in [(k, lambda v: v >= 0) for k in NONNEGATIVE] + [(k, lambda v: v > 0) for k in POSITIVE]:
        value = getattr(cfg, key)
        if not (np.isfinite(value) and ok(value)):
            raise ValueError(f"sensors.{key} must be {'>= 0' if key in NONNEGATIVE else '> 0'} (got {value})")
    return cfg


def make_sensors(sensor_cfg: Any, n_steps: int, dt_s: float, seed: int) -> SensorModel | None:
    """The SensorModel of a `sensors` config, or None for ideal (the loop then passes the truth through)."""
    cfg = check_sensors(sensor_cfg)
    if cfg.kind == "ideal":
        return None
    rng = np.random.default_rng((int(seed), SENSOR_STREAM))
    bias = rng.normal(0.0, cfg.gyro_bias_dps, size=3) * DEG
    noise = np.zeros((n_steps, schema.N_RIGID))
    noise[:, I_RATES] = bias + rng.normal(0.0, cfg.gyro_noise_dps_rthz / np.sqrt(dt_s), size=(n_steps, 3)) * DEG
    sig = {"alpha_rad": cfg.airdata_noise_deg * DEG, "beta_rad": cfg.airdata_noise_deg * DEG,
           "mu_rad": cfg.attitude_noise_deg * DEG, "V_fps": cfg.airspeed_noise_fps}  # fmt: skip
    for name, s in sig.items():
        noise[:, schema.IDX[name]] = rng.normal(0.0, s, size=n_steps)
    Phi, gam = second_order_zoh(cfg.accel_filter_omega_rps, cfg.accel_filter_zeta, dt_s)
    return SensorModel(noise, int(cfg.delay_steps), Phi, gam, bool(cfg.sync_actuators), float(dt_s))


def sensors_reset() -> SensorState:
    return SensorState(history=(), rates=None, pos=None)


def _filter(Phi: np.ndarray, gam: np.ndarray, state: np.ndarray | None, u: np.ndarray) -> np.ndarray:
    """One ZOH step of the filter state (2, m) with input u (m,); at rest at u on the first call."""
    if state is None:
        return np.vstack([u, np.zeros_like(u)])
    return Phi @ state + np.outer(gam, u)


def measure(model: SensorModel, state: SensorState, k: int, meas: Measurement) -> tuple[Measurement, SensorState]:
    """(what the controller sees at step k, the next sensor state) from the true measurement."""
    x = np.array(meas.x, dtype=float)
    x[: schema.N_RIGID] += model.noise[k]
    history = (*state.history, (x, meas.xdot))[-(model.delay_steps + 1) :]
    x_seen, xdot_true = history[0]
    rates = _filter(model.Phi, model.gam, state.rates, x_seen[I_RATES])
    accel = np.zeros(3) if state.rates is None else (rates[0] - state.rates[0]) / model.dt_s
    pos = _filter(model.Phi, model.gam, state.pos, x_seen[schema.ACT_POS])
    xdot = np.array(xdot_true, dtype=float)
    xdot[I_RATES] = accel
    sync = pos[0].copy() if model.sync_actuators else None
    seen = Measurement(x=x_seen, xdot=xdot, thrust_lbf=meas.thrust_lbf, delta_sync_deg=sync)
    return seen, SensorState(history=history, rates=rates, pos=pos)
