"""The fast engine (icelab.fast, one compiled loop) against the reference loop (icelab.sim.loop).

Source of truth: the reference engine. Tolerance: every column except ctrl_time_us agrees within
RTOL = 1e-9 of that column's largest magnitude over the run; the critic weights W1..W7 are one vector (one
eigenbasis rotates all seven in the exact step of icelab.control.critic), so their scale is max |W| over all
seven. The engines are not bit-identical: both fly the same compiled control laws (icelab.control), but the
plant, the aero lookups and the controller's moment model are each engine's own (closed forms and a different
summation order in the kernel), so values differ at the 1e-16 level per step and the closed loop carries that
to about 1e-12 over a few seconds (W: 2e-14 of max |W|).
lambda_min_P is the smallest eigenvalue of a filter matrix that starts rank one. eigvalsh resolves it only to
about eps * lambda_max(P), and on these short runs lambda_min / lambda_max is 1e-14 (2.5 s) to 1e-19 (the
forced divergence, 0.18 s): it is rounding noise in both engines. It is compared with LAMBDA_RTOL on the
2.5 s runs (measured agreement 2e-10) and only for finiteness on the forced divergence. With the bias neuron
the constant regressor puts lambda_max(P) near 1, so lambda_min_P (6e-6 apart) is not compared there; the
metric lambda_min_P_norm_final (of the normalised P, rebuilt from the recorded columns) is.
"""

import logging

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab import schema
from icelab.config import Config
from icelab.fast.control_nb import ALLOC_RPI, ALLOC_WLS, CPI, pack_controller
from icelab.fast.loop_nb import disturbance_table
from icelab.scenario.disturbance import disturbance_rps2
from icelab.sim.loop import setup_run, simulate

CONTROLLERS = ("adp", "indipi", "proportional")
RTOL = 1e-9
LAMBDA_RTOL = 1e-6
LAMBDA_COLUMNS = ("lambda_min_P",)
DURATION_S = 2.5
PRINTED_W0 = {"controller.adp.W0_bandwidth_rps": 0.0, "controller.adp.K_scaling": "none"}


def _cfg(controller, engine, **over) -> Config:
    return make_cfg(controller, DURATION_S, **{"sim.engine": engine, **over})


def _pair(controller, **over):
    return simulate(_cfg(controller, "fast", **over)), simulate(_cfg(controller, "reference", **over))


def _scale(ref, c: str, ok: np.ndarray) -> float:
    cols = schema.TS_CRITIC[:7] if c in schema.TS_CRITIC[:7] else (c,)
    return max(max(float(np.max(np.abs(ref[k][ok]))) for k in cols), np.finfo(float).tiny)


def _drift_table(fast, ref, skip=()) -> list[tuple[str, float, float]]:
    """(column, max |fast - ref| / scale, tolerance) for the columns beyond tolerance (module docstring)."""
    bad = []
    for c in schema.TIMESERIES_COLUMNS:
        if c == "ctrl_time_us" or c in skip:
            continue
        a, b = fast[c], ref[c]
        if not np.array_equal(np.isnan(a), np.isnan(b)):
            bad.append((c, float("inf"), 0.0))
            continue
        ok = ~np.isnan(b)
        if not ok.any():
            continue
        err = float(np.max(np.abs(a[ok] - b[ok]))) / _scale(ref, c, ok)
        tol = LAMBDA_RTOL if c in LAMBDA_COLUMNS else RTOL
        if not err <= tol:
            bad.append((c, err, tol))
    return bad


def _assert_same(fast, ref, skip=()):
    assert fast.status == ref.status, (fast.status, fast.reason, ref.status, ref.reason)
    assert fast.reason == ref.reason
    assert fast.t_fail_s == ref.t_fail_s
    assert len(fast.t) == len(ref.t)
    bad = _drift_table(fast, ref, skip)
    table = "\n".join(f"  {c:28s} {e:10.3g} > {t:g}" for c, e, t in bad)
    assert not bad, f"columns that drifted (relative to the column's scale):\n{table}"
    assert np.all(np.isfinite(fast["ctrl_time_us"])) and np.all(fast["ctrl_time_us"] >= 0.0)


@pytest.mark.parametrize("disturbance", ["none", "sinusoidal"])
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_fast_engine_matches_reference(controller, disturbance):
    fast, ref = _pair(controller, **{"disturbance.kind": disturbance})
    _assert_same(fast, ref)


@pytest.mark.parametrize(
    "over",
    [
        {"controller.adp.learn": False},  # name adp, frozen weights: the documented route to proportional
        {"aircraft.thrust_mode": "autothrottle", "initial.mode": "explicit"},
        {"interpolation.controller": "cubic", "controller.adp.delta_origin": "zero"},
        {"controller.adp.delta_units": "rad"},
        {"controller.adp.regressor_input": "applied"},
        {"controller.adp.regressor_input": "position"},
        {"controller.adp.K_scaling": "per_weight"},
        {"controller.adp.K_scaling": "none", "controller.adp.K": 5.0},
        {"controller.adp.bias_neuron": True},
        {"controller.adp.bias_neuron": True, "controller.adp.K_scaling": "per_weight"},
        # printed W0 (coefficient_per_rad is left out: its 6000 rad/s loop amplifies rounding past 1e-9 before it
        # diverges at 0.5 s; its first-step weights are checked on both engines in tests/test_w0_convention.py)
        *({**PRINTED_W0, "controller.adp.W0_convention": c} for c in ("dimensional_per_deg", "coefficient_per_deg")),
    ],
    ids=[
        "adp-learn-off",
        "autothrottle-explicit",
        "matched-absolute-delta",
        "rad-units",
        "regressor-applied",
        "regressor-position",
        "K-per-weight",
        "K-none",
        "bias-neuron",
        "bias-neuron-per-weight",
        "printed-W0-dimensional",
        "printed-W0-coefficient-per-deg",
    ],
)
def test_fast_engine_matches_reference_on_other_options(over):
    fast, ref = _pair("adp", **{"disturbance.kind": "sinusoidal", **over})
    # the bias neuron's constant regressor makes lambda_max(P) ~ 1 and lambda_min(P) ~ 1e-20: noise (docstring)
    _assert_same(fast, ref, skip=("lambda_min_P",) if over.get("controller.adp.bias_neuron") else ())
    keys = ("K_eff", "edot_model_err_rms_p_rps2", "lambda_min_P_norm_final", "lambda_min_P_norm_quad_final")
    assert [k in fast.metrics for k in keys] == [k in ref.metrics for k in keys]
    for key in (k for k in keys if k in ref.metrics):  # critic metrics from the recorded columns
        np.testing.assert_allclose(fast.metrics[key], ref.metrics[key], rtol=1e-6)
    if over.get("controller.adp.learn") is False:
        assert np.all(fast["W1"] == fast["W1"][0])


@pytest.mark.parametrize(
    "over",
    [
        {"controller.indipi.allocator": "rpi"},
        {"controller.indipi.allocator": "wls"},
        {
            "controller.indipi.allocator": "wls",
            "controller.indipi.wls_axis_weight": "equal",
            "controller.indipi.wls_gamma": 1e3,
            "controller.adp.delta_origin": "zero",
            "controller.adp.delta_units": "rad",
        },
    ],
    ids=["rpi", "wls", "wls-equal-axes-absolute-rad"],
)
def test_fast_engine_matches_reference_with_other_allocators(over, caplog):
    """The kernel's rpi / wls (icelab.fast.control_nb) fly, not a fallback to the reference engine."""
    cfg = _cfg("indipi", "fast", **{"disturbance.kind": "sinusoidal", **over})
    code = pack_controller(setup_run(cfg).ctrl)[1][CPI.allocator]
    assert code == {"rpi": ALLOC_RPI, "wls": ALLOC_WLS}[over["controller.indipi.allocator"]]
    with caplog.at_level(logging.WARNING):
        fast, ref = _pair("indipi", **{"disturbance.kind": "sinusoidal", **over})
    assert "using the reference engine" not in caplog.text
    _assert_same(fast, ref)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_forced_divergence_ends_at_the_same_step_with_the_same_reason(controller):
    fast, ref = _pair(controller, **{"sim.max_rate_dps": 0.5})
    assert ref.status == "diverged" and "body rate" in ref.reason
    _assert_same(fast, ref, skip=LAMBDA_COLUMNS)
    assert np.array_equal(np.isfinite(fast["lambda_min_P"]), np.isfinite(ref["lambda_min_P"]))


def test_disturbance_table_matches_the_closure_at_rk4_stage_times():
    cfg = Config().disturbance
    cfg.kind = "sinusoidal"
    dt, t = 0.01, np.arange(50) * 0.01
    D = disturbance_table(cfg, None, t, dt)
    for k in (0, 7, 49):
        for j, tt in enumerate((t[k], t[k] + 0.5 * dt, t[k] + dt)):
            np.testing.assert_allclose(D[k, j], disturbance_rps2(tt, cfg), rtol=1e-15, atol=1e-17)


def test_unknown_engine_is_an_error():
    with pytest.raises(ValueError, match="sim.engine"):
        simulate(_cfg("adp", "warp", **{"sim.duration_s": 0.05}))


@pytest.mark.parametrize("engine", ["fast", "reference"])
def test_lambda_min_is_computed_every_n_steps_and_held_in_between(engine):
    """controller.adp.lambda_min_every_steps = N: row k holds lambda_min(P) of row N floor(k / N); the diagnostic
    does not feed back, so those rows equal a run that computes it every step, and nothing else moves."""
    every = {n: simulate(make_cfg("adp", 0.5, **{"sim.engine": engine, "controller.adp.lambda_min_every_steps": n}))
             for n in (1, 7)}  # fmt: skip
    lam1, lam7 = every[1]["lambda_min_P"], every[7]["lambda_min_P"]
    k = np.arange(len(lam1))
    assert np.array_equal(lam7, lam1[k - k % 7])
    assert not np.array_equal(lam7, lam1)  # P changes every step: holding shows
    for c in schema.TIMESERIES_COLUMNS:
        if c not in ("lambda_min_P", "ctrl_time_us"):
            assert np.array_equal(every[1][c], every[7][c], equal_nan=True), c


@pytest.mark.parametrize("bad", [0, -3, 2.5, True])
def test_lambda_min_every_steps_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match="controller.adp.lambda_min_every_steps must be an integer >= 1"):
        setup_run(make_cfg("adp", 0.1, **{"controller.adp.lambda_min_every_steps": bad}))


SCENARIO_S = 1.2
SCENARIOS = {
    "imu": {"sensors.kind": "imu", "sensors.delay_steps": 1, "sensors.gyro_noise_dps_rthz": 0.004},
    "imu-unsync": {"sensors.kind": "imu", "sensors.sync_actuators": False, "sensors.gyro_bias_dps": 0.1},
    "imu-delay3-noisy-airdata": {"sensors.kind": "imu", "sensors.delay_steps": 3, "sensors.airdata_noise_deg": 0.05},
    "stuck": {"faults.kind": "stuck", "faults.t_s": 0.5},
    "hardover-known": {"faults.kind": "stuck", "faults.t_s": 0.5, "faults.position_deg": 10.0,
                       "faults.controller_knows": True},
    "loe": {"faults.kind": "loe", "faults.t_s": 0.5, "faults.factor": 0.3},
    "loe-known": {"faults.kind": "loe", "faults.t_s": 0.5, "faults.factor": 0.3, "faults.controller_knows": True},
    "floating-rudder": {"faults.kind": "floating", "faults.t_s": 0.5, "faults.effector": "ssd_l"},
    "imu-and-stuck": {"sensors.kind": "imu", "faults.kind": "stuck", "faults.t_s": 0.5},
}  # fmt: skip


@pytest.mark.parametrize("controller", ["adp", "indipi"])
@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_fast_engine_flies_sensors_and_faults_as_the_reference(controller, scenario, caplog):
    """Sensors and faults on the compiled engine (no handover), the reference loop's time series to RTOL. Both
    call the same compiled sensor step and fault law (icelab.scenario); the rest agrees as above."""
    over = {"disturbance.kind": "sinusoidal", "command.mu_amp_deg": 20.0, **SCENARIOS[scenario]}
    with caplog.at_level(logging.WARNING):  # 1.2 s: the fault engages at 0.5 s, the sensors act from the start
        fast, ref = (
            simulate(make_cfg(controller, SCENARIO_S, **{"sim.engine": e, **over})) for e in ("fast", "reference")
        )
    assert "reference engine" not in caplog.text
    assert (fast.metrics["engine_used"], ref.metrics["engine_used"]) == ("fast", "reference")
    _assert_same(fast, ref)


@pytest.mark.parametrize("controller", ("adp", "indipi"))
def test_fast_engine_flies_plant_uncertainty_as_the_reference(controller):
    """The flown airframe is perturbed and the controllers' is not: both engines give the controller the
    nominal inertia and aero model (the kernel's ControllerInputs.prm), the plant the drawn one."""
    fast, ref = _pair(controller, **{"plant_uncertainty.seed": 3})
    _assert_same(fast, ref)
