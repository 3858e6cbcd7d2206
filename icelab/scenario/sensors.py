"""What the controllers measure (`sensors.kind`): ideal (the true state and its exact derivative, the paper's)
or imu: the models below, applied in this order at every step k (docs/interpretation.md, Scenarios).

1. Sample: p, q, r + a constant bias b (N(0, gyro_bias_dps) per axis, drawn once) + white noise of sigma
   gyro_noise_dps_rthz / sqrt(dt) (a noise density sampled every dt); mu + N(0, attitude_noise_deg);
   alpha, beta + N(0, airdata_noise_deg); V + N(0, airspeed_noise_fps). Actuator positions, chi_dot and
   gamma_dot are exact. Every random number comes from numpy's Generator seeded with (sim.seed, SENSOR_STREAM,
   channel), one stream per channel drawn once for the whole run: a run is reproducible from its seed, and the
   first T seconds of a longer run see the noise of a run of T seconds (horizons are windows of one run).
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
from icelab.aero.kernels import njit
from icelab.control.base import Measurement
from icelab.scenario.checks import check_sensors
from icelab.units import DEG

KINDS = choices.SENSOR_KINDS
RATE0, POS0 = schema.IDX["p_rps"], schema.ACT_POS.start
SENSOR_STREAM = 0x5E45  # the second word of the sensor noise seed (the command noise uses the seed alone)
I_RATES = slice(schema.IDX["p_rps"], schema.IDX["p_rps"] + 3)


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
    """The sensors' memory: the last delay_steps + 1 samples (ring buffers of x and xdot, slot k mod (D + 1)),
    the filter state [y; y_dot] of p, q, r and the 11 positions (2, 3 + 11), and whether it has started."""

    hist_x: np.ndarray
    hist_xdot: np.ndarray
    filt: np.ndarray
    started: np.ndarray  # (1,): 0 before the first sample


def make_sensors(sensor_cfg: Any, n_steps: int, dt_s: float, seed: int) -> SensorModel | None:
    """The SensorModel of a `sensors` config, or None for ideal (the loop then passes the truth through)."""
    cfg = check_sensors(sensor_cfg)
    if cfg.kind == "ideal":
        return None

    def rng(channel: int) -> np.random.Generator:  # one stream per channel: a longer run extends each
        return np.random.default_rng((int(seed), SENSOR_STREAM, channel))

    bias = rng(0).normal(0.0, cfg.gyro_bias_dps, size=3) * DEG
    noise = np.zeros((n_steps, schema.N_RIGID))
    noise[:, I_RATES] = bias + rng(1).normal(0.0, cfg.gyro_noise_dps_rthz / np.sqrt(dt_s), size=(n_steps, 3)) * DEG
    sig = {"alpha_rad": cfg.airdata_noise_deg * DEG, "beta_rad": cfg.airdata_noise_deg * DEG,
           "mu_rad": cfg.attitude_noise_deg * DEG, "V_fps": cfg.airspeed_noise_fps}  # fmt: skip
    for channel, (name, s) in enumerate(sig.items(), start=2):
        noise[:, schema.IDX[name]] = rng(channel).normal(0.0, s, size=n_steps)
    Phi, gam = second_order_zoh(cfg.accel_filter_omega_rps, cfg.accel_filter_zeta, dt_s)
    return SensorModel(noise, int(cfg.delay_steps), Phi, gam, bool(cfg.sync_actuators), float(dt_s))


def sensors_reset(model: SensorModel) -> SensorState:
    d = model.delay_steps + 1
    z = np.zeros
    return SensorState(z((d, schema.N_STATE)), z((d, schema.N_STATE)), z((2, 3 + schema.N_EFF)), z(1))


@njit(cache=True)
def sensor_step(noise_k, delay_steps, Phi, gam, dt_s, k, x, xdot, hist_x, hist_xdot, filt, started, x_seen, xdot_seen):
    """What the controller sees at step k (module doc, steps 1-3), in place: x_seen, xdot_seen (N_STATE,) and
    the filtered positions (the sync_actuators delta_0) as the return value's view of filt[0, 3:]; updates the
    ring buffers, filt and started. noise_k: this step's noise on the rigid states."""
    d = delay_steps + 1
    slot = k % d
    for i in range(x.shape[0]):
        hist_x[slot, i] = x[i] + noise_k[i] if i < noise_k.shape[0] else x[i]
        hist_xdot[slot, i] = xdot[i]
    seen = max(k - delay_steps, 0) % d
    for i in range(x.shape[0]):
        x_seen[i] = hist_x[seen, i]
        xdot_seen[i] = hist_xdot[seen, i]
    m = filt.shape[1]
    for j in range(m):
        u = x_seen[RATE0 + j] if j < 3 else x_seen[POS0 + j - 3]
        y0, y1 = filt[0, j], filt[1, j]
        if started[0] == 0.0:  # the filter starts at rest at the first sample
            n0, n1 = u, 0.0
        else:
            n0 = Phi[0, 0] * y0 + Phi[0, 1] * y1 + gam[0] * u
            n1 = Phi[1, 0] * y0 + Phi[1, 1] * y1 + gam[1] * u
        if j < 3:  # the angular acceleration seen: the backward difference of the filtered rate
            xdot_seen[RATE0 + j] = 0.0 if started[0] == 0.0 else (n0 - y0) / dt_s
        filt[0, j], filt[1, j] = n0, n1
    started[0] = 1.0
    return filt[0, 3:]


def measure(model: SensorModel, state: SensorState, k: int, meas: Measurement) -> tuple[Measurement, SensorState]:
    """(what the controller sees at step k, the next sensor state) from the true measurement (sensor_step)."""
    st = SensorState(*(a.copy() for a in state))
    x_seen, xdot_seen = np.empty(schema.N_STATE), np.empty(schema.N_STATE)
    x = np.ascontiguousarray(meas.x, dtype=float)
    xdot = np.ascontiguousarray(meas.xdot, dtype=float)
    pos = sensor_step(model.noise[k], model.delay_steps, model.Phi, model.gam, model.dt_s, k, x, xdot, *st, x_seen,
                      xdot_seen)  # fmt: skip
    sync = pos.copy() if model.sync_actuators else None
    return Measurement(x=x_seen, xdot=xdot_seen, thrust_lbf=meas.thrust_lbf, delta_sync_deg=sync), st
