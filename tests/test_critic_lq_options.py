"""The critic's options on an LQ plant shaped like the surrogate: each reaches the discounted Riccati solution.

Plant (tests/critic_lq.py: surrogate_rate_plant): x = (p, q, r) rad/s, x_dot = A x + G u, A the airframe's rate
block at the paper's trim, G the controller's G_delta there (roll and pitch control power about 100x yaw's),
11 inputs in deg from trim, Q = 5 I, R = I, k = 1 (icelab.config.ADPConfig), quadratic basis, policy
u = -1/2 R^-1 G^T grad V. Excitation: known sines on the rate axes (PROBE_RPS2), a disturbance outside the
actuators; Y and Lambda use the model (no probe), as in the ADP loop. Start: 1.1x or 0.9x the solution.
Source of truth: scipy's Riccati solution (critic_lq.riccati_weights); error per weight on its own scale
(critic_lq.weight_error). TOL: measured 4e-7 .. 9e-6 after 10 s (the tail decays with the filter's memory).

- delta_bar with a bias neuron: a constant running cost c = delta_bar^T R delta_bar adds
  int_0^inf e^{-v t} c dt = c / v to the value, so W_bias -> c / v, and the policy, which sees grad V only, is
  the Riccati one. Y_bias = -v: the fixed point is c - v W_bias = 0 (held to rounding when started there).
  v != 1 here, so c / v is not c.
- regressor_input: on an LQ plant without limits `applied` (u clipped by a box that is never reached) is `policy`
  bit for bit. `position` (an instantaneous actuator: the position is the previous command sent) lags by a step;
  the Bellman residual is stationary in delta at the policy's delta, so the lag moves the fixed point only at
  second order in the one-step change of u (POSITION_TOL, 3x the measured 6e-4).
- K_scaling: K = 500 x icelab.control.adp.gain_scale(mode, bandwidth-rule W0, printed W0): the fixed point
  -P^-1 Q does not depend on K, the path does.
"""

from __future__ import annotations

import numpy as np
import pytest
from critic_lq import (
    PRINTED_W0,
    axis_probe,
    learn_steps,
    riccati_weights,
    surrogate_rate_plant,
    weight_error,
    with_bias,
)

from icelab.choices import K_SCALINGS, REGRESSOR_INPUTS
from icelab.control import critic as C
from icelab.control.adp import bandwidth_weights, gain_scale

PROBE_RPS2 = np.array([10.0, 10.0, 3.0])
T_S = 10.0
K_PAPER = 500.0
TOL = 1e-4
POSITION_TOL = 2e-3
DELTA_BAR = 2.0  # deg on every effector; 5.6 from 1.1x the solution diverges (docs/interpretation.md, the basin)


@pytest.fixture(scope="module")
def plant():
    return surrogate_rate_plant()


def _run(pl, W0, K, v=None, T=T_S, **options):
    """-> the list of steps (tests/critic_lq.py: Step)."""
    v = pl.v_per_s if v is None else v
    probe = axis_probe(PROBE_RPS2)
    return list(learn_steps(pl.A, pl.B, pl.Qz, pl.R, v, W0, K, pl.k_per_s, T, np.zeros(3), probe, **options))


@pytest.mark.parametrize(("start", "v"), [(1.1, 0.5), (0.9, 2.0)])
def test_delta_bar_with_a_bias_neuron_reaches_riccati_and_c_over_v(plant, start, v):
    m = plant.B.shape[1]
    delta_bar = np.full(m, DELTA_BAR)
    c = float(delta_bar @ plant.R @ delta_bar)
    W_star = riccati_weights(plant.A, plant.B, plant.Qz, plant.R, v)
    basis = with_bias(C.quadratic_basis(3))
    end = _run(plant, start * np.append(W_star, c / v), K_PAPER, v, basis=basis, delta_bar=delta_bar)[-1].critic
    assert np.all(weight_error(end.W, W_star, 3) < TOL), weight_error(end.W, W_star, 3)
    assert end.W[-1] == pytest.approx(c / v, rel=TOL)


@pytest.mark.parametrize("v", [0.5, 2.0])
def test_riccati_and_c_over_v_is_a_fixed_point_to_rounding(plant, v):
    """Started on (W*, c / v) the weights stay there (1e-9; measured 1e-10), every sample's residual being 0."""
    delta_bar = np.full(plant.B.shape[1], DELTA_BAR)
    c = float(delta_bar @ plant.R @ delta_bar)
    W_star = riccati_weights(plant.A, plant.B, plant.Qz, plant.R, v)
    W0 = np.append(W_star, c / v)
    steps = _run(plant, W0, K_PAPER, v, T=2.0, basis=with_bias(C.quadratic_basis(3)), delta_bar=delta_bar)
    W = np.array([s.critic.W for s in steps])
    assert np.abs(W[:, [0, 1, 2, 6]] / W0[[0, 1, 2, 6]] - 1).max() < 1e-9
    assert max(weight_error(w, W_star, 3).max() for w in W) < 1e-9


def test_regressor_inputs_reduce_to_the_policys_delta_without_limits(plant):
    W_star = riccati_weights(plant.A, plant.B, plant.Qz, plant.R, plant.v_per_s)
    box = (-90.0, 90.0)
    runs = {ri: _run(plant, 1.1 * W_star, K_PAPER, regressor_input=ri, box=box) for ri in REGRESSOR_INPUTS}
    assert max(np.abs(s.sent).max() for s in runs["applied"]) < 0.5 * box[1]  # the box is never reached
    W = {ri: np.array([s.critic.W for s in steps]) for ri, steps in runs.items()}
    np.testing.assert_array_equal(W["applied"], W["policy"])
    err = {ri: weight_error(w[-1], W_star, 3) for ri, w in W.items()}
    assert np.all(err["policy"] < TOL), err
    assert np.all(err["position"] < POSITION_TOL), err
    assert np.abs(W["position"][-1] - W["policy"][-1]).max() > 1e-6  # the lag is there


def test_K_scalings_share_the_fixed_point_not_the_path(plant):
    W_star = riccati_weights(plant.A, plant.B, plant.Qz, plant.R, plant.v_per_s)
    basis = C.quadratic_basis(3)
    W0_eff = np.append(bandwidth_weights(10.0, plant.B, np.diag(plant.R)), np.zeros(3))
    gains = {
        k: K_PAPER * gain_scale(k, W0_eff, np.append(PRINTED_W0, np.zeros(3)), basis.exponents) for k in K_SCALINGS
    }
    assert len({tuple(np.round(g, 9)) for g in gains.values()}) == 3
    runs = {k: _run(plant, 1.1 * W_star, K) for k, K in gains.items()}
    end = {k: weight_error(steps[-1].critic.W, W_star, 3) for k, steps in runs.items()}
    assert all(np.all(e < TOL) for e in end.values()), end
    at_2s = {k: weight_error(steps[199].critic.W, W_star, 3).max() for k, steps in runs.items()}
    assert at_2s["roll"] > 10 * at_2s["none"], at_2s  # K_eff 2.25 against 500: a slower path to the same point
