"""The compiled plant laws (the ones both engines fly: icelab.aircraft.atmosphere, actuators; icelab.dynamics.eom,
plant, envelope; and the controllers' moment model) against the numpy oracles of tests/oracles.py, the readable
engine's former formulation.

Tolerances: the actuators and the density are the same operations in the same order (equal to 1e-15); the EOM
and the forces write the frame products out and solve eq. (2) in closed form where the oracle multiplies
matrices and calls a linear solver: 1e-12 of each output's scale.
"""

import numpy as np
import oracles
import pytest

from icelab import layout, schema
from icelab.aircraft.actuators import ActuatorArrays, actuator_derivative
from icelab.aircraft.atmosphere import H_TROPOPAUSE_FT, density_slugft3
from icelab.aircraft.kinematics import angle_trig
from icelab.aircraft.params import Actuators
from icelab.config import Config
from icelab.dynamics import envelope
from icelab.dynamics.eom import rigid_body_derivative
from icelab.dynamics.plant import (
    dynamic_pressure_psf,
    forces_moments_into,
    moment_model,
    plant_derivative,
    thrust_lbf,
)
from icelab.sim.setup import build_plant, trim_plant

X = layout.X
TOL = 1e-12


@pytest.fixture(scope="module")
def flown():
    cfg = Config()
    plant, _ = build_plant(cfg)
    return plant, trim_plant(plant, cfg)


@pytest.fixture(scope="module")
def controller_model():
    return build_plant(Config())[1]  # the controllers' (linear) aero model


def _states(tp, rng, n):
    for _ in range(n):
        x = tp.state()
        x[X.V_fps] = rng.uniform(300.0, 1500.0)
        x[X.alpha_rad : X.chi_rad + 1] = rng.uniform([-0.5, -0.4, -1.5, -0.5, -3.0], [0.6, 0.4, 1.5, 0.5, 3.0])
        x[layout.PQR] = rng.uniform(-1.0, 1.0, size=3)
        x[X.h_ft] = rng.uniform(0.0, 45000.0)
        x[schema.ACT_POS] += rng.uniform(-10.0, 10.0, size=schema.N_EFF)
        x[schema.ACT_RATE] = rng.uniform(-100.0, 100.0, size=schema.N_EFF)
        yield x


def _close(a, ref, tol=TOL):
    np.testing.assert_allclose(a, ref, rtol=tol, atol=tol * np.max(np.abs(ref)))


def test_density_matches_the_oracle_on_both_sides_of_the_tropopause():
    for h in (-1000.0, 0.0, 10000.0, H_TROPOPAUSE_FT - 1.0, H_TROPOPAUSE_FT, H_TROPOPAUSE_FT + 1.0, 65000.0):
        assert density_slugft3(h) == pytest.approx(oracles.density_slugft3(h), rel=1e-15, abs=0)


@pytest.mark.parametrize("which", [slice(None), [8, 6, 10]], ids=["ice-11", "three-effectors"])
def test_actuator_rates_match_the_oracle_inside_and_at_every_limit(which):
    """Random states, a third of the actuators at a rate limit, a third at a position stop, commands beyond the
    limits: the law's every branch (clip, rate hold, stop) against the oracle's; for the ICE's 11 and for an
    aircraft with 3 (an imported one's n of the NE slots: its rates follow its 3 positions in the state)."""
    full = ActuatorArrays.from_params(Actuators())
    act = ActuatorArrays(**{f: getattr(full, f)[which] for f in ("a", "b", "gain", "lo", "hi", "rate")})
    n = len(act.a)
    rng = np.random.default_rng(5)
    branches = set()
    for _ in range(300):
        pos = rng.uniform(act.lo, act.hi)
        rate = rng.uniform(-1.5, 1.5, size=n) * act.rate
        cmd = rng.uniform(act.lo - 20.0, act.hi + 20.0)
        pick = rng.integers(0, 3, size=n)
        rate = np.where(pick == 1, rng.choice([-1.0, 1.0], size=n) * act.rate, rate)
        pos = np.where(pick == 2, np.where(rng.random(n) < 0.5, act.lo, act.hi), pos)
        pd, rd = actuator_derivative(pos, rate, cmd, act)
        ref_pd, ref_rd = oracles.actuator_derivative(pos, rate, cmd, act)
        np.testing.assert_allclose(pd, ref_pd, rtol=1e-15, atol=0)
        np.testing.assert_allclose(rd, ref_rd, rtol=1e-15, atol=1e-12)
        branches |= {("held", i) for i in np.flatnonzero((np.abs(rate) >= act.rate) & (rd == 0.0))}
        branches |= {("stopped", i) for i in np.flatnonzero((pos <= act.lo) | (pos >= act.hi)) if pd[i] == 0.0}
    assert len(branches) == 2 * n  # every actuator was held at its rate limit and stopped


def test_rigid_body_rates_match_the_oracle(flown):
    plant, tp = flown
    rng = np.random.default_rng(6)
    for x in _states(tp, rng, 200):
        F_v = rng.normal(size=3) * 3e4
        M_b = rng.normal(size=3) * 1e5
        d = rng.normal(size=3) * 0.1
        xr = x[: schema.N_RIGID]
        ours = rigid_body_derivative(xr, F_v, M_b, d, plant.mass_slug, plant.J, plant.J_inv)
        ref = oracles.rigid_body_derivative(xr, F_v, M_b, d, plant.mass_slug, plant.J, plant.J_inv)
        for lo, hi in ((0, 6), (6, 9), (9, 12)):  # each group on its own scale
            _close(ours[lo:hi], ref[lo:hi])


def test_forces_and_moments_match_the_oracle(flown):
    plant, tp = flown
    rng = np.random.default_rng(7)
    F_v, M_b = np.empty(3), np.empty(3)
    for x in _states(tp, rng, 200):
        C = rng.normal(size=6) * np.array([0.5, 0.05, 0.1, 0.01, 0.05, 0.01])
        thrust = rng.uniform(0.0, 3e4)
        forces_moments_into(x, thrust, plant.prm, C, dynamic_pressure_psf(x), F_v, M_b, angle_trig(x))
        ref_F, ref_M = oracles.forces_moments(x, C, thrust, plant)
        _close(F_v, ref_F)
        _close(M_b, ref_M)


def test_plant_derivative_matches_the_oracle(flown):
    """The readable engine's plant derivative (the compiled laws after the aero model's lookup), whole."""
    plant, tp = flown
    rng = np.random.default_rng(8)
    for x in _states(tp, rng, 50):
        u = tp.delta + rng.uniform(-20.0, 20.0, size=schema.N_EFF)
        d = rng.uniform(-0.1, 0.1, size=3)
        ours = plant_derivative(x, u, tp.thrust_lbf, d, plant)
        ref = oracles.plant_derivative(x, u, tp.thrust_lbf, d, plant)
        for part in (slice(0, 6), layout.PQR, slice(9, 12), schema.ACT_POS, schema.ACT_RATE):
            _close(ours[part], ref[part])


def test_moment_model_matches_the_oracle(flown, controller_model):
    """The controllers' moment model (moment_rates after the model's lookup with the Jacobian)."""
    plant, tp = flown
    rng = np.random.default_rng(9)
    for x in _states(tp, rng, 50):
        delta = x[schema.ACT_POS] + rng.uniform(-5.0, 5.0, size=schema.N_EFF)
        g2, G = moment_model(x, delta, controller_model, plant)
        ref_g2, ref_G = oracles.moment_model(x, delta, controller_model, plant)
        _close(g2, ref_g2)
        for i in range(3):  # each axis on its own scale
            _close(G[i], ref_G[i])


def test_thrust_holds_or_follows_the_airspeed_error_and_never_pulls():
    hold, auto = layout.THRUST_MODES.index("hold"), layout.THRUST_MODES.index("autothrottle")
    assert thrust_lbf(hold, 16000.0, 200.0, 1240.0, 1000.0) == 16000.0
    assert thrust_lbf(auto, 16000.0, 200.0, 1240.0, 1230.0) == 16000.0 + 200.0 * 10.0  # slow: more thrust
    assert thrust_lbf(auto, 16000.0, 200.0, 1240.0, 1250.0) == 16000.0 - 200.0 * 10.0
    assert thrust_lbf(auto, 16000.0, 200.0, 1240.0, 1400.0) == 0.0  # 16000 - 32000: clipped


def test_loss_of_control_names_the_first_failing_test_in_order(flown):
    """Each test of envelope.loss_code on a state failing it and every later one (so the order shows)."""
    plant, tp = flown
    (a_lo, a_hi), (b_lo, b_hi) = plant.aero.alpha_range_deg, plant.aero.beta_range_deg
    lim = (a_lo, a_hi, b_lo, b_hi, 2.0)
    x = tp.state()
    assert envelope.loss_code(x, *lim) == envelope.HEALTHY
    failing = [
        (X.h_ft, -1.0, envelope.V_OR_H_OUT),
        (X.V_fps, 0.0, envelope.V_OR_H_OUT),
        (X.r_rps, -2.5, envelope.RATE_OUT),
        (X.beta_rad, np.radians(b_hi + 1.0), envelope.BETA_OUT),
        (X.alpha_rad, np.radians(a_lo - 1.0), envelope.ALPHA_OUT),
        (X.act_rate_dps + 3, np.nan, envelope.NON_FINITE),
    ]
    for i, value, code in failing:
        x[i] = value
        assert envelope.loss_code(x, *lim) == code, (i, value)
    y = tp.state()
    y[X.h_ft] = 0.0  # on the ground, not below it
    y[X.p_rps] = 2.0  # at the limit, not beyond it
    assert envelope.loss_code(y, *lim) == envelope.HEALTHY
