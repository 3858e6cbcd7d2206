"""Commands and disturbance (icelab.scenario). Sources of truth: the filter's DC gain (0.5/0.5 = 1), the
Simulink band-limited-noise variance power/Ts, finite differences, and the paper's formulas."""

from __future__ import annotations

import numpy as np
import pytest

from icelab.scenario.commands import band_limited_noise, build_commands, filter_response
from icelab.scenario.disturbance import disturbance_rps2, make_disturbance

DT = 0.01
T = np.arange(0, 50.0 + DT / 2, DT)


def test_filter_dc_gain_and_exact_derivative():
    """Unit step into 0.5/(5s^2+2s+0.5): y(60 s) = 1 within 1e-4; y_dot matches central differences (1e-4)."""
    t = np.arange(0, 60.0, DT)
    y, yd = filter_response([0.5], [5.0, 2.0, 0.5], np.ones_like(t), DT)
    assert abs(y[-1] - 1.0) < 1e-4
    assert y[0] == 0.0
    fd = (y[2:] - y[:-2]) / (2 * DT)
    np.testing.assert_allclose(yd[1:-1], fd, atol=1e-4)


def test_filter_rejects_feedthrough():
    with pytest.raises(ValueError):
        filter_response([1.0, 0.0], [1.0, 1.0], np.ones(3), DT)


def test_noise_variance_and_hold():
    """Samples held for Ts (10 steps) with variance power/Ts (4/0.1 = 40 deg^2) within 10 %, 5000 samples."""
    t = np.arange(0, 500.0, DT)
    w = band_limited_noise(t, power=4.0, sample_s=0.1, seed=3)
    held = w.reshape(-1, 10)
    assert np.all(held == held[:, :1])
    assert abs(np.var(held[:, 0]) / 40.0 - 1.0) < 0.1


def test_commands_reproducible_with_seed_and_formulas():
    a = build_commands({}, T, alpha_trim_rad=0.0656, seed=7)
    b = build_commands({}, T, alpha_trim_rad=0.0656, seed=7)
    c = build_commands({}, T, alpha_trim_rad=0.0656, seed=8)
    np.testing.assert_array_equal(a.x1_c, b.x1_c)
    np.testing.assert_array_equal(a.x1_c_dot, b.x1_c_dot)
    assert np.max(np.abs(a.x1_c[:, 1] - c.x1_c[:, 1])) > 1e-3
    deg = np.pi / 180
    np.testing.assert_allclose(a.x1_c[:, 0], 6 * deg * np.sin(0.5 * T), atol=1e-15)
    np.testing.assert_allclose(a.x1_c_dot[:, 0], 3 * deg * np.cos(0.5 * T), atol=1e-15)
    assert np.all(a.x1_c[:, 2] == 0) and np.all(a.x1_c_dot[:, 2] == 0)
    assert a.x1_c[0, 1] == 0.0656  # filter starts at rest: alpha_c(0) = trim
    # alpha_c moves modestly: filtered-noise std, analytically sqrt(P wn / (4 zeta)) = 0.11 deg for the
    # default P = 0.1 deg^2 s; one 50 s realisation (correlation time ~3 s) lies within a factor ~3 of it
    dev = (a.x1_c[:, 1] - 0.0656) / deg
    assert 0.11 / 3 < np.std(dev) < 0.11 * 3


def test_zero_commands_hold_trim():
    z = build_commands({"zero": True}, T, alpha_trim_rad=0.05, seed=0)
    assert np.all(z.x1_c[:, 1] == 0.05)
    assert np.all(z.x1_c[:, [0, 2]] == 0) and np.all(z.x1_c_dot == 0)


def test_unknown_command_key_fails():
    with pytest.raises(ValueError):
        build_commands({"zeroo": True}, T, 0.0, 0)


def test_disturbance_values():
    t = 0.3
    d = disturbance_rps2(t, {"kind": "sinusoidal"})
    np.testing.assert_allclose(d, [0.06 * np.sin(6.0), 0.04 * np.cos(6.0), 0.03 * np.sin(6.0)], rtol=1e-14)
    assert np.all(disturbance_rps2(t, {"kind": "none"}) == 0)
    f = make_disturbance({"kind": "sinusoidal"})
    np.testing.assert_array_equal(f(t), d)
    with pytest.raises(ValueError):
        disturbance_rps2(0.0, {"kind": "gusts"})
