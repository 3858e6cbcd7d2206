"""Metric definitions on hand-made series (icelab.sim.metrics)."""

import numpy as np
import pytest

from icelab import schema
from icelab.sim.metrics import _sharing, effector_metrics, settling_time, tracking_metrics


def test_settling_time_of_a_first_order_approach():
    t = np.arange(0, 50, 0.01)
    W = np.column_stack([10.0 - 5.0 * np.exp(-t / 2.0)] + [np.full_like(t, 3.0)] * 6)
    # |W1 - W1_final| <= 0.05 * 10 once 5 exp(-t/2) <= 0.5, i.e. t >= 2 ln 10
    assert settling_time(t, W, 0.05) == pytest.approx(2 * np.log(10), abs=0.011)


def test_settling_time_none_when_still_moving():
    t = np.arange(0, 10, 0.01)
    W = np.column_stack([np.sin(t) * 10 + 20] + [np.ones_like(t)] * 6)
    assert settling_time(t, W, 0.05) is None or settling_time(t, W, 0.05) > 9.0


def test_tracking_errors_rms_and_max():
    n = 100
    data = {}
    for name, unit in [
        ("alpha", "deg"),
        ("beta", "deg"),
        ("mu", "deg"),
        ("p", "dps"),
        ("q", "dps"),
        ("r", "dps"),
    ]:
        data[f"{name}_{unit}"] = np.ones(n)
        data[f"{name}_c_{unit}"] = np.zeros(n)
    data["alpha_deg"] = np.r_[np.full(50, 1.0), np.full(50, -3.0)]
    m = tracking_metrics(data)
    assert m["rms_alpha_err_deg"] == pytest.approx(np.sqrt(5.0))
    assert m["max_alpha_err_deg"] == pytest.approx(3.0)
    assert m["rms_q_err_dps"] == pytest.approx(1.0)


def test_effector_participation_and_saturation():
    n = 1000
    t = np.arange(n) * 0.01
    lo, hi = np.array(schema.EFFECTOR_MIN_DEG), np.array(schema.EFFECTOR_MAX_DEG)
    delta = np.zeros((n, schema.N_EFF))
    delta[:, 8] = 5.0 * np.sin(t)  # elevon_l swings 5 deg: active
    delta[:, 10] = np.minimum(40 * t, 30.0)  # pitch flap runs to its +30 deg limit
    delta[:, 4] = 0.0  # ssd_l rests on its 0 deg stop, command 0: unused, not saturated
    cmd = np.clip(delta.copy(), lo, hi)  # controllers clip their commands to the limits
    cmd[:, 10] = np.minimum(40 * t, 30.0)  # the pitch flap command sits at its limit once reached
    data = {c: delta[:, i] for i, c in enumerate(schema.TS_DELTA)}
    data.update({c: cmd[:, i] for i, c in enumerate(schema.TS_DELTA_CMD)})
    data["effector_cost"] = np.sum(delta**2, axis=1)
    data["effector_cost_abs"] = data["effector_cost"]
    m = effector_metrics(data, lo, hi, 0.01)
    assert m["n_effectors_active"] == 2
    assert m["effectors_active"] == ["elevon_l", "pitch_flap"]
    assert m["n_effectors_saturated"] == 1
    assert m["frac_at_limit_pitch_flap"] == pytest.approx((n - 75) / n, abs=2 / n)
    assert m["frac_at_limit_ssd_l"] == 0.0
    assert m["peak_abs_elevon_l_deg"] == pytest.approx(5.0, abs=1e-3)
    assert m["effector_cost_integral"] == pytest.approx(np.sum(data["effector_cost"]) * 0.01)
    assert _sharing(delta) == 2
