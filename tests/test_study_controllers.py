"""The Controllers section's numbers (icelab.study.controllers): the loop gain on hand-checkable cases, the model
at the trimmed start against what the controller itself does on its first step, and the rendered text."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from cfg_helpers import make_cfg

from icelab.control.adp import bandwidth_weights
from icelab.sim.loop import simulate
from icelab.study import controllers as CT
from icelab.study import findings


def test_loop_gain_is_the_diagonal_of_G_Rinv_Gt_W_by_hand():
    G = np.array([[1.0, 2.0], [0.0, 3.0], [1.0, 0.0]])  # 3 axes, 2 effectors
    R = np.array([1.0, 2.0])
    W = [2.0, 3.0, 4.0]
    # row sums of G_ij^2 / R_j: 1 + 4/2 = 3, 0 + 9/2 = 4.5, 1 + 0 = 1; times W_i
    np.testing.assert_allclose(CT.loop_gains(W, G, R), [6.0, 13.5, 4.0], rtol=1e-15)
    full = G @ np.diag(1.0 / R) @ G.T @ np.diag(W)
    np.testing.assert_allclose(CT.loop_gains(W, G, R), np.diag(full), rtol=1e-15)


def test_the_bandwidth_rule_gives_its_bandwidth_on_every_axis():
    rng = np.random.default_rng(3)
    G, R = rng.normal(size=(3, 11)), rng.uniform(0.5, 2.0, 11)
    np.testing.assert_allclose(CT.loop_gains(bandwidth_weights(7.0, G, R), G, R), 7.0, rtol=1e-12)


@pytest.fixture(scope="module")
def model():
    return CT.model(dataclasses.asdict(make_cfg("adp", 0.02, **{"sim.engine": "reference"})))


def test_the_model_is_what_the_controller_does_on_its_first_step(model):
    prop = simulate(make_cfg("proportional", 0.02, **{"sim.engine": "reference"}))
    np.testing.assert_allclose([prop[f"W{i}"][0] for i in (1, 2, 3)], model["W0_eff"][:3], rtol=1e-12)
    np.testing.assert_allclose(model["loop_gain_eff_rps"], model["bandwidth_rps"], rtol=1e-12)
    adp = simulate(make_cfg("adp", 0.02, **{"sim.engine": "reference"}))
    np.testing.assert_allclose(adp.metrics["K_eff"], model["K_eff"], rtol=1e-12)
    per = simulate(make_cfg("adp", 0.02, **{"sim.engine": "reference", "controller.adp.K_scaling": "per_weight"}))
    np.testing.assert_allclose(per.metrics["K_eff"], model["K_eff_per_weight"], rtol=1e-12)


def test_printed_loop_gains_scale_with_W0_and_the_rad_unit(model):
    gains = np.array(model["loop_gain_printed_rps"])
    np.testing.assert_allclose(gains / model["W0_printed"], model["sum_G2"], rtol=1e-12)  # R = 1
    np.testing.assert_allclose(model["loop_gain_printed_rad_rps"], gains * (180 / np.pi) ** 2, rtol=1e-12)
    for scale, g in model["loop_gain_scaled_rps"].items():
        np.testing.assert_allclose(g, float(scale) * gains, rtol=1e-12)
    assert model["delta_bar_cost"] == pytest.approx(11 * 1.0 * 5.6**2)  # 11 effectors, R = 1, delta_bar 5.6


def test_the_trim_share_of_effector_cost_abs_is_what_a_held_trim_records(model):
    """effector_cost_abs of the first sample (the actuators still at trim) is the trim's rate."""
    run = simulate(make_cfg("adp", 0.02, **{"sim.engine": "reference"}))
    assert run["effector_cost_abs"][0] == pytest.approx(model["trim_cost_abs_per_s"], rel=1e-12)


def _data(model, **runs):
    blank = {"status": "completed", "t_fail_s": None, "reason": "", "rms_alpha_err_deg": 0.01,
             "rms_mu_err_deg": 0.2, "effector_cost_integral": 1.0, "effector_cost_abs_integral": 120.0,
             "W_final": [5.0] * 7}  # fmt: skip
    return {"seeds": [0], "controllers": {"model": model, "runs": {k: {**blank, **runs.get(k, {})} for k in CT.RUNS}}}


def test_the_text_says_what_the_runs_did(model):
    diverged = {"status": "diverged", "t_fail_s": 1.58, "reason": "beta 10.0 deg left the aero table"}
    text = findings.render("remark8", _data(model, **{"printed/sim1_proportional": diverged}))
    assert "proportional diverged at 1.58 s (beta 10.0 deg left the aero table)" in text
    assert "ADP completed, alpha RMS 0.01 deg" in text
    text = findings.render("remark8", _data(model, **{"printed/sim1_adp": {**diverged, "t_fail_s": 1.09}}))
    assert "ADP diverged at 1.09 s" in text and "ADP completed" not in text
    hand = {**model, "W0_eff": [5.0, 4.0, 300.0, 0, 0, 0, 0], "K_eff": [2.5] * 7}  # of the printed 1000, 1000, 1500
    k = findings.render("k-scaling", _data(hand, **{"K_none/sim1_adp": {**diverged, "W_final": [-4.58] * 7}}))
    assert "W0_eff[i] / W0[i] = 0.005, 0.004, 0.2 on roll, pitch and yaw" in k
    assert "K_eff = 500 * 0.005 = 2.5, and the roll weight starts 200 times smaller" in k
    assert "sim1 diverged at 1.58 s (beta 10.0 deg left the aero table), W1 at -4.58 at the end" in k


def test_numbers_are_written_out():
    assert [findings._num(v) for v in (2219.6, 0.0213349, 3282.8, 1.0, -4.58, 468.716)] == [
        "2220", "0.0213", "3280", "1", "-4.58", "469",
    ]  # fmt: skip


def test_an_indented_block_keeps_its_indent_and_goes_stale_on_a_changed_number(model):
    data = _data(model)
    text = "- bullet\n  <!-- generated:delta-origin -->\n  old\n  <!-- /generated:delta-origin -->\n- next\n"
    new = findings.refresh(text, data)
    body = new.split("-->\n", 1)[1].split("  <!-- /generated")[0]
    assert body.startswith("  On the surrogate the trim alone contributes") and body.endswith("\n")
    assert findings.stale(new, data) == []
    assert findings.stale(new.replace(" per second", "1 per second", 1), data) == ["delta-origin"]
    assert findings.stale(text, data) == ["delta-origin"]


def test_the_cached_model_is_the_model_and_a_hit_computes_nothing(model, tmp_path, monkeypatch):
    """cached_model keys on the run's config hash and reuse key: a hit returns the stored numbers without a trim,
    another config or other code (another reuse key) computes afresh."""
    from icelab.batch.runner import make_spec

    monkeypatch.setattr(CT, "MODEL_CACHE_DIR", tmp_path)
    spec = make_spec("sim1", [], dataclasses.asdict(make_cfg("adp", 0.02, **{"sim.engine": "reference"})))
    first = CT.cached_model(spec)
    assert first == model and len(list(tmp_path.glob("*.json"))) == 1
    monkeypatch.setattr(CT, "model", lambda config: pytest.fail("a hit computed the model"))
    assert CT.cached_model(spec) == first
    computed = []
    monkeypatch.setattr(CT, "model", lambda config: computed.append(1) or {"fresh": True})
    assert CT.cached_model(dataclasses.replace(spec, reuse_key=spec.reuse_key + "x")) == {"fresh": True}
    assert CT.cached_model(dataclasses.replace(spec, config_hash="0" * 64)) == {"fresh": True}
    assert computed == [1, 1] and len(list(tmp_path.glob("*.json"))) == 3
