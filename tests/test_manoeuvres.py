"""Manoeuvres (icelab.scenario.manoeuvres). Sources of truth: the analytic step response of a critically
damped second-order filter, the doublet's zero mean, and the level-turn lift balance n = 1/cos(mu)."""

from __future__ import annotations

import numpy as np
import pytest

from icelab.config import CommandConfig
from icelab.scenario.commands import build_commands
from icelab.scenario.manoeuvres import raw_command_deg, zero_lift_alpha_rad
from icelab.units import DEG

DT = 0.01
T = np.arange(0, 30.0, DT)
ALPHA_TRIM = 3.76 * DEG


def _cfg(**kw) -> CommandConfig:
    c = CommandConfig()
    for k, v in kw.items():
        setattr(c, k, v)
    return c


def test_step_is_the_analytic_critically_damped_response():
    """mu_c = A (1 - (1 + w tau) e^(-w tau)), tau = t - t0 (exact ZOH on a grid-aligned step): 1e-10 deg."""
    c = _cfg(kind="step", axis="mu", amp_deg=10.0, t0_s=5.0, shape_omega_rps=2.0, shape_zeta=1.0)
    h = build_commands(c, T, ALPHA_TRIM, seed=0)
    tau = np.maximum(T - 5.0, 0.0)
    w = 2.0
    want = 10.0 * (1.0 - (1.0 + w * tau) * np.exp(-w * tau))
    np.testing.assert_allclose(h.x1_c[:, 0] / DEG, want, atol=1e-10)
    np.testing.assert_allclose(h.x1_c_dot[:, 0] / DEG, 10.0 * w * w * tau * np.exp(-w * tau), atol=1e-10)
    assert np.all(h.x1_c[:, 1] == ALPHA_TRIM) and np.all(h.x1_c[:, 2] == 0.0)


def test_alpha_doublet_sits_on_trim_and_returns():
    """+A then -A for width each; the shaped alpha_c returns to trim (1e-6 deg at 30 s) and peaks below A."""
    c = _cfg(kind="doublet", axis="alpha", amp_deg=2.0, t0_s=5.0, width_s=2.0)
    raw = raw_command_deg("doublet", T, 2.0, 5.0, 2.0)
    assert raw[int(round(6.0 / DT))] == 2.0 and raw[int(round(8.0 / DT))] == -2.0 and raw[int(round(9.0 / DT))] == 0
    h = build_commands(c, T, ALPHA_TRIM, seed=0)
    d = (h.x1_c[:, 1] - ALPHA_TRIM) / DEG
    assert abs(d[-1]) < 1e-6 and 0.5 < d.max() < 2.0 and -2.0 < d.min() < -0.5
    assert np.all(h.x1_c[:, 0] == 0.0)


def test_turn_alpha_follows_the_load_factor():
    """alpha_c - a0 = (alpha_trim - a0) / cos(mu_c); x1_c_dot integrates (trapezoid) to x1_c within 2e-5 rad."""
    a0 = 1.0 * DEG
    c = _cfg(kind="turn", amp_deg=30.0, t0_s=2.0, shape_omega_rps=1.0, turn_alpha_zero_lift_deg=1.0)
    h = build_commands(c, T, ALPHA_TRIM, seed=0)
    mu = h.x1_c[:, 0]
    np.testing.assert_allclose(h.x1_c[:, 1] - a0, (ALPHA_TRIM - a0) / np.cos(mu), rtol=1e-12)
    assert abs(mu[-1] / DEG - 30.0) < 0.01
    integral = h.x1_c[0] + np.vstack([np.zeros(3), np.cumsum(0.5 * DT * (h.x1_c_dot[1:] + h.x1_c_dot[:-1]), axis=0)])
    np.testing.assert_allclose(integral, h.x1_c, atol=2e-5)


def test_zero_lift_alpha_puts_CL_at_zero():
    from icelab.config import Config
    from icelab.sim.setup import build_plant, to_config, trim_plant

    cfg = to_config(Config())
    plant, _ = build_plant(cfg)
    tp = trim_plant(plant, cfg)
    a0 = zero_lift_alpha_rad(plant, tp) / DEG
    assert a0 < tp.alpha_deg
    assert abs(plant.aero.coefficients(a0, tp.beta_deg, tp.delta)[0]) < 2e-3


def test_bad_manoeuvre_is_refused():
    with pytest.raises(ValueError, match="command.kind"):
        build_commands(_cfg(kind="loop"), T, ALPHA_TRIM, 0)
    with pytest.raises(ValueError, match="command.axis"):
        build_commands(_cfg(kind="step", axis="beta"), T, ALPHA_TRIM, 0)


@pytest.mark.parametrize("controller", ["adp", "indipi"])
def test_both_engines_fly_a_manoeuvre_alike(controller):
    """A coordinated turn from 0.5 s: the fast engine flies it (no handover) and agrees with the reference
    engine within tests/test_fast_path.py's tolerance."""
    from cfg_helpers import make_cfg
    from test_fast_path import _assert_same

    from icelab.sim.loop import simulate

    over = {"command.kind": "turn", "command.t0_s": 0.5, "command.shape_omega_rps": 3.0}
    fast = simulate(make_cfg(controller, 2.0, **over, **{"sim.engine": "fast"}))
    ref = simulate(make_cfg(controller, 2.0, **over, **{"sim.engine": "reference"}))
    assert fast.metrics["engine_used"] == "fast" and fast.metrics["engine_handover"] == ""
    assert np.ptp(fast.data["mu_c_deg"]) > 5.0
    _assert_same(fast, ref)
