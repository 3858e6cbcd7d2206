"""The fast engine: the whole closed loop of icelab.sim.loop as one compiled kernel (`sim.engine: fast`).

Per step, as in the reference loop: the plant derivative at x (the measurement, and k1's rigid part), the
controller, the row, RK4 with k1 reused, then the divergence test of `loss_of_control` (a reason code; the
message is formatted by the reference function from the returned state). Commands are the reference arrays;
the disturbance is tabulated at t, t + dt/2 and t + dt of every step before the run.

ctrl_time_us is measured per step inside the kernel with the CPU's time-stamp counter (icelab.fast.timing);
it covers the controller section only (NDI, moment model, control law, critic update / allocation).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from icelab import schema
from icelab.aero.kernels import njit
from icelab.fast import control_nb as cn
from icelab.fast.plant_nb import actuators_nb, pack_plant, plant_deriv_nb
from icelab.fast.timing import cycles, cycles_per_us

NE, NR, NS = schema.N_EFF, schema.N_RIGID, schema.N_STATE
RAD2DEG = 180.0 / np.pi

SLOTS = (
    ("t_s",)
    + schema.TS_STATE
    + ("mu_c_deg", "alpha_c_deg", "beta_c_deg", "p_c_dps", "q_c_dps", "r_c_dps")
    + schema.TS_CRITIC
    + schema.TS_MOMENT
    + schema.TS_DISTURBANCE
    + schema.TS_DELTA_CMD
    + schema.TS_DELTA
    + ("thrust_lbf", "effector_cost", "effector_cost_abs", "ctrl_time_us")
    + schema.TS_CRITIC_DIAG
)
C_T, C_STATE, C_X1C, C_X2C = (
    SLOTS.index("t_s"),
    SLOTS.index("V_fps"),
    SLOTS.index("mu_c_deg"),
    SLOTS.index("p_c_dps"),
)
C_CRIT, C_M, C_D = SLOTS.index("W1"), SLOTS.index("l_ftlbf"), SLOTS.index("d_p_rps2")
C_DIAG = SLOTS.index(schema.TS_CRITIC_DIAG[0])  # the crit_out entries CR_W8 .. CR_LAM, in this order
C_U, C_DEL, C_THR = (
    SLOTS.index(schema.TS_DELTA_CMD[0]),
    SLOTS.index(schema.TS_DELTA[0]),
    SLOTS.index("thrust_lbf"),
)
C_COST, C_COST_ABS, C_CT = (
    SLOTS.index("effector_cost"),
    SLOTS.index("effector_cost_abs"),
    SLOTS.index("ctrl_time_us"),
)
STATE_ORDER = (0, 1, 2, 3, 5, 4, 6, 7, 8, 11)  # TS_STATE from x: chi (5) is stored before gamma (4)
DEG_SCALE = (1.0, RAD2DEG, RAD2DEG, RAD2DEG, RAD2DEG, RAD2DEG, RAD2DEG, RAD2DEG, RAD2DEG, 1.0)
SP_DT, SP_THR, SP_ENV, SP_MAX_RATE, SP_R, SP_CYC = 0, 1, 5, 9, 10, 11  # scalar vector sp
REASONS = ("", "non-finite state", "alpha", "beta", "body rate", "airspeed or altitude")


@njit(cache=True)
def loss_code_nb(x, env, max_rate):
    """icelab.sim.loop.loss_of_control as a code (index into REASONS)."""
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return 1
    alpha, beta = x[1] * RAD2DEG, x[2] * RAD2DEG
    if not (env[0] <= alpha <= env[1]):
        return 2
    if not (env[2] <= beta <= env[3]):
        return 3
    if max(abs(x[6]), abs(x[7]), abs(x[8])) > max_rate:
        return 4
    if x[0] <= 0.0 or x[11] < 0.0:
        return 5
    return 0


@njit(cache=True, inline="always")
def stage_nb(x, h, k, out):
    """out = x + h k (an RK4 stage state), without a temporary."""
    for i in range(x.shape[0]):
        out[i] = x[i] + h * k[i]


@njit(cache=True)
def run_loop_nb(x0, t_grid, x1c, x1cd, D, sp, cost_origin, prm, akp, kind, cp, E, akc, shared, ci, rows, x_fail, cs):
    """Fly len(t_grid) steps from x0, writing rows and the controller state cs; returns (k_end, reason code).

    D (n, 3, 3): disturbance at (t, t + dt/2, t + dt). sp: scalars, offsets SP_* (dt, thrust law, envelope,
    max rate, R_units, counter rate). effector_cost = R_units |delta - cost_origin|^2. prm, akp: plant and
    its aero kernel args; kind, cp, E, akc: the controller (icelab.fast.control_nb); shared: the controller's
    aero model is the plant's (its Jacobian at x comes with the measurement). ci: column of each slot.
    """
    dt, max_rate, R_units, cyc_per_us = sp[SP_DT], sp[SP_MAX_RATE], sp[SP_R], sp[SP_CYC]
    thr, env = sp[SP_THR : SP_THR + 4], sp[SP_ENV : SP_ENV + 4]
    n = t_grid.shape[0]
    x = x0.copy()
    C, Jc, Fv, Mb = np.zeros(6), np.zeros((6, NE)), np.zeros(3), np.zeros(3)
    xdot, k1, k2, k3, k4, xs = (
        np.zeros(NS),
        np.zeros(NS),
        np.zeros(NS),
        np.zeros(NS),
        np.zeros(NS),
        np.zeros(NS),
    )
    u, x2c, crit = np.zeros(NE), np.zeros(3), np.full(cn.N_CR, np.nan)
    learn = kind == cn.KIND_ADP and cp[cn.O_LEARN] != 0.0  # adp.learn=false freezes W, as in the reference
    share = shared  # the measurement's evaluation then carries the Jacobian for the controller
    for k in range(n):
        t = t_grid[k]
        thrust = thr[1] if thr[0] == 0.0 else max(0.0, thr[1] + thr[3] * (thr[2] - x[0]))
        d0, dh, d1 = D[k, 0], D[k, 1], D[k, 2]
        plant_deriv_nb(x, x[NR : NR + NE], thrust, d0, prm, akp, C, Jc, Fv, Mb, xdot, share)
        m0, m1, m2 = Mb[0], Mb[1], Mb[2]
        c0 = cycles()
        cn.rate_command_nb(x, xdot, x1c[k], x1cd[k], cp, x2c)
        if kind == cn.KIND_INDIPI:
            cn.indipi_step_nb(cs, x, xdot, x2c, cp, prm, akc, C, Jc, share, u)
        else:
            cn.adp_step_nb(cs, x, x2c, cp, E, prm, akc, C, Jc, share, learn, u, crit)
        c1 = cycles()
        row = rows[k]
        row[ci[C_T]] = t
        for i in range(10):
            row[ci[C_STATE + i]] = x[STATE_ORDER[i]] * DEG_SCALE[i]
        for i in range(3):
            row[ci[C_X1C + i]] = x1c[k, i] * RAD2DEG
            row[ci[C_X2C + i]] = x2c[i] * RAD2DEG
            row[ci[C_D + i]] = d0[i]
        if kind != cn.KIND_INDIPI:
            for i in range(8):
                row[ci[C_CRIT + i]] = crit[i]
            for i in range(cn.N_CR - cn.CR_W8):
                row[ci[C_DIAG + i]] = crit[cn.CR_W8 + i]
        row[ci[C_M]], row[ci[C_M + 1]], row[ci[C_M + 2]] = m0, m1, m2
        acc = acc_abs = 0.0
        for j in range(NE):
            row[ci[C_U + j]] = u[j]
            row[ci[C_DEL + j]] = x[NR + j]
            acc += (x[NR + j] - cost_origin[j]) ** 2
            acc_abs += x[NR + j] ** 2
        row[ci[C_THR]] = thrust
        row[ci[C_COST]] = R_units * acc
        row[ci[C_COST_ABS]] = R_units * acc_abs
        row[ci[C_CT]] = (c1 - c0) / cyc_per_us if cyc_per_us > 0.0 else np.nan
        # RK4 (ode4), u held over the step; k1's rigid part is the measurement derivative
        k1[:NR] = xdot[:NR]
        actuators_nb(x, u, prm, k1)
        stage_nb(x, 0.5 * dt, k1, xs)
        plant_deriv_nb(xs, u, thrust, dh, prm, akp, C, Jc, Fv, Mb, k2)
        stage_nb(x, 0.5 * dt, k2, xs)
        plant_deriv_nb(xs, u, thrust, dh, prm, akp, C, Jc, Fv, Mb, k3)
        stage_nb(x, dt, k3, xs)
        plant_deriv_nb(xs, u, thrust, d1, prm, akp, C, Jc, Fv, Mb, k4)
        h6 = dt / 6.0
        for i in range(NS):
            xs[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        code = loss_code_nb(xs, env, max_rate)
        if code != 0:
            x_fail[:] = xs
            return k + 1, code
        x[:] = xs
    return n, 0


def disturbance_table(dist_cfg: Any, d_fn, t_grid: np.ndarray, dt: float) -> np.ndarray:
    """(n, 3, 3): d at t, t + dt/2, t + dt of every step, at the same float times as the reference loop."""
    times = np.stack([t_grid, t_grid + 0.5 * dt, t_grid + dt], axis=1)
    kind = getattr(dist_cfg, "kind", "none")
    if kind == "none":
        return np.zeros(times.shape + (3,))
    if kind == "sinusoidal":
        amp = np.asarray(dist_cfg.amplitude_rps2, dtype=float)
        fns = {"sin": np.sin, "cos": np.cos}
        return np.stack([amp[i] * fns[ph](dist_cfg.omega_rps * times) for i, ph in enumerate(dist_cfg.phase)], axis=-1)
    return np.array([[d_fn(t) for t in row] for row in times])  # any other kind: the closure itself


def compile_pending() -> bool:
    """True when the loop kernel is neither compiled in this process nor in numba's cache: the next fast run
    compiles it (about 30 s CPU, once)."""
    if run_loop_nb.signatures:
        return False
    cache = getattr(run_loop_nb, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return index is None or not os.path.exists(index)


def fast_loop(s) -> tuple[np.ndarray, int, int, np.ndarray]:
    """Run the kernel for a RunSetup (icelab.sim.loop) -> (rows, k_end, reason code, failing state)."""
    return fast_run(s)[:4]


def fast_run(s) -> tuple[np.ndarray, int, int, np.ndarray, np.ndarray]:
    """fast_loop and the controller's final state cs (icelab.fast.control_nb layout)."""
    cfg, plant, tp = s.cfg, s.plant, s.tp
    kind, cp, E = cn.pack_controller(s.ctrl)
    akc = s.ctrl.prm.aero.kernel_args
    mode = {"hold": 0.0, "autothrottle": 1.0}.get(cfg.aircraft.thrust_mode)
    if mode is None:
        raise ValueError(f"aircraft.thrust_mode must be 'hold' or 'autothrottle', not {cfg.aircraft.thrust_mode!r}")
    thr = (mode, tp.thrust_lbf, tp.V_fps, cfg.aircraft.autothrottle_gain_lbf_per_fps)
    env = (*plant.aero.alpha_range_deg, *plant.aero.beta_range_deg)
    col = {c: i for i, c in enumerate(schema.TIMESERIES_COLUMNS)}
    ci = np.array([col[c] for c in SLOTS], dtype=np.int64)
    rows = np.full((s.n, len(schema.TIMESERIES_COLUMNS)), np.nan)
    D = disturbance_table(cfg.disturbance, s.d_fn, s.t_grid, s.dt)
    x_fail, cs = np.zeros(NS), np.zeros(cn.N_CS)
    sp = np.array([s.dt, *thr, *env, s.max_rate, s.R_units, cycles_per_us()])
    origin = np.ascontiguousarray(s.cost_origin, dtype=float)
    x0 = np.ascontiguousarray(s.x0, dtype=float)
    x1c, x1cd = np.ascontiguousarray(s.x1_c), np.ascontiguousarray(s.x1_c_dot)
    akp = plant.aero.kernel_args
    k_end, code = run_loop_nb(
        x0,
        s.t_grid,
        x1c,
        x1cd,
        D,
        sp,
        origin,
        _packed_plant(plant),
        akp,
        kind,
        cp,
        E,
        akc,
        s.ctrl.prm.aero is plant.aero,
        ci,
        rows,
        x_fail,
        cs,
    )
    return rows, int(k_end), int(code), x_fail, cs


_PACKED: dict[int, tuple[Any, np.ndarray]] = {}


def _packed_plant(plant) -> np.ndarray:
    """pack_plant, cached per plant object (plants are cached per config and frozen)."""
    hit = _PACKED.get(id(plant))
    if hit is None or hit[0] is not plant:
        hit = (plant, pack_plant(plant))
        _PACKED[id(plant)] = hit
    return hit[1]
