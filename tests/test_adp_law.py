"""The ADP rate law itself (icelab.control.adp), against sources of truth that are not the controller's code.

- eq. (32): the model e_dot against a central finite difference of the plant (RK4 over +-H_FD with the actuators
  held), minus the x2_d rate the controller applied; matched (cubic) controller model, no disturbance.
  Tolerance FD_ATOL rad/s^2 (the FD error is ~1e-9; the lambda term is ~0.5 and f2 ~0.01 here).
- eq. (16): the x2_d update, x2_d(k+1) = x2_d(k) + h lambda (x2_c - x2), with x2_c the NDI command it reports.
- Remark 8: the first-step W0 gives each axis the loop gain W0_bandwidth_rps (checked by perturbing e through
  the policy, not by the formula), and e0 makes the first policy produce the trim moment.
- controller.adp.K_scaling: the gain of each weight after the first step, by hand.
- controller.adp.regressor_input where the stops bind (one-sided SSDs on their 0 deg stop at trim).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab import schema
from icelab.choices import REGRESSOR_INPUTS
from icelab.control import critic as C
from icelab.control.adp import ADPController, gain_scale
from icelab.control.base import Measurement, Reference
from icelab.dynamics.plant import moment_model, plant_derivative
from icelab.sim.loop import rk4_step, setup_run, simulate

H_FD, FD_ATOL = 1e-4, 1e-6
POS = schema.ACT_POS
ZERO3 = np.zeros(3)
OFFSET_DEG = np.array([2.0, 1.0, 1.5, -1.0, 3.0, 0.5, -3.0, 2.0, 2.0, -1.5, 1.0])  # every effector off its stop


def _setup(**over):
    return setup_run(make_cfg("adp", 1.0, **{"interpolation.controller": "cubic", **over}))


def _meas(s, x):
    thrust = s.tp.thrust_lbf
    return Measurement(x=x, xdot=plant_derivative(x, x[POS], thrust, ZERO3, s.plant), thrust_lbf=thrust)


def _off_trim_state(s, offsets=OFFSET_DEG):
    x = s.x0.copy()
    x[6:9] = [0.15, -0.08, 0.12]  # rad/s: the gyroscopic term f2 is ~0.01 rad/s^2
    x[POS] = s.tp.delta + offsets
    return x


def _ref(x):  # an attitude command away from x: x2_c - x2 is ~0.1 rad/s, so lambda (x2_c - x2) ~ 0.3 rad/s^2
    return Reference(x1_c=np.array([x[3] + 0.1, x[1] + 0.02, x[2] - 0.01]), x1_c_dot=np.array([0.05, 0.0, 0.0]))


def _x2_dot_fd(s, x, u):
    """Central difference of the plant's body rates over +-H_FD, command u held (u = positions: actuators rest)."""
    f = lambda dt: rk4_step(x, u, s.tp.thrust_lbf, lambda t: ZERO3, 0.0, dt, s.plant)  # noqa: E731
    return (f(H_FD)[6:9] - f(-H_FD)[6:9]) / (2 * H_FD)


def _axes(info, fmt):
    return np.array([info[fmt.format(a)] for a in "pqr"])


def _first_step(s, x):
    ctrl = s.ctrl
    u, st, info = ctrl.step(ctrl.reset(), 0.0, _meas(s, x), _ref(x))
    x2_d0 = x[6:9] - _axes(info, "e_{}_rps")  # the first step set x2_d = x2 - e0
    return u, st, info, x2_d0


def test_eq32_model_edot_matches_a_finite_difference_of_the_plant():
    s = _setup(**{"controller.adp.regressor_input": "position"})
    x = _off_trim_state(s)
    _, st, info, x2_d0 = _first_step(s, x)
    x2_d_dot = (st.x2_d - x2_d0) / s.dt
    truth = _x2_dot_fd(s, x, x[POS]) - x2_d_dot
    assert np.max(np.abs(x2_d_dot)) > 0.1  # the lambda term matters here
    np.testing.assert_allclose(_axes(info, "edot_model_{}_rps2"), truth, rtol=0, atol=FD_ATOL)


def test_eq32_policy_input_is_the_plant_linearised_at_the_positions():
    """regressor_input=policy: e_dot at the unclipped delta; with nothing clipped it is the plant's e_dot once the
    actuators reach the command, to second order in (command - positions)."""
    s = _setup()
    prm = dataclasses.replace(s.ctrl.prm, delta_origin_deg=s.tp.delta + 5.0)  # the one-sided surfaces off 0
    s = s._replace(ctrl=ADPController(prm))
    x = _off_trim_state(s, OFFSET_DEG + 5.0)
    x[POS] = _first_step(s, x)[0]  # the policy's own distribution of the current moment
    _, st, info0, _ = _first_step(s, x)  # its e0 makes the policy's moment equal the current one: move e
    st = st.with_x2_d(x[6:9] - (_axes(info0, "e_{}_rps") + np.array([0.01, -0.005, 0.003])))
    u, st2, info = s.ctrl.step(st, s.dt, _meas(s, x), _ref(x))
    assert np.all((u > s.ctrl.prm.lo_deg) & (u < s.ctrl.prm.hi_deg))
    step = np.max(np.abs(u - x[POS]))
    at_u = x.copy()
    at_u[POS] = u
    x2_d_dot = (st2.x2_d - st.x2_d) / s.dt
    truth = _x2_dot_fd(s, at_u, u) - x2_d_dot
    err = np.max(np.abs(_axes(info, "edot_model_{}_rps2") - truth))
    at_pos = np.max(np.abs(_x2_dot_fd(s, x, x[POS]) - _x2_dot_fd(s, at_u, u)))
    assert step > 0.1 and err < 0.02 * at_pos  # the move itself changes e_dot by at_pos; the model has it


def test_x2_d_update_is_eq16():
    s = _setup()
    x = _off_trim_state(s)
    ctrl = s.ctrl
    u, st1, info1, x2_d0 = _first_step(s, x)
    x2_c = _axes(info1, "{}_c_dps") / (180.0 / np.pi)
    np.testing.assert_allclose(st1.x2_d, x2_d0 + s.dt * 3.0 * (x2_c - x[6:9]), rtol=0, atol=1e-15)
    x2 = x.copy()
    x2[6:9] += [0.01, 0.02, -0.01]
    _, st2, info2 = ctrl.step(st1, s.dt, _meas(s, x2), _ref(x2))
    np.testing.assert_allclose(_axes(info2, "e_{}_rps"), x2[6:9] - st1.x2_d, rtol=0, atol=1e-15)


@pytest.mark.parametrize("units", ["deg", "rad"])
def test_first_step_W0_gives_every_axis_the_bandwidth(units):
    bw = 7.0
    s = _setup(
        **{"controller.adp.W0_bandwidth_rps": bw, "controller.adp.learn": False, "controller.adp.delta_units": units}
    )
    x = s.x0.copy()
    _, st, info, _ = _first_step(s, x)
    prm = s.ctrl.prm
    W = st.critic.W
    G_u = moment_model(x, x[POS], prm.aero, s.plant)[1] / prm.unit_per_deg
    for i in range(3):  # d(e_dot_i)/d(e_i) of e_dot = G delta(e), through the policy of eq. (29)
        e = np.zeros(3)
        e[i] = 1e-3
        delta = C.policy(prm.basis, e, W, G_u, np.diag(1.0 / prm.R_diag))
        assert -(G_u @ delta)[i] / 1e-3 == pytest.approx(bw, rel=1e-9)
    np.testing.assert_array_equal(_axes(info, "e_{}_rps"), 0.0)  # trimmed start, delta from trim: e0 = 0
    np.testing.assert_array_equal(W[3:], 0.0)


def test_first_step_e0_reproduces_the_trim_moment_with_absolute_delta():
    s = _setup(**{"controller.adp.delta_origin": "zero", "controller.adp.learn": False})
    x = s.x0.copy()
    u, st, info, _ = _first_step(s, x)
    prm = s.ctrl.prm
    G_u = moment_model(x, x[POS], prm.aero, s.plant)[1] / prm.unit_per_deg
    e0 = _axes(info, "e_{}_rps")
    delta = C.policy(prm.basis, e0, st.critic.W, G_u, np.diag(1.0 / prm.R_diag))
    target = G_u @ (x[POS] * prm.unit_per_deg)
    assert np.max(np.abs(e0)) > 0.0
    np.testing.assert_allclose(G_u @ delta, target, rtol=1e-8, atol=1e-12 * np.max(np.abs(target)))


def test_printed_W0_keeps_W0_and_K_whatever_the_scaling():
    for mode in ("roll", "per_weight", "none"):
        over = {
            "controller.adp.W0_bandwidth_rps": 0.0,
            "controller.adp.K_scaling": mode,
            "controller.adp.W0_scale": 0.5,
        }
        s = _setup(**over, **{"controller.adp.learn": False})
        _, st, _, _ = _first_step(s, s.x0.copy())
        np.testing.assert_array_equal(st.critic.W, 0.5 * np.array([1000.0, 1000.0, 1500.0, 0, 0, 0, 0]))
        np.testing.assert_array_equal(st.K_diag, np.full(7, 500.0))


def test_gain_scale_rules_by_hand():
    W0 = np.array([1000.0, 1000.0, 1500.0, 0, 0, 0, 0])
    W0_eff = np.array([4.0, 10.0, 375.0, 0, 0, 0, 0])
    r = np.array([0.004, 0.01, 0.25])
    E = C.PAPER_BASIS.exponents  # e1^2, e2^2, e3^2, e1^2 e2, e1 e2 e3, e3^2 e2, e2^2 e3
    np.testing.assert_allclose(gain_scale("roll", W0_eff, W0, E), np.full(7, 0.004), rtol=1e-15)
    np.testing.assert_array_equal(gain_scale("none", W0_eff, W0, E), np.ones(7))
    by_hand = [r[0], r[1], r[2], r[0] ** (2 / 3) * r[1] ** (1 / 3), np.prod(r) ** (1 / 3)]
    by_hand += [r[2] ** (2 / 3) * r[1] ** (1 / 3), r[1] ** (2 / 3) * r[2] ** (1 / 3)]
    np.testing.assert_allclose(gain_scale("per_weight", W0_eff, W0, E), by_hand, rtol=1e-13)
    E8 = np.vstack([E, np.zeros((1, 3), dtype=int)])  # the bias neuron: the geometric mean of all three axes
    W08, W0_eff8 = np.append(W0, 0.0), np.append(W0_eff, 0.0)
    assert gain_scale("per_weight", W0_eff8, W08, E8)[7] == pytest.approx(np.prod(r) ** (1 / 3), rel=1e-13)
    with pytest.raises(ValueError, match="K_scaling"):
        gain_scale("yaw", W0_eff, W0, E)


@pytest.mark.parametrize("engine", ["reference", "fast"])
@pytest.mark.parametrize("mode", ["roll", "per_weight", "none"])
def test_K_scaling_in_the_run(mode, engine):
    """K_eff of the run (the gain each weight learnt with) = K * gain_scale(W0_eff / W0), W0_eff the first row."""
    over = {"controller.adp.K_scaling": mode, "sim.engine": engine, "controller.adp.learn": True}
    r = simulate(make_cfg("adp", 0.05, **over))
    W_first = np.array([r[f"W{i}"][0] for i in range(1, 8)])  # trimmed start: e = 0, the first update is zero
    expected = 500.0 * gain_scale(
        mode, W_first, np.array([1000.0, 1000.0, 1500.0, 0, 0, 0, 0]), C.PAPER_BASIS.exponents
    )
    np.testing.assert_allclose(r.metrics["K_eff"], expected, rtol=1e-12)
    if mode != "none":
        assert len(set(np.round(r.metrics["K_eff"], 12))) == (1 if mode == "roll" else 7)


def _clipping_step(s, e_p):
    """A step at trim (SSDs on their 0 deg stop) with the critic's error e = (e_p, 0, 0): -> (u, info, delta_total)."""
    ctrl, x = s.ctrl, s.x0.copy()
    _, st, _ = ctrl.step(ctrl.reset(), 0.0, _meas(s, x), _ref(x))
    st = st.with_x2_d(x[6:9] - np.array([e_p, 0.0, 0.0]))
    u, _, info = ctrl.step(st, s.dt, _meas(s, x), _ref(x))
    prm = ctrl.prm
    G_u = moment_model(x, x[POS], prm.aero, s.plant)[1] / prm.unit_per_deg
    delta_u = C.policy(prm.basis, _axes(info, "e_{}_rps"), st.critic.W, G_u, np.diag(1.0 / prm.R_diag))
    return x, u, info, prm.delta_origin_deg + delta_u / prm.unit_per_deg


@pytest.mark.parametrize("e_p", [0.01, -0.01])
def test_regressor_inputs_where_the_stops_bind(e_p):
    """policy: e_dot and Lambda of the unclipped delta; applied: of the command sent, which is what the plant does
    once the actuators get there; position: of the positions now (the plant's e_dot at this instant)."""
    runs = {k: _clipping_step(_setup(**{"controller.adp.regressor_input": k}), e_p) for k in REGRESSOR_INPUTS}
    x, u, _, total = runs["policy"]
    ssd = np.array([schema.EFFECTORS.index("ssd_l"), schema.EFFECTORS.index("ssd_r")])
    clipped = ssd[total[ssd] < -1e-3]  # the SSD that asks below its 0 deg stop
    assert clipped.size == 1 and u[clipped] == 0.0 and x[POS][clipped] == 0.0
    s = _setup()
    edm = {k: _axes(r[2], "edot_model_{}_rps2") for k, r in runs.items()}
    x2_c = _axes(runs["position"][2], "{}_c_dps") * (np.pi / 180.0)
    x2_d_dot = 3.0 * (x2_c - x[6:9])  # eq. (16), tested above
    at_u = x.copy()
    at_u[POS] = u  # the truth: the plant's e_dot once the actuators sit at the command sent (not past the stop)
    truth_at_u = _x2_dot_fd(s, at_u, u) - x2_d_dot
    err = {k: np.max(np.abs(v - truth_at_u)) for k, v in edm.items()}
    assert err["applied"] < 0.05 * err["policy"], err
    now = _x2_dot_fd(s, x, x[POS]) - x2_d_dot
    np.testing.assert_allclose(edm["position"], now, rtol=0, atol=FD_ATOL)  # position: e_dot now
    # Lambda = delta_bar^T R delta_bar + e^T Q e + delta^T R delta with the input's delta (deg, R = 1, Q = 5)
    e = _axes(runs["policy"][2], "e_{}_rps")
    base = 11 * 5.6**2 + 5.0 * e @ e
    origin = s.ctrl.prm.delta_origin_deg
    for k, delta in (("policy", total), ("applied", u), ("position", x[POS])):
        assert runs[k][2]["Lambda_cost"] == pytest.approx(base + np.sum((delta - origin) ** 2), rel=1e-12)
    assert runs["policy"][2]["Lambda_cost"] > runs["applied"][2]["Lambda_cost"]


def test_bad_regressor_input_and_K_scaling_are_one_line_errors():
    from icelab.composition.compose import ConfigError, compose_config

    for key, bad in (("regressor_input", "clipped"), ("K_scaling", "yaw")):
        with pytest.raises(ConfigError, match=f"controller.adp.{key}='{bad}' is not one of") as exc:
            compose_config("sim1", [f"controller.adp.{key}={bad}"])
        assert "\n" not in str(exc.value)
    with pytest.raises(ValueError, match="regressor_input"):
        setup_run(make_cfg("adp", 0.1, **{"controller.adp.regressor_input": "clipped"}))
