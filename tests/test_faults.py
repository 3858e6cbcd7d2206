"""Actuator faults (icelab.scenario.faults). Sources of truth: a hand-built aero model with an interaction term
(increment scaling in closed form), finite differences of the faulted model, and the recorded time series."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab import schema
from icelab.dynamics.plant import forces_moments
from icelab.scenario.faults import FaultedAero, engage, resolve_fault
from icelab.sim.loop import setup_run, simulate

I_EL = schema.EFFECTORS.index("elevon_l")


class _Bilinear:
    """C = a . delta + b delta_0 delta_8 (+ 1): an effector increment with an interaction, per channel."""

    alpha_range_deg = (-10.0, 30.0)

    def __init__(self):
        rng = np.random.default_rng(1)
        self.a, self.b = rng.normal(size=(6, 11)), rng.normal(size=6)

    def coefficients_and_jacobian(self, alpha, beta, d, p=0.0, q=0.0, r=0.0):
        d = np.asarray(d, dtype=float)
        C = 1.0 + self.a @ d + self.b * d[0] * d[8]
        J = self.a.copy()
        J[:, 0] += self.b * d[8]
        J[:, 8] += self.b * d[0]
        return C, J


def test_loss_of_effectiveness_scales_the_increment_by_hand():
    """k = 0.3 on effector 8: C = 1 + a.d - 0.7 a_8 d_8 + 0.3 b d_0 d_8 (exact), Jacobian = central differences."""
    m = _Bilinear()
    f = FaultedAero(m, 8, 0.3)
    d = np.linspace(-2.0, 3.0, 11)
    want = 1.0 + m.a @ d - 0.7 * m.a[:, 8] * d[8] + 0.3 * m.b * d[0] * d[8]
    C, J = f.coefficients_and_jacobian(3.0, 0.0, d)
    np.testing.assert_allclose(C, want, rtol=1e-13)
    h = 1e-6
    fd = np.column_stack([(f.coefficients(3, 0, d + h * e) - f.coefficients(3, 0, d - h * e)) / (2 * h)
                          for e in np.eye(11)])  # fmt: skip
    np.testing.assert_allclose(J, fd, atol=1e-8)
    assert f.alpha_range_deg == (-10.0, 30.0)  # the rest of the model is the healthy one's


def test_floating_surface_is_the_aero_at_zero_deflection_and_drop_column_keeps_the_moment():
    m = _Bilinear()
    d = np.linspace(-2.0, 3.0, 11)
    d0 = d.copy()
    d0[8] = 0.0
    np.testing.assert_allclose(FaultedAero(m, 8, 0.0).coefficients(0, 0, d), m.coefficients_and_jacobian(0, 0, d0)[0])
    C, J = FaultedAero(m, 8, 1.0, drop_column=True).coefficients_and_jacobian(0, 0, d)
    np.testing.assert_array_equal(C, m.coefficients_and_jacobian(0, 0, d)[0])
    assert np.all(J[:, 8] == 0.0) and np.all(J[:, 0] != 0.0)


def test_stuck_effector_does_not_move_and_the_fault_is_recorded(caplog):
    """A 2 s run, elevon_l stuck from 0.5 s: its position is exactly constant from then on; the metrics carry
    the fault; the fast engine flies it (no handover)."""
    over = {"faults.kind": "stuck", "faults.effector": "elevon_l", "faults.t_s": 0.5, "command.mu_amp_deg": 20.0}
    with caplog.at_level(logging.WARNING):
        r = simulate(make_cfg("indipi", 2.0, **over))
    assert "reference engine" not in caplog.text
    t, pos = r.data["t_s"], r.data["delta_elevon_l_deg"]
    after = t >= 0.5 - 1e-9
    assert np.all(pos[after] == pos[after][0]) and np.ptp(pos[~after]) > 0.0
    assert np.ptp(r.data["delta_elevon_r_deg"][after]) > 0.01  # the healthy partner still works
    m = r.metrics
    assert (m["fault_kind"], m["fault_effector"], m["fault_t_s"]) == ("stuck", "elevon_l", 0.5)
    assert m["fault_effector_travel_deg"] == 0.0
    assert m["engine_used"] == "fast" and m["engine_handover"] == ""


def test_hard_over_jumps_to_the_position_and_stays():
    over = {"faults.kind": "stuck", "faults.t_s": 0.3, "faults.position_deg": 7.5, "sim.engine": "reference"}
    r = simulate(make_cfg("adp", 0.8, **over))
    after = r.data["t_s"] >= 0.3 - 1e-9
    assert np.all(r.data["delta_elevon_l_deg"][after] == 7.5)


def test_engaged_plant_and_controller():
    """floating: the plant's moment is the healthy one at delta_i = 0; controller_knows with stuck: INDIPI's
    pseudo-inverse leaves the effector where it is (its B column is zero)."""
    s = setup_run(make_cfg("indipi", 1.0, **{"faults.kind": "floating", "faults.t_s": 0.0}))
    x = s.x0.copy()
    x[schema.ACT_POS.start + I_EL] = 6.0
    (plant_f, _), _ = engage(s.fault, x, s.plant, s.ctrl)
    x0 = x.copy()
    x0[schema.ACT_POS.start + I_EL] = 0.0
    np.testing.assert_allclose(forces_moments(x, 0.0, plant_f)[1], forces_moments(x0, 0.0, s.plant)[1], rtol=1e-12)
    assert not np.allclose(forces_moments(x, 0.0, s.plant)[1], forces_moments(x0, 0.0, s.plant)[1])

    from icelab.control.base import Measurement, Reference
    from icelab.dynamics.plant import plant_derivative

    s = setup_run(make_cfg("indipi", 1.0, **{"faults.kind": "stuck", "faults.controller_knows": True}))
    (_, ctrl_f), x = engage(s.fault, x, s.plant, s.ctrl)
    meas = Measurement(x=x, xdot=plant_derivative(x, x[schema.ACT_POS], s.tp.thrust_lbf, np.zeros(3), s.plant),
                       thrust_lbf=s.tp.thrust_lbf)  # fmt: skip
    ref = Reference(np.array([0.1, s.x0[1] + 0.02, 0.0]), np.zeros(3))
    told, _, _ = ctrl_f.step(ctrl_f.reset(), 0.0, meas, ref)
    blind, _, _ = s.ctrl.step(s.ctrl.reset(), 0.0, meas, ref)
    assert told[I_EL] == pytest.approx(6.0, abs=1e-9) and abs(blind[I_EL] - 6.0) > 1e-3


def test_bad_fault_configs_are_refused():
    with pytest.raises(ValueError, match="faults.effector"):
        resolve_fault({"kind": "stuck", "effector": "rudder"}, 0.01, 100)
    with pytest.raises(ValueError, match="limits"):
        resolve_fault({"kind": "stuck", "position_deg": 45.0}, 0.01, 100)
    with pytest.raises(ValueError, match="factor"):
        resolve_fault({"kind": "loe", "factor": 1.5}, 0.01, 100)
    assert resolve_fault({"kind": "loe", "t_s": 0.105}, 0.01, 100).k_start == 11  # the first step with t >= t_s
