"""The bias-neuron ablation: a constant activation next to the paper's seven (controller.adp.bias_neuron)."""

import logging

import numpy as np
from cfg_helpers import make_cfg

from icelab.control.factory import make_controller
from icelab.sim.loop import setup_run, simulate


def test_bias_neuron_adds_a_constant_activation_without_policy_effect():
    s = setup_run(make_cfg("adp", 0.5, **{"controller.adp.bias_neuron": True}))
    basis = s.ctrl.prm.basis
    assert basis.n_features == 8 and not basis.exponents[7].any()
    e = np.array([0.01, -0.02, 0.005])
    assert basis.psi(e)[7] == 1.0 and np.all(basis.grad(e)[:, 7] == 0.0)
    paper = make_controller(make_cfg("adp", 0.5).controller, s.plant, s.ctrl.prm.aero, s.tp.delta, 0.01)
    np.testing.assert_array_equal(basis.exponents[:7], paper.prm.basis.exponents)


def test_bias_neuron_runs_on_the_reference_engine(caplog):
    cfg = make_cfg("adp", 0.5, **{"controller.adp.bias_neuron": True, "sim.engine": "fast"})
    with caplog.at_level(logging.WARNING):
        r = simulate(cfg)
    assert r.status == "completed"
    assert "reference engine" in caplog.text  # the fast engine has the paper's 7-term basis only
    ref = simulate(make_cfg("adp", 0.5, **{"controller.adp.bias_neuron": True, "sim.engine": "reference"}))
    np.testing.assert_array_equal(r["W1"], ref["W1"])
