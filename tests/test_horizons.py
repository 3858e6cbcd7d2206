"""Horizons are windows of one run (icelab.sim.metrics.horizon_metrics): the loop is causal and every noise
stream extends with the run, so the metrics of the window [0, H) of a long run are the metrics of the run of
duration H, bit for bit (the controller's timing aside). Stored rows can be thinned without touching them."""

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab.sim.loop import simulate

UNTIMED = ("ctrl_time_mean_us",)  # wall-clock per step: differs between any two runs


def _scalars(m):
    return {k: v for k, v in m.items() if not isinstance(v, dict) and k not in UNTIMED and k != "regressor_corr"}


@pytest.mark.parametrize(
    "controller, over",
    [
        ("adp", {}),
        ("adp", {"disturbance.kind": "sinusoidal"}),
        ("indipi", {"sensors.kind": "imu"}),  # sensor noise: one stream per channel
        ("adp", {"faults.kind": "loe", "faults.t_s": 0.5, "faults.factor": 0.3}),
    ],
)
def test_a_window_of_a_long_run_is_the_short_run(controller, over):
    long = simulate(make_cfg(controller, 3.0, **over, **{"sim.horizons_s": [1.0, 2.0]}))
    for H in (1.0, 2.0):
        short = simulate(make_cfg(controller, H, **over))
        window = long.metrics["horizons"][f"{H:g}"]
        want = _scalars(short.metrics)
        assert set(window) <= set(short.metrics)
        diff = {k: (window[k], want[k]) for k in window if k in want and window[k] != want[k]}
        assert not diff, f"window [0, {H:g}) differs from the {H:g}-s run: {diff}"
        np.testing.assert_array_equal(long.data["q_dps"][: len(short.data["q_dps"])], short.data["q_dps"])
    assert set(long.metrics["horizons"]) == {"1", "2"}


def test_horizons_at_or_past_the_end_are_not_windows_and_a_divergence_ends_them():
    r = simulate(make_cfg("adp", 1.0, **{"sim.horizons_s": [0.5, 1.0, 5.0]}))
    assert set(r.metrics["horizons"]) == {"0.5"}
    d = simulate(make_cfg("adp", 2.0, **{"sim.max_rate_dps": 0.5, "sim.horizons_s": [1.5]}))
    assert d.status == "diverged" and d.t_fail_s < 1.5
    assert d.metrics["horizons"]["1.5"]["status"] == "diverged"
    assert d.metrics["horizons"]["1.5"]["t_fail_s"] == d.t_fail_s


def test_thinned_storage_keeps_the_metrics():
    full = simulate(make_cfg("adp", 1.0))
    thin = simulate(make_cfg("adp", 1.0, **{"sim.store_every_steps": 4}))
    assert len(thin.data["t_s"]) == 25 and np.array_equal(thin.data["t_s"], full.data["t_s"][::4])
    assert _scalars(thin.metrics) == _scalars(full.metrics)


@pytest.mark.parametrize("over", [{"sim.store_every_steps": 0}, {"sim.horizons_s": [-1.0]}])
def test_bad_horizon_settings_are_refused(over):
    with pytest.raises(ValueError, match="sim.(store_every_steps|horizons_s)"):
        simulate(make_cfg("adp", 0.2, **over))
