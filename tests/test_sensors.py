"""Sensors (icelab.scenario.sensors). Sources of truth: the analytic step and ramp responses of a second-order
low-pass, the noise density's sampled variance, and the pinv law delta = delta_0 + B^+ d_nu."""

from __future__ import annotations

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab import schema
from icelab.control.base import Measurement, Reference
from icelab.scenario import sensors as S
from icelab.sim.loop import setup_run, simulate

DT = 0.01
QUIET = {"kind": "imu", "gyro_noise_dps_rthz": 0.0, "gyro_bias_dps": 0.0, "delay_steps": 0}


def _meas(q_rps: float, pos0: float = 0.0, qdot: float = 0.0) -> Measurement:
    x = np.zeros(schema.N_STATE)
    x[0], x[7] = 1000.0, q_rps
    x[schema.ACT_POS] = pos0
    xd = np.zeros(schema.N_STATE)
    xd[7] = qdot
    return Measurement(x=x, xdot=xd, thrust_lbf=0.0)


def test_filter_is_the_exact_second_order_step_response():
    """Unit step from rest: y = 1 - e^(-zeta w t) (cos wd t + zeta/sqrt(1-zeta^2) sin wd t) at the grid (1e-12)."""
    w, z = 50.0, 0.55
    Phi, gam = S.second_order_zoh(w, z, DT)
    s, ys = np.zeros(2), []
    for _ in range(40):
        s = Phi @ s + gam * 1.0
        ys.append(s[0])
    t = DT * np.arange(1, 41)
    wd = w * np.sqrt(1 - z * z)
    want = 1 - np.exp(-z * w * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))
    np.testing.assert_allclose(ys, want, atol=1e-12)


def test_filtered_angular_acceleration_of_a_ramp_is_its_slope():
    """q = a t (rad/s): after the transient (2 s, e^(-55)) the backward difference of the filtered q is a (1e-9)."""
    model = S.make_sensors(QUIET, 200, DT, seed=0)
    st, a = S.sensors_reset(model), 0.3
    for k in range(200):
        seen, st = S.measure(model, st, k, _meas(a * k * DT))
    assert seen.xdot[7] == pytest.approx(a, abs=1e-9)
    assert seen.x[7] == a * 199 * DT  # the rate feedback itself is not filtered


def test_delay_and_synchronised_positions():
    """delay 3: the controller sees the sample of step k - 3; delta_sync is the filtered position (None without
    sync), which lags a position step exactly like the filtered rate lags a rate step."""
    model = S.make_sensors({**QUIET, "delay_steps": 3}, 20, DT, seed=0)
    st = S.sensors_reset(model)
    seen_q = []
    for k in range(10):
        seen, st = S.measure(model, st, k, _meas(float(k), pos0=float(k >= 5), qdot=float(k)))
        seen_q.append(seen.x[7])
    assert seen_q == [0, 0, 0, 0, 1, 2, 3, 4, 5, 6]
    model = S.make_sensors({**QUIET}, 20, DT, seed=0)
    st, ys = S.sensors_reset(model), []
    for k in range(8):
        seen, st = S.measure(model, st, k, _meas(float(k >= 3), pos0=float(k >= 3)))
        ys.append((st.filt[0][1], seen.delta_sync_deg[0]))  # filt columns: p, q, r, then the positions
    np.testing.assert_allclose([y[0] for y in ys], [y[1] for y in ys], rtol=0, atol=0)
    assert 0 < ys[3][1] < 1
    unsynced = S.make_sensors({**QUIET, "sync_actuators": False}, 2, DT, 0)
    seen, _ = S.measure(unsynced, S.sensors_reset(unsynced), 0, _meas(0.0))
    assert seen.delta_sync_deg is None


def test_noise_statistics_and_reproducibility():
    """sigma = density / sqrt(dt) (0.004 deg/s/sqrt(Hz) at 100 Hz -> 0.04 deg/s) within 5 % over 20000 samples;
    the same seed gives the same noise, another seed other noise."""
    cfg = {"kind": "imu", "gyro_noise_dps_rthz": 0.004, "gyro_bias_dps": 1.0, "airdata_noise_deg": 0.1}
    a = S.make_sensors(cfg, 20000, DT, seed=7)
    np.testing.assert_array_equal(a.noise, S.make_sensors(cfg, 20000, DT, seed=7).noise)
    assert not np.array_equal(a.noise, S.make_sensors(cfg, 20000, DT, seed=8).noise)
    q = np.degrees(a.noise[:, 7])
    assert np.std(q) == pytest.approx(0.04, rel=0.05)
    assert np.std(np.degrees(a.noise[:, 1])) == pytest.approx(0.1, rel=0.05)
    assert np.all(a.noise[:, 9:] == 0.0)  # positions are not corrupted


def test_indipi_takes_its_increment_from_the_synchronised_positions():
    """pinv: delta = delta_0 + B^+ d_nu, so moving delta_0 by e moves the (unclipped) command by exactly e."""
    s = setup_run(make_cfg("indipi", 0.1))
    x = s.x0
    ref = Reference(np.array([0.0, x[1], 0.0]), np.zeros(3))
    base = Measurement(x=x, xdot=np.zeros(schema.N_STATE), thrust_lbf=0.0)
    shift = np.full(schema.N_EFF, 0.01)
    u0, _, _ = s.ctrl.step(s.ctrl.reset(), 0.0, base, ref)
    u1, _, _ = s.ctrl.step(s.ctrl.reset(), 0.0, base._replace(delta_sync_deg=x[schema.ACT_POS] + shift), ref)
    np.testing.assert_allclose(u1 - u0, shift, atol=1e-12)


def test_ideal_sensors_and_no_fault_never_enter_the_hooks(monkeypatch):
    """The default run's path is today's: no sensor model, no fault, the hooks are never called."""
    import icelab.scenario.faults as F

    def boom(*a, **k):
        raise AssertionError("hook called")

    monkeypatch.setattr(S, "measure", boom)
    monkeypatch.setattr(F, "engage", boom)
    cfg = make_cfg("indipi", 0.2, **{"sim.engine": "reference"})
    assert setup_run(cfg).sensors is None and setup_run(cfg).fault is None
    assert simulate(cfg).status == "completed"


def test_imu_run_is_reproducible_from_its_seed():
    over = {"sensors.kind": "imu", "sensors.gyro_noise_dps_rthz": 0.004, "sensors.delay_steps": 1}
    a = simulate(make_cfg("indipi", 0.5, **over))
    b = simulate(make_cfg("indipi", 0.5, **over))
    c = simulate(make_cfg("indipi", 0.5, **over, **{"sim.seed": 1}))
    np.testing.assert_array_equal(a.data["q_dps"], b.data["q_dps"])
    assert not np.array_equal(a.data["q_dps"], c.data["q_dps"])
    assert a.metrics["sensors_kind"] == "imu" and a.metrics["engine_used"] == "fast"
