"""Actuators: unit DC gain, step response of a*b/((s+a)(s+b)), position and rate limits."""

import numpy as np

from icelab import schema
from icelab.aircraft.actuators import ActuatorArrays, actuator_derivative
from icelab.aircraft.params import Actuators

ACT = ActuatorArrays.from_params(Actuators())


def _simulate(cmd, t_end=1.0, dt=1e-4, act=ACT):
    pos, rate = np.zeros(schema.N_EFF), np.zeros(schema.N_EFF)
    peak_rate = np.zeros(schema.N_EFF)
    for _ in range(int(t_end / dt)):
        pd, rd = actuator_derivative(pos, rate, cmd, act)
        pos, rate = pos + dt * pd, rate + dt * rd
        peak_rate = np.maximum(peak_rate, np.abs(pd))
    return pos, peak_rate


def test_small_step_matches_second_order_response():
    cmd = np.full(schema.N_EFF, 0.5)  # small: no rate limit
    t = 0.05
    pos, _ = _simulate(cmd, t_end=t, dt=1e-5)
    a, b = ACT.a, ACT.b
    analytic = 0.5 * (1 - (b * np.exp(-a * t) - a * np.exp(-b * t)) / (b - a))
    np.testing.assert_allclose(pos, analytic, rtol=2e-3)


def test_unit_dc_gain_and_position_limits():
    cmd = np.full(schema.N_EFF, 100.0)
    pos, peak = _simulate(cmd, t_end=3.0, dt=1e-4)
    np.testing.assert_allclose(pos, ACT.hi, atol=1e-6)
    assert np.all(peak <= ACT.rate + 1e-9)
    np.testing.assert_allclose(peak, ACT.rate, rtol=1e-6)  # a 100 deg step saturates every rate


def test_paper_printed_gain_settles_at_a_quarter():
    gain = tuple(1800.0 if le else 1000.0 for le in schema.LEADING_EDGE)
    act = ActuatorArrays.from_params(Actuators(gain=gain))
    pos, _ = _simulate(np.full(schema.N_EFF, 1.0), t_end=2.0, dt=1e-4, act=act)
    fast = ~np.array(schema.LEADING_EDGE)
    np.testing.assert_allclose(pos[fast], 0.25, rtol=1e-4)
    np.testing.assert_allclose(pos[~fast], 1.0, rtol=1e-4)
