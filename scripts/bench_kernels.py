"""Per-step cost split for scripts/bench.py: plant derivative, aero lookup and controller, both engines.

Each piece is timed on its own over states near trim, best of several repeats (in a compiled loop for the
fast engine), and so is the whole step (a 50 s fast / 5 s reference sim1 ADP run, best of 5 / 2); the
controller time is the run's own mean ctrl_time_us. `other` is what the step costs beyond the
pieces (RK4 bookkeeping, the row, the Python loop for the reference engine).
"""

from __future__ import annotations

import time

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import evaluate, njit
from icelab.config import Config
from icelab.control import critic
from icelab.dynamics.plant import moment_model, plant_derivative
from icelab.fast import control_nb, plant_nb
from icelab.fast.aero_values import fast_args
from icelab.fast.loop_nb import fast_loop, fast_run, kernel_inputs
from icelab.sim.loop import setup_run, simulate
from icelab.units import RAD2DEG

N_CALLS = 20000
X = layout.STATE.at
Q = X.q_rps


@njit(cache=False)  # calls icelab.fast kernels: a disk cache here would go stale with them
def _plant_loop(n, x0, u, thrust, d, prm, ak, C, Jc, Fv, Mb, out):
    x = x0.copy()
    acc = 0.0
    for i in range(n):
        x[Q] = x0[Q] + 1e-9 * (i % 97)
        plant_nb.plant_deriv_nb(x, u, thrust, d, prm, ak, C, Jc, Fv, Mb, out)
        acc += out[Q]
    return acc


@njit(cache=False)  # calls icelab.fast kernels: a disk cache here would go stale with them
def _aero_loop(n, x0, ak, C, Jc):
    acc = 0.0
    for i in range(n):
        evaluate(
            x0[X.alpha_rad] * RAD2DEG + 1e-7 * (i % 97),
            x0[X.beta_rad] * RAD2DEG,
            x0[X.act_pos_deg : X.act_pos_deg + schema.N_EFF],
            1e-4,
            1e-4,
            1e-4,
            ak[0],
            ak[1],
            ak[2],
            ak[3],
            ak[4],
            ak[5],
            ak[6],
            ak[7],
            ak[8],
            ak[9],
            ak[10],
            C,
            Jc,
        )
        acc += C[0]
    return acc


def _best_us(fn, n, repeats=5) -> float:
    fn(10)
    best = min(_timed(fn, n) for _ in range(repeats))
    return best / n * 1e6


def _timed(fn, n) -> float:
    """CPU seconds of fn(n) (the kernels are single-threaded: on a shared machine this leaves out preemption)."""
    t0 = time.process_time()
    fn(n)
    return time.process_time() - t0


@njit(cache=False)  # calls icelab.fast kernels: a disk cache here would go stale with them
def _values_loop(n, x0, prm, ak, C, Jc):
    acc = 0.0
    for i in range(n):
        x0[Q] = 1e-9 * (i % 97)
        plant_nb.aero_nb(x0, prm, ak, C, Jc, False)
        acc += C[0]
    return acc


@njit(cache=False)
def _moment_loop(n, x0, prm, ak, C, Jc, g2, G):
    acc = 0.0
    for i in range(n):
        x0[Q] = 1e-9 * (i % 97)
        control_nb.moment_model_nb(x0, prm, ak, C, Jc, g2, G, False)
        acc += g2[0]
    return acc


@njit(cache=False)
def _critic_loop(n, cs0, Y, cp, S, qm, c1, sk):
    cs, y, r = cs0.copy(), np.empty_like(qm), np.empty_like(qm)
    for _ in range(n):
        cs[:] = cs0
        Y[0] += 1e-12
        nw = Y.shape[0]
        P = cs[control_nb.CS.P : control_nb.CS.P + nw * nw].reshape((nw, nw))
        Q, W = cs[control_nb.CS.Q : control_nb.CS.Q + nw], cs[control_nb.CS.W : control_nb.CS.W + nw]
        K = cs[control_nb.CS.K : control_nb.CS.K + nw]
        critic.critic_update(
            P, Q, W, K, Y, 1.0, cp[control_nb.CPA.k_filter_per_s], cp[control_nb.CPA.h_s], S, qm, c1, sk, y, r
        )
    return cs[0]


@njit(cache=False)
def _lambda_loop(n, cs, nw):
    acc = 0.0
    for _ in range(n):
        cs[control_nb.CS.P] += 1e-12
        acc += critic.lambda_min_sym(cs[control_nb.CS.P : control_nb.CS.P + nw * nw].reshape((nw, nw)))
    return acc


@njit(cache=False)
def _ctrl_loop(n, x, xdot, x1c, x1cd, cs0, ctrl, prm, C, Jc, learn, u, sig, wk, x2c):
    """The controller section of a step (as timed by ctrl_time_us), from the controller state cs0."""
    cs = cs0.copy()
    for i in range(n):
        cs[:] = cs0
        cs[control_nb.CS.step] = cs0[control_nb.CS.step] + i  # lambda_min every N-th call, as in a run
        control_nb.rate_command_nb(x, xdot, x1c, x1cd, ctrl.cp, x2c)
        if ctrl.kind == control_nb.KIND_INDIPI:
            control_nb.indipi_step_nb(cs, x, xdot, x2c, ctrl.cp, prm, ctrl.ak, C, Jc, ctrl.shared, u)
        else:
            control_nb.adp_step_nb(cs, x, x2c, ctrl.cp, ctrl.E, prm, ctrl.ak, C, Jc, ctrl.shared, learn, u, sig, wk)
    return u[0]


def kernel_split(controller: str = "adp", duration_s: float = 50.0, repeats: int = 5) -> dict:
    """What one step of the fast kernel costs (us), in parts that add up to `step_total`, for a sim1 run.

    Parts timed on their own in compiled loops (best of `repeats`, cache-hot, at the run's last state):
    `plant_lookup` the plant model's four evaluations (values only; with matched models the measurement's
    carries the controller's Jacobian), `plant_rest` the rest of the four plant derivatives (forces, EOM,
    actuators); the controller section (`controller` in per_call, what ctrl_time_us times) split into
    `ctrl_lookup` its own model's lookup with the Jacobian (0 when it shares the plant's), `ctrl_critic` the
    exact critic step (an eigen-decomposition of the 7x7), `ctrl_lambda_min` lambda_min(P) for the record and
    `ctrl_rest` (NDI, policy, regressor, allocation, scratch); `other` = step_total - all of these (RK4 stages,
    the record, the loss test, the cycle counter). CPU time, so a loaded machine inflates less than wall time.
    """
    cfg = Config()  # sim1 as scripts/bench.py builds it: cubic plant, linear controller model, no disturbance
    cfg.experiment, cfg.controller.name, cfg.sim.duration_s = "sim1", controller, duration_s
    s = setup_run(cfg)
    run, plant, ctrl, _ = kernel_inputs(s)
    rows, k_end, _, _ = fast_loop(s)
    step = min(_timed(lambda _n: fast_loop(s), 0) for _ in range(repeats)) / k_end * 1e6
    ctrl_mean = float(np.mean(rows[:k_end, schema.TIMESERIES_COLUMNS.index("ctrl_time_us")]))
    x0, u, d = s.x0.copy(), s.x0[schema.ACT_POS].copy(), np.zeros(3)
    C, Jc, Fv, Mb, out = np.zeros(6), np.zeros((6, 11)), np.zeros(3), np.zeros(3), np.zeros(schema.N_STATE)
    g2, G = np.zeros(3), np.zeros((3, schema.N_EFF))
    best = lambda fn: _best_us(fn, N_CALLS, repeats)  # noqa: E731
    deriv = best(lambda n: _plant_loop(n, x0, u, s.tp.thrust_lbf, d, plant.prm, plant.ak, C, Jc, Fv, Mb, out))
    values = best(lambda n: _values_loop(n, x0.copy(), plant.prm, plant.ak, C, Jc))
    jac = best(lambda n: _moment_loop(n, x0.copy(), plant.prm, ctrl.ak, C, Jc, g2, G))
    parts = {"plant_lookup": 4 * values, "plant_rest": 4 * (deriv - values)}
    if ctrl.shared:  # the measurement's lookup is the Jacobian one, the controller's is free
        parts["plant_lookup"] += jac - values
        parts["ctrl_lookup"] = 0.0
    else:
        parts["ctrl_lookup"] = jac
    critic = lam = 0.0
    if ctrl.kind != control_nb.KIND_INDIPI:
        cs = fast_run(s)[4]
        nw = ctrl.E.shape[0]
        S, qm, c1, sk, Y = np.zeros((nw, nw)), np.zeros(nw), np.zeros(nw), np.zeros(nw), np.full(nw, 0.1)
        lam = best(lambda n: _lambda_loop(n, cs.copy(), nw)) / s.ctrl.prm.lambda_min_every_steps  # amortised
        if ctrl.kind == control_nb.KIND_ADP and s.ctrl.prm.learn:
            critic = best(lambda n: _critic_loop(n, cs, Y, ctrl.cp, S, qm, c1, sk))
        else:
            lam = 0.0  # lambda_min(P) is computed once when P does not change
    parts |= {"ctrl_critic": critic, "ctrl_lambda_min": lam}
    cs_end = fast_run(s)[4]
    xdot, x2c, sig = np.zeros(schema.N_STATE), np.zeros(3), np.full(layout.SIGNALS.size, np.nan)
    plant_nb.plant_deriv_nb(x0, u, s.tp.thrust_lbf, d, plant.prm, plant.ak, C, Jc, Fv, Mb, xdot, ctrl.shared)
    wk, learn = control_nb.adp_work_nb(ctrl.E.shape[0]), ctrl.kind == control_nb.KIND_ADP and s.ctrl.prm.learn
    x1c, x1cd = np.ascontiguousarray(s.x1_c[0]), np.ascontiguousarray(s.x1_c_dot[0])
    ctrl_us = best(lambda n: _ctrl_loop(n, x0, xdot, x1c, x1cd, cs_end, ctrl, plant.prm, C, Jc, learn, u, sig, wk, x2c))
    parts["ctrl_rest"] = ctrl_us - parts["ctrl_lookup"] - critic - lam
    parts["other"] = step - parts["plant_lookup"] - parts["plant_rest"] - ctrl_us
    return {
        "controller": controller,
        "sim_s": duration_s,
        "step_total": step,
        "ctrl_time_us_mean": ctrl_mean,
        "parts": parts,
        "per_call": {
            "plant_derivative": deriv,
            "plant_values_lookup": values,
            "jacobian_lookup": jac,
            "controller": ctrl_us,
        },
        "note": "us per step; parts add up to step_total (other is the remainder); best of repeats, cache-hot",
    }


def fast_split(cfg) -> dict:
    s = setup_run(cfg)
    x0, u, d = s.x0.copy(), s.x0[schema.ACT_POS].copy(), np.zeros(3)
    prm = plant_nb.pack_plant(s.plant)
    C, Jc, Fv, Mb, out = np.zeros(6), np.zeros((6, 11)), np.zeros(3), np.zeros(3), np.zeros(schema.N_STATE)
    akp, akc = fast_args(s.plant.aero), fast_args(s.ctrl.prm.aero)
    g2, G = np.zeros(3), np.zeros((3, schema.N_EFF))
    deriv = _best_us(lambda n: _plant_loop(n, x0, u, s.tp.thrust_lbf, d, prm, akp, C, Jc, Fv, Mb, out), N_CALLS)
    aero_p = _best_us(lambda n: _values_loop(n, x0.copy(), prm, akp, C, Jc), N_CALLS)  # values only (RK4)
    aero_c = _best_us(lambda n: _moment_loop(n, x0.copy(), prm, akc, C, Jc, g2, G), N_CALLS)  # with the Jacobian
    rows, k_end, _, _ = fast_loop(s)
    step = min(_timed(lambda _n: fast_loop(s), 0) for _ in range(5)) / k_end * 1e6  # best of 5, as the pieces
    ctrl = float(np.mean(rows[:k_end, schema.TIMESERIES_COLUMNS.index("ctrl_time_us")]))
    return _split(
        step,
        4 * deriv,
        4 * aero_p + aero_c,
        ctrl,
        "4 plant derivatives (RK4; k1 reuses the measurement), plant lookups without the Jacobian",
        (deriv, aero_p, aero_c),
    )


def _split(step, plant, aero, ctrl, note, per_call) -> dict:
    """per_call: (plant derivative, plant aero lookup, controller aero lookup), us per call."""
    return {
        "plant_deriv_call": per_call[0],
        "plant_aero_call": per_call[1],
        "ctrl_aero_call": per_call[2],
        "step_total": step,
        "plant": plant,
        "aero_lookup": aero,
        "controller": ctrl,
        "other": step - plant - ctrl,
        "note": note + "; controller includes its own aero lookup",
    }


def reference_split(cfg) -> dict:
    cfg.sim.engine, cfg.sim.duration_s = "reference", 5.0
    s = setup_run(cfg)
    x, u, d, thrust = s.x0, s.x0[12:23].copy(), np.zeros(3), s.tp.thrust_lbf
    deriv = _best_us(lambda n: [plant_derivative(x, u, thrust, d, s.plant) for _ in range(n)], 2000)
    aero_p = _best_us(lambda n: [s.plant.aero.coefficients(3.7, 0.0, u) for _ in range(n)], 2000)
    aero_c = _best_us(lambda n: [moment_model(x, u, s.ctrl.prm.aero, s.plant) for _ in range(n)], 2000)
    r = simulate(cfg)
    step = min(_timed(lambda _n: simulate(cfg), 0) for _ in range(2)) / len(r.t) * 1e6
    ctrl = float(np.mean(r["ctrl_time_us"]))
    return _split(
        step,
        5 * deriv,
        5 * aero_p + aero_c,
        ctrl,
        "5 plant derivatives (measurement, k1's actuators, k2-k4), the record's forces_moments aside",
        (deriv, aero_p, aero_c),
    )


if __name__ == "__main__":
    import json

    print(json.dumps({c: kernel_split(c) for c in ("adp", "indipi", "proportional")}, indent=1))
