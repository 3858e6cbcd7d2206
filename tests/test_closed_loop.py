"""Short closed-loop runs on the real plant: trim hold, dynamics consistency, divergence, determinism."""

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab import schema
from icelab.config import Config
from icelab.sim.loop import simulate

CONTROLLERS = ("adp", "indipi", "proportional")


def _cfg(controller="adp", duration=2.0, **over) -> Config:
    return make_cfg(controller, duration, **over)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_trimmed_start_with_zero_commands_stays_in_trim(controller):
    r = simulate(_cfg(controller, duration=3.0, **{"command.zero": True}))
    assert r.status == "completed", r.reason
    alpha0 = r["alpha_deg"][0]
    assert np.max(np.abs(r["alpha_deg"] - alpha0)) < 0.05
    for c in ("beta_deg", "mu_deg"):
        assert np.max(np.abs(r[c])) < 0.05, c
    for c in ("p_dps", "q_dps", "r_dps"):
        assert np.max(np.abs(r[c])) < 0.1, c
    assert np.max(np.abs(r["V_fps"] - r["V_fps"][0])) < 0.5


def test_recorded_moments_reproduce_body_rate_dynamics():
    """p_dot from the recorded moments and eq. (5) matches the finite-difference derivative of p."""
    r = simulate(_cfg("adp", duration=4.0, **{"disturbance.kind": "sinusoidal"}))
    assert r.status == "completed", r.reason
    cfg = Config()
    a = cfg.aircraft
    J = np.array([[a.Ixx_slugft2, 0, a.Ixz_slugft2], [0, a.Iyy_slugft2, 0], [a.Ixz_slugft2, 0, a.Izz_slugft2]])
    w = np.radians(np.column_stack([r["p_dps"], r["q_dps"], r["r_dps"]]))
    M = np.column_stack([r[c] for c in schema.TS_MOMENT])
    d = np.column_stack([r[c] for c in schema.TS_DISTURBANCE])
    w_dot_model = np.linalg.solve(J, (M - np.cross(w, w @ J.T)).T).T + d
    dt = r["t_s"][1] - r["t_s"][0]
    w_dot_fd = (w[2:] - w[:-2]) / (2 * dt)
    err = np.abs(w_dot_fd - w_dot_model[1:-1])
    scale = np.max(np.abs(w_dot_model), axis=0)
    assert np.all(np.max(err, axis=0) < 0.02 * scale + 1e-4), (np.max(err, axis=0), scale)


def test_divergence_is_a_result_not_a_crash():
    r = simulate(_cfg("adp", duration=5.0, **{"sim.max_rate_dps": 0.5}))
    assert r.status == "diverged"
    assert "body rate" in r.reason
    assert 0.0 < r.t_fail_s < 5.0
    assert len(r["t_s"]) == pytest.approx(r.t_fail_s / 0.01, abs=1)
    assert np.all(np.isfinite(r["alpha_deg"]))
    assert r.metrics["status"] == "diverged"


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_same_config_same_seed_is_bit_identical(controller):
    a = simulate(_cfg(controller, duration=1.0))
    b = simulate(_cfg(controller, duration=1.0))
    for c in schema.TIMESERIES_COLUMNS:
        if c != "ctrl_time_us":  # a wall-clock measurement
            np.testing.assert_array_equal(a[c], b[c], err_msg=c)
    c = simulate(_cfg(controller, duration=1.0, **{"sim.seed": 7}))
    assert not np.array_equal(a["alpha_c_deg"], c["alpha_c_deg"])
