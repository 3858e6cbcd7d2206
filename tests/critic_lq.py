"""LQ problems for the critic (icelab.control.critic): the discounted Riccati solution and an online learner.

Source of truth: the discounted Riccati solution, scipy.linalg.solve_continuous_are(A - v/2 I, B, Q, R), read as
quadratic-basis weights [P11, ..., Pnn, 2 P12, 2 P13, ...]. The learner runs the critic on x_dot = A x + B u + d
(exact zero-order hold), with the options of the ADP rate loop (icelab.control.adp) reduced to an LQ plant:
delta_bar in Lambda, a bias neuron (a constant activation), a per-weight K, and the delta of Y and Lambda
(`regressor_input`): the policy's own u, the command sent (u clipped to a box) or the actuator position (an
instantaneous actuator holds the previous command sent). The probe d is a disturbance outside the actuator.
Used by tests/test_critic_riccati.py, tests/test_critic_lq_options.py and scripts/critic_basin.py.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import NamedTuple

import numpy as np
import scipy.linalg as sl

from icelab.control import critic as C

DT = 0.01
SURROGATE_R, SURROGATE_Q, SURROGATE_V, SURROGATE_K = 1.0, 5.0, 1.0, 1.0  # icelab.config.ADPConfig: R, Q, v, k
PRINTED_W0 = np.array([1000.0, 1000.0, 1500.0])  # the paper's W0[0:3] (icelab.config.ADPConfig.W0)


def riccati_weights(A, B, Qz, R, v):
    P = sl.solve_continuous_are(A - 0.5 * v * np.eye(len(A)), B, Qz, R)
    n = len(A)
    return np.array([P[i, i] for i in range(n)] + [2 * P[i, j] for i in range(n) for j in range(i + 1, n)])


def weight_error(W: np.ndarray, W_star: np.ndarray, n: int) -> np.ndarray:
    """|W - W*| of the quadratic weights, each on its own scale: P*_ii for P_ii, 2 sqrt(P*_ii P*_jj) for 2 P_ij."""
    d = W_star[:n]
    scale = np.concatenate([d, [2 * np.sqrt(d[i] * d[j]) for i in range(n) for j in range(i + 1, n)]])
    return np.abs(np.asarray(W)[: len(scale)] - W_star) / scale


def with_bias(basis: C.PolynomialBasis) -> C.PolynomialBasis:
    """The basis with a constant activation appended (controller.adp.bias_neuron's rule)."""
    return C.PolynomialBasis(np.vstack([basis.exponents, np.zeros((1, basis.n_vars), dtype=int)]))


def sine_probe(B: np.ndarray, amp: float) -> Callable[[float], np.ndarray]:
    """d(t) = B amp sum_j sin(f_ij t): a known excitation on the plant input, for up to two inputs."""
    freqs = np.array([[1.3, 3.7, 7.1], [2.1, 0.9, 5.3]])[: B.shape[1]]
    return lambda t: B @ (amp * np.sin(freqs * t).sum(axis=1))


def axis_probe(amp_rps2: np.ndarray) -> Callable[[float], np.ndarray]:
    """d(t) on each state (rad/s^2 on a rate axis): amp_i sum_j sin(f_ij t), incommensurate frequencies."""
    freqs = np.array([[1.3, 3.7, 7.1], [2.1, 0.9, 5.3], [1.7, 4.3, 6.1]])[: len(amp_rps2)]
    return lambda t: np.asarray(amp_rps2) * np.sin(freqs * t).sum(axis=1)


class Step(NamedTuple):
    t_s: float  # after the step
    x: np.ndarray  # after the step
    sent: np.ndarray  # the command sent during the step
    critic: C.CriticState
    W_dot: np.ndarray


def learn_steps(
    A, B, Qz, R, v, W0, K, k, T, x0, probe, *, basis=None, delta_bar=None, regressor_input="policy", box=None
) -> Iterator[Step]:
    """Closed loop, policy from the current W (eq. 29), Y from the model under the regressor input's delta.

    K: scalar or per weight. box: (lo, hi) of the command sent. probe: t -> d (n,), added to x_dot.
    """
    n, m = B.shape
    basis = basis or C.quadratic_basis(n)
    l = basis.n_features
    prm = C.CriticParams(k_per_s=k, K_diag=np.broadcast_to(np.asarray(K, dtype=float), (l,)).copy(), h_s=DT)
    st = C.critic_init(np.asarray(W0, dtype=float))
    Md = sl.expm(np.block([[A, B, np.eye(n)], [np.zeros((m + n, 2 * n + m))]]) * DT)  # exact zero-order hold
    Phi, Gam, Gam_d = Md[:n, :n], Md[:n, n : n + m], Md[:n, n + m :]
    R_inv = np.linalg.inv(R)
    delta_bar = np.zeros(m) if delta_bar is None else np.asarray(delta_bar, dtype=float)
    x, pos = np.asarray(x0, dtype=float), np.zeros(m)  # the actuators start at rest (u = 0)
    for i in range(int(round(T / DT))):
        u = C.policy(basis, x, st.W, B, R_inv)
        sent = u if box is None else np.clip(u, box[0], box[1])
        delta_in = {"policy": u, "applied": sent, "position": pos}[regressor_input]
        Y = C.regressor(basis, x, A @ x + B @ delta_in, v)
        Lam = C.running_cost(x, Qz, delta_in, R, delta_bar)
        st, W_dot = C.critic_step(st, Y, Lam, prm)
        x = Phi @ x + Gam @ sent + Gam_d @ probe(i * DT)
        pos = sent
        yield Step((i + 1) * DT, x, sent, st, W_dot)


def learn_online(A, B, Qz, R, v, W0, K, k, T, x0, probe, **options):
    """The last step of learn_steps, every weight finite on the way: -> (critic state, W_dot)."""
    for s in learn_steps(A, B, Qz, R, v, W0, K, k, T, x0, probe, **options):
        assert np.all(np.isfinite(s.critic.W)), s.t_s
    return s.critic, s.W_dot


class RatePlant(NamedTuple):
    """The surrogate's rate loop as an LQ plant: x = (p, q, r) rad/s, u = 11 deflections in deg from trim."""

    A: np.ndarray  # the (p, q, r) block of the airframe's Jacobian at trim, 1/s
    B: np.ndarray  # G_delta of the controller's model at trim, rad/s^2 per deg
    Qz: np.ndarray
    R: np.ndarray
    v_per_s: float
    k_per_s: float


def surrogate_rate_plant() -> RatePlant:
    """From icelab's own model at the paper's trim (roll and pitch control power about 100x yaw's)."""
    from icelab.config import Config
    from icelab.dynamics.linearize import LIN_STATES, linearize
    from icelab.dynamics.plant import moment_model
    from icelab.sim.setup import build_plant, trim_plant

    cfg = Config()
    plant, ctrl_aero = build_plant(cfg)
    tp = trim_plant(plant, cfg)
    rates = [LIN_STATES.index(i) for i in (6, 7, 8)]
    A = linearize(plant, tp)[np.ix_(rates, rates)]
    G = moment_model(tp.state(), tp.delta, ctrl_aero, plant)[1]
    m = G.shape[1]
    return RatePlant(A, G, SURROGATE_Q * np.eye(3), SURROGATE_R * np.eye(m), SURROGATE_V, SURROGATE_K)
