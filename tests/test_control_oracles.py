"""The controllers' compiled laws (icelab.control: ndi.rate_command_into, adp.adp_law, the allocators of
icelab.control.allocation), the ones both engines fly, against numpy oracles written apart from them
(tests/oracles.py): eq. (14) solved with icelab.aircraft.kinematics' g1 and f1; one ADP step (first and
started) from its equations with the critic oracle; the redistributed pseudo-inverse with numpy's pinv; the
pseudo-inverse allocator, its SVD fallback included, with numpy's pinv. The weighted least squares allocator
is held to scipy's bounded least squares and a brute force over active sets in tests/test_allocation.py.
Tolerances: 1e-12 of each quantity's scale (closed forms against LAPACK solves, summation order), 1e-10 deg
for the allocators (pseudo-inverses of 3 x m matrices of condition up to ~1e2)."""

from __future__ import annotations

import dataclasses

import numpy as np
import oracles
import pytest
from cfg_helpers import make_cfg

from icelab import layout
from icelab.control import adp as A
from icelab.control.allocation import pinv_allocate, rpi_allocate
from icelab.control.base import Measurement, Reference
from icelab.control.ndi import NDIParams, rate_command
from icelab.dynamics.plant import dynamic_pressure_psf, moment_model, plant_derivative
from icelab.sim.loop import setup_run

X, CS = layout.X, layout.CTRL_STATE.at
POS = slice(X.act_pos_deg, X.act_pos_deg + 11)


def _states(rng, n, x0):
    for _ in range(n):
        x = x0.copy()
        x[X.alpha_rad] += rng.uniform(-0.2, 0.3)
        x[X.beta_rad] = rng.uniform(-0.1, 0.1)
        x[X.mu_rad] = rng.uniform(-1.0, 1.0)
        x[X.gamma_rad] = rng.uniform(-0.3, 0.3)
        x[layout.PQR] = rng.normal(size=3) * 0.2
        xdot = np.zeros_like(x)
        xdot[X.chi_rad], xdot[X.gamma_rad] = rng.normal(size=2) * 0.1
        yield x, xdot


def _setup(**over):
    return setup_run(make_cfg("adp", 0.1, **{"interpolation.controller": "cubic", **over}))


def test_rate_command_is_eq14_solved_by_numpy():
    s, rng = _setup(), np.random.default_rng(1)
    for x, xdot in _states(rng, 200, s.x0):
        K1, x1c, x1cd = rng.uniform(0.5, 5, 3), rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.1
        got = rate_command(NDIParams(K1), Measurement(x, xdot, 0.0), Reference(x1c, x1cd))
        want = oracles.rate_command(K1, x, xdot, x1c, x1cd)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()))


def _law(ctrl, cs, x, x2_c, g2, G):
    u, sig = np.empty(G.shape[1]), np.full(layout.SIGNALS.size, np.nan)
    A.adp_law(cs, x, x2_c, g2, G, dynamic_pressure_psf(x), ctrl.cp, ctrl.E, ctrl.plant_prm, ctrl.prm.learn, u, sig,
              A.adp_work(ctrl.E.shape[0], G.shape[1]))  # fmt: skip
    return u, sig


def _started(ctrl, rng, x, W0):
    """A started state (x2_d, P, Q, W, K) with random filter and weights, and its cs."""
    nw = ctrl.E.shape[0]
    P = np.zeros((nw, nw))
    for _ in range(10):
        y = rng.normal(size=nw)
        P = 0.9 * P + 0.05 * np.outer(y, y)
    st = (x[layout.PQR] - rng.normal(size=3) * 0.05, P, rng.normal(size=nw), W0 * rng.uniform(0.5, 2, nw),
          np.full(nw, 500.0))  # fmt: skip
    cs = ctrl.reset().cs
    cs[CS.x2_d_rps : CS.x2_d_rps + 3], cs[CS.P : CS.P + nw * nw] = st[0], P.ravel()
    cs[CS.Q : CS.Q + nw], cs[CS.W : CS.W + nw], cs[CS.K : CS.K + nw] = st[2], st[3], st[4]
    cs[CS.started] = 1.0
    return st, cs


@pytest.mark.parametrize("origin", ["trim", "zero"])  # zero: e0 from the trim moment (a least-squares solve)
def test_adp_step_is_its_equations_by_numpy(origin):
    """From the first step (W0 by the bandwidth rule, x2_d from e0) and from random started states."""
    s = _setup(**{"controller.adp.delta_origin": origin})
    ctrl, prm, rng = s.ctrl, s.ctrl.prm, np.random.default_rng(2)
    nw, V = ctrl.E.shape[0], layout.CTRL_STATE.view
    frozen = A.ADPController(dataclasses.replace(prm, learn=False))
    tol = lambda v: 1e-12 * max(1.0, np.abs(v).max())  # noqa: E731
    for x, _ in _states(rng, 20, s.x0):
        x[POS] = s.tp.delta + rng.uniform(-1, 1, 11)
        x2_c = x[layout.PQR] + rng.normal(size=3) * 0.1
        g2, G = moment_model(x, x[POS], prm.aero, prm.plant)
        cs = frozen.reset().cs  # the first step's W0 and x2_d, before the critic moves W
        _law(frozen, cs, x, x2_c, g2, G)
        W0, x2_d0 = oracles.adp_first(prm, x, G)
        np.testing.assert_allclose(V(cs)["W"][:nw], W0, rtol=1e-12)
        x2_d0_law = V(cs)["x2_d_rps"] - prm.critic.h_s * prm.lam_per_s * (x2_c - x[layout.PQR])
        np.testing.assert_allclose(x2_d0_law, x2_d0, rtol=0, atol=1e-12)
        st, cs = _started(ctrl, rng, x, W0)
        u, sig = _law(ctrl, cs, x, x2_c, g2, G)
        cmd, e, e_dot, Lam, (x2_d1, P1, Q1, W1) = oracles.adp_step(prm, st, x, x2_c, g2, G, prm.plant)
        np.testing.assert_allclose(u, cmd, rtol=0, atol=tol(cmd))
        np.testing.assert_allclose(sig[A.SIG_E : A.SIG_E + 3], e, rtol=0, atol=tol(e))
        np.testing.assert_allclose(sig[A.SIG_EDM : A.SIG_EDM + 3], e_dot, rtol=0, atol=tol(e_dot))
        assert sig[layout.SIG.Lambda_cost] == pytest.approx(Lam, rel=1e-12)
        v = V(cs)
        np.testing.assert_allclose(v["x2_d_rps"], x2_d1, rtol=0, atol=tol(x2_d1))
        np.testing.assert_allclose(v["Q"][:nw], Q1, rtol=0, atol=tol(Q1))
        np.testing.assert_allclose(v["W"][:nw], W1, rtol=0, atol=tol(W1))
        np.testing.assert_allclose(v["P"][: nw * nw].reshape(nw, nw), P1, rtol=0, atol=tol(P1))


def test_the_readable_adp_controller_steps_the_law():
    """ADPController.step (the reference engine's) is adp_law on its own measurement, state and info."""
    s, rng = _setup(), np.random.default_rng(3)
    ctrl = s.ctrl
    st = ctrl.reset()
    for x, _ in _states(rng, 5, s.x0):
        xdot = plant_derivative(x, x[POS], s.tp.thrust_lbf, np.zeros(3), s.plant)
        ref = Reference(rng.normal(size=3) * 0.2, np.zeros(3))
        u, st1, info = ctrl.step(st, 0.0, Measurement(x, xdot, s.tp.thrust_lbf), ref)
        x2_c = oracles.rate_command(ctrl.prm.ndi.K1_per_s, x, xdot, *ref)
        g2, G = moment_model(x, x[POS], ctrl.prm.aero, ctrl.prm.plant)
        cs = st.cs.copy()
        u_law, sig = _law(ctrl, cs, x, x2_c, g2, G)
        np.testing.assert_allclose(u, u_law, rtol=0, atol=1e-12 * np.abs(u).max())
        np.testing.assert_allclose(st1.critic.W, cs[CS.W : CS.W + ctrl.E.shape[0]], rtol=1e-12)
        assert info["Lambda_cost"] == pytest.approx(sig[layout.SIG.Lambda_cost], rel=1e-12)
        np.testing.assert_allclose([info["W1"], info["W7"]], cs[[CS.W, CS.W + 6]], rtol=1e-12)
        st = st1


def _problem(rng, m):
    B = rng.normal(size=(3, m)) * np.array([[1.0], [0.7], [0.3]])
    delta0 = rng.uniform(-2, 2, m)
    half = rng.uniform(0.1, 1.5, m)
    return B, rng.normal(0, 1.5, 3), delta0, (delta0 - half, delta0 + half), rng.uniform(0.2, 5.0, m)


@pytest.mark.parametrize("m", [4, 6, 11])
def test_rpi_is_the_numpy_redistribution(m):
    rng, n_fixed = np.random.default_rng(m), 0
    for _ in range(50):
        B, d_nu, delta0, box, R = _problem(rng, m)
        got, want = rpi_allocate(B, d_nu, delta0, box, R), oracles.rpi_allocate(B, d_nu, delta0, box, R)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)
        n_fixed += int(np.any((got == box[0]) | (got == box[1])))
    assert n_fixed >= 10  # the redistribution is exercised, not only the first pseudo-inverse


def test_pinv_allocator_is_numpy_pinv_also_rank_deficient():
    """The closed form (full row rank) and the SVD fallback (rank 2) alike, with the final clip."""
    rng = np.random.default_rng(5)
    for rank2 in (False, True):
        for _ in range(30):
            B, d_nu, delta0, box, _ = _problem(rng, 11)
            if rank2:
                B[2] = 2.0 * B[0]  # the closed form declines, the SVD drops the zero singular value
            want = np.clip(delta0 + np.linalg.pinv(B, rcond=1e-10) @ d_nu, *box)
            np.testing.assert_allclose(pinv_allocate(B, d_nu, delta0, box), want, rtol=0, atol=1e-10)
