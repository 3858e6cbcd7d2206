"""The fast engine: the whole closed loop of icelab.sim.loop as one compiled kernel (`sim.engine: fast`).

Per step, as in the reference loop: a fault engaged at its first step, the plant derivative at x (the
measurement, and k1's rigid part), the sensors (icelab.scenario.sensors.sensor_step, the law the reference
loop calls too) when they are not ideal, the controller, the row, RK4 with k1 reused, then the divergence
test (icelab.dynamics.envelope.loss_code; the reference loop's loss_of_control formats its message from the
returned state). Commands are the reference arrays; the disturbance is tabulated at t, t + dt/2 and t + dt of
every step before the run. The plant's laws are icelab.dynamics' and icelab.aircraft's (the reference loop's).

ctrl_time_us is measured per step inside the kernel with the CPU's time-stamp counter (icelab.fast.timing);
it covers the controller section only (NDI, moment model, control law, critic update / allocation).
"""

from __future__ import annotations

import os
from typing import Any, NamedTuple

import numpy as np

from icelab import layout, schema
from icelab.aero.kernels import njit
from icelab.aircraft.actuators import actuator_rates
from icelab.dynamics.envelope import loss_code
from icelab.dynamics.plant import thrust_lbf
from icelab.fast import control_nb as cn
from icelab.fast import options
from icelab.fast.aero_values import fast_args
from icelab.fast.plant_nb import FW, PL, X, fault_work, pack_plant, plant_deriv_nb
from icelab.fast.timing import cycles, cycles_per_us, reading, to_us
from icelab.scenario import faults
from icelab.scenario.sensors import sensor_step
from icelab.units import RAD2DEG

NE, NS = schema.N_EFF, schema.N_STATE
XD, XP, XR = X.act_pos_deg, X.p_rps, X.act_rate_dps
T, SIG = layout.SIM.at, layout.SIG
SIG_STATE, SIG_X1C, SIG_X2C = layout.SIG_STATE, layout.SIG_X1C, cn.SIG_X2C
SIG_M, SIG_D = layout.SIGNALS.block(schema.TS_MOMENT), layout.SIGNALS.block(schema.TS_DISTURBANCE)
SIG_U = layout.SIGNALS.block(schema.TS_DELTA_CMD)
RECORD_SRC, RECORD_SCALE, N_COLUMNS = layout.RECORD_SRC, layout.RECORD_SCALE, layout.N_COLUMNS
N_SIG = layout.SIGNALS.size
CTRL_TIME = schema.TIMESERIES_COLUMNS.index("ctrl_time_us")  # recorded unscaled: ticks in, us after to_us
assert layout.RECORD_SRC[CTRL_TIME] == SIG.ctrl_time_us and layout.RECORD_SCALE[CTRL_TIME] == 1.0


class RunInputs(NamedTuple):
    """The run: initial state, time grid, attitude command x1_c (n, 3) rad and its derivative, disturbance at
    (t, t + dt/2, t + dt) of every step (n, 3, 3) rad/s^2, and the scalars sp (icelab.layout.SIM)."""

    x0: np.ndarray
    t_grid: np.ndarray
    x1_c: np.ndarray
    x1_c_dot: np.ndarray
    D: np.ndarray
    sp: np.ndarray


class PlantInputs(NamedTuple):
    prm: np.ndarray  # icelab.layout.PLANT
    ak: tuple  # the plant aero model's arguments (icelab.fast.aero_values.fast_args)


class ControllerInputs(NamedTuple):
    kind: int  # icelab.fast.control_nb.KINDS
    cp: np.ndarray  # icelab.layout.ADP or INDIPI
    E: np.ndarray  # the critic basis' exponents (nw, 3)
    ak: tuple  # the controller aero model's arguments (fast_args)
    shared: bool  # the controller's aero model is the plant's: its Jacobian at x comes with the measurement
    prm: np.ndarray  # icelab.layout.PLANT of the controllers' airframe (the nominal one under plant_uncertainty)


class ScenarioInputs(NamedTuple):
    """Sensors and faults (icelab.scenario): what the controller measures and the actuator fault, if any."""

    sensed: bool  # sensors other than ideal: the controller sees sensor_step's output, not the truth
    noise: np.ndarray  # (n, N_RIGID) noise on the sampled rigid states ((1, N_RIGID) zeros when not sensed)
    delay_steps: int
    Phi: np.ndarray  # (2, 2), gam (2,): the rate and position filter's exact step
    gam: np.ndarray
    sync: bool  # INDIPI's delta_0 is the filtered position
    fault_kind: int  # icelab.scenario.faults.NONE | STUCK | SCALED
    fault_index: int
    fault_k_start: int
    fault_position_deg: float  # stuck: where it jams (NaN: where it is)
    fault_factor: float  # scaled: the increment's factor k
    fault_known: bool  # the controller's model carries the fault from k_start


class Outputs(NamedTuple):
    rows: np.ndarray  # (n, N_COLUMNS), schema.TIMESERIES_COLUMNS
    x_fail: np.ndarray  # the state that failed loss_of_control
    cs: np.ndarray  # the controller's final state, icelab.layout.CTRL_STATE


@njit(cache=True, inline="always")
def stage_nb(x, h, k, out):
    """out = x + h k (an RK4 stage state), without a temporary."""
    for i in range(x.shape[0]):
        out[i] = x[i] + h * k[i]


@njit(cache=True)
def run_loop_nb(run, plant, ctrl, out, scen):
    """Fly len(run.t_grid) steps from run.x0, writing out.rows and out.cs; returns (k_end, reason code).

    Each step writes its signals (icelab.layout.SIGNALS) and the row follows from them by the layout's record
    map, as in the reference loop. scen: sensors and faults (ScenarioInputs)."""
    sp, akp, cp, E, akc = run.sp, plant.ak, ctrl.cp, ctrl.E, ctrl.ak
    kind, rows, cs, D = ctrl.kind, out.rows, out.cs, run.D
    dt, cyc_per_us = sp[T.dt_s], sp[T.cycles_per_us]
    origin = sp[T.cost_origin_deg : T.cost_origin_deg + NE]
    n = run.t_grid.shape[0]
    x = run.x0.copy()
    prm = plant.prm.copy()  # a stuck fault collapses one actuator's limits from its first step
    C, Jc, Fv, Mb = np.zeros(6), np.zeros((6, NE)), np.zeros(3), np.zeros(3)
    xdot, k1, k2, k3, k4, xs = (
        np.zeros(NS),
        np.zeros(NS),
        np.zeros(NS),
        np.zeros(NS),
        np.zeros(NS),
        np.zeros(NS),
    )
    u, x2c, sig = np.zeros(NE), np.zeros(3), np.full(N_SIG, np.nan)
    wk = cn.adp_work_nb(E.shape[0])
    learn = kind == cn.KIND_ADP and cp[cn.CPA.learn] != 0.0  # adp.learn=false freezes W, as in the reference
    fwp = fault_work(scen.fault_index, scen.fault_factor)  # the plant's aero fault, then the controller's
    fwc = fault_work(scen.fault_index, scen.fault_factor)
    hx, hxd = np.zeros((scen.delay_steps + 1, NS)), np.zeros((scen.delay_steps + 1, NS))
    filt, started, x_seen, xdot_seen = np.zeros((2, 3 + NE)), np.zeros(1), np.zeros(NS), np.zeros(NS)
    share0 = ctrl.shared and not scen.sensed  # the measurement's evaluation then carries the controller's Jacobian
    for k in range(n):
        t = run.t_grid[k]
        if k == scen.fault_k_start and scen.fault_kind != faults.NONE:
            engage_nb(scen, x, prm, fwp[0], fwc[0])
        share = share0 and fwp[0][FW.mode] == fwc[0][FW.mode]  # a fault the controller does not know: its own
        thrust = thrust_lbf(sp[T.thrust_mode], sp[T.thrust_trim_lbf], sp[T.autothrottle_gain_lbf_per_fps],
                            sp[T.V_trim_fps], x[X.V_fps])  # fmt: skip
        d0, dh, d1 = D[k, 0], D[k, 1], D[k, 2]
        plant_deriv_nb(x, x[XD : XD + NE], thrust, d0, prm, akp, C, Jc, Fv, Mb, xdot, share, fwp)
        xm, xdm, delta_0 = x, xdot, x[XD : XD + NE]
        if scen.sensed:
            nk = scen.noise[k]
            sync = sensor_step(nk, scen.delay_steps, scen.Phi, scen.gam, dt, k, x, xdot, hx, hxd, filt, started,
                               x_seen, xdot_seen)  # fmt: skip
            xm, xdm, delta_0 = x_seen, xdot_seen, sync if scen.sync else x_seen[XD : XD + NE]
        c0 = cycles()
        cn.rate_command_nb(xm, xdm, run.x1_c[k], run.x1_c_dot[k], cp, x2c)
        if kind == cn.KIND_INDIPI:
            cn.indipi_step_nb(cs, xm, xdm, x2c, cp, ctrl.prm, akc, C, Jc, share, u, fwc, delta_0)
        else:
            cn.adp_step_nb(cs, xm, x2c, cp, E, ctrl.prm, akc, C, Jc, share, learn, u, sig, wk, fwc)
        c1 = cycles()
        sig[SIG.t_s] = t
        for i in range(NS):
            sig[SIG_STATE + i] = x[i]
        for i in range(3):
            sig[SIG_X1C + i] = run.x1_c[k, i]
            sig[SIG_X2C + i] = x2c[i] * RAD2DEG
            sig[SIG_D + i] = d0[i]
            sig[SIG_M + i] = Mb[i]
        acc = acc_abs = 0.0
        for j in range(NE):
            sig[SIG_U + j] = u[j]
            acc += (x[XD + j] - origin[j]) ** 2
            acc_abs += x[XD + j] ** 2
        sig[SIG.thrust_lbf] = thrust
        sig[SIG.effector_cost] = sp[T.R_units] * acc
        sig[SIG.effector_cost_abs] = sp[T.R_units] * acc_abs
        sig[SIG.ctrl_time_us] = (c1 - c0) / cyc_per_us if cyc_per_us > 0.0 else np.nan
        row = rows[k]
        for c in range(N_COLUMNS):  # icelab.layout.record_row
            row[c] = sig[RECORD_SRC[c]] * RECORD_SCALE[c]
        # RK4 (ode4), u held over the step; k1's rigid part is the measurement derivative
        k1[:XD] = xdot[:XD]
        actuator_rates(x, u, prm, k1)
        stage_nb(x, 0.5 * dt, k1, xs)
        plant_deriv_nb(xs, u, thrust, dh, prm, akp, C, Jc, Fv, Mb, k2, False, fwp)
        stage_nb(x, 0.5 * dt, k2, xs)
        plant_deriv_nb(xs, u, thrust, dh, prm, akp, C, Jc, Fv, Mb, k3, False, fwp)
        stage_nb(x, dt, k3, xs)
        plant_deriv_nb(xs, u, thrust, d1, prm, akp, C, Jc, Fv, Mb, k4, False, fwp)
        h6 = dt / 6.0
        for i in range(NS):
            xs[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        code = loss_code(xs, sp[T.alpha_lo_deg], sp[T.alpha_hi_deg], sp[T.beta_lo_deg], sp[T.beta_hi_deg],
                         sp[T.max_rate_rps])  # fmt: skip
        if code != 0:
            out.x_fail[:] = xs
            return k + 1, code
        x[:] = xs
    return n, 0


@njit(cache=True)
def engage_nb(scen, x, prm, fs_plant, fs_ctrl):
    """icelab.scenario.faults.engage at the fault's first step: a stuck actuator jams (at its position or at
    fault_position_deg) with its limits collapsed; a scaled increment switches on in the plant's aero; the
    controller's model carries the fault when it knows (stuck: its Jacobian column dropped)."""
    i = scen.fault_index
    if scen.fault_kind == faults.STUCK:
        if not np.isnan(scen.fault_position_deg):
            x[XD + i] = scen.fault_position_deg
        x[XR + i] = 0.0
        prm[PL.act_lo_deg + i] = x[XD + i]
        prm[PL.act_hi_deg + i] = x[XD + i]
        if scen.fault_known:
            fs_ctrl[FW.drop] = 1.0
    else:
        fs_plant[FW.mode] = faults.SCALED
        if scen.fault_known:
            fs_ctrl[FW.mode] = faults.SCALED


def disturbance_table(dist_cfg: Any, d_fn, t_grid: np.ndarray, dt: float) -> np.ndarray:
    """(n, 3, 3): d at t, t + dt/2, t + dt of every step, at the same float times as the reference loop."""
    times = np.stack([t_grid, t_grid + 0.5 * dt, t_grid + dt], axis=1)
    kind = dist_cfg.kind
    if kind == "none":
        return np.zeros(times.shape + (3,))
    if kind == "sinusoidal":
        amp = np.asarray(dist_cfg.amplitude_rps2, dtype=float)
        fns = {"sin": np.sin, "cos": np.cos}
        return np.stack([amp[i] * fns[ph](dist_cfg.omega_rps * times) for i, ph in enumerate(dist_cfg.phase)], axis=-1)
    return np.array([[d_fn(t) for t in row] for row in times])  # any other kind: the closure itself


def compile_pending() -> bool:
    """True when the loop kernel is neither compiled in this process nor in numba's cache: the next fast run
    compiles it (about a minute of CPU, once)."""
    if run_loop_nb.signatures:
        return False
    cache = getattr(run_loop_nb, "_cache", None)
    index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
    return index is None or not os.path.exists(index)


def fast_loop(s) -> tuple[np.ndarray, int, int, np.ndarray]:
    """Run the kernel for a RunSetup (icelab.sim.loop) -> (rows, k_end, reason code, failing state)."""
    return fast_run(s)[:4]


def scenario_inputs(s) -> ScenarioInputs:
    """The sensors and the fault of a RunSetup (icelab.scenario.sensors.SensorModel, faults.Fault) for the kernel."""
    sen, f = s.sensors, s.fault
    if sen is None:
        noise, delay, Phi, gam, sync = np.zeros((1, schema.N_RIGID)), 0, np.eye(2), np.zeros(2), False
    else:
        noise, delay, Phi, gam, sync = sen.noise, sen.delay_steps, sen.Phi, sen.gam, sen.sync_actuators
    kind = faults.NONE if f is None else (faults.STUCK if f.kind == "stuck" else faults.SCALED)
    return ScenarioInputs(
        sensed=sen is not None,
        noise=np.ascontiguousarray(noise, dtype=float),
        delay_steps=int(delay),
        Phi=np.ascontiguousarray(Phi, dtype=float),
        gam=np.ascontiguousarray(gam, dtype=float),
        sync=bool(sync),
        fault_kind=kind,
        fault_index=0 if f is None else int(f.index),
        fault_k_start=-1 if f is None else int(f.k_start),
        fault_position_deg=np.nan if f is None or f.position_deg is None else float(f.position_deg),
        fault_factor=1.0 if f is None else float(f.factor),
        fault_known=False if f is None else bool(f.controller_knows),
    )


def kernel_inputs(s) -> tuple[RunInputs, PlantInputs, ControllerInputs, ScenarioInputs]:
    """The packed inputs of run_loop_nb for a RunSetup: everything of the run that reaches the kernel."""
    cfg, plant, tp = s.cfg, s.plant, s.tp
    options.refuse(cfg)
    kind, cp, E = cn.pack_controller(s.ctrl)
    if cfg.aircraft.thrust_mode not in layout.THRUST_MODES:
        raise ValueError(f"aircraft.thrust_mode must be 'hold' or 'autothrottle', not {cfg.aircraft.thrust_mode!r}")
    (a_lo, a_hi), (b_lo, b_hi) = plant.aero.alpha_range_deg, plant.aero.beta_range_deg
    sp = layout.SIM.pack(
        dt_s=s.dt,
        thrust_mode=layout.THRUST_MODES.index(cfg.aircraft.thrust_mode),
        thrust_trim_lbf=tp.thrust_lbf,
        V_trim_fps=tp.V_fps,
        autothrottle_gain_lbf_per_fps=cfg.aircraft.autothrottle_gain_lbf_per_fps,
        alpha_lo_deg=a_lo,
        alpha_hi_deg=a_hi,
        beta_lo_deg=b_lo,
        beta_hi_deg=b_hi,
        max_rate_rps=s.max_rate,
        R_units=s.R_units,
        cost_origin_deg=s.cost_origin,
        cycles_per_us=1.0,  # ctrl_time_us in counter ticks; fast_run converts them (timing.to_us)
    )
    run = RunInputs(
        x0=np.ascontiguousarray(s.x0, dtype=float),
        t_grid=s.t_grid,
        x1_c=np.ascontiguousarray(s.x1_c),
        x1_c_dot=np.ascontiguousarray(s.x1_c_dot),
        D=disturbance_table(cfg.disturbance, s.d_fn, s.t_grid, s.dt),
        sp=sp,
    )
    cprm = s.ctrl.prm
    ctrl = ControllerInputs(kind=kind, cp=cp, E=E, ak=fast_args(cprm.aero), shared=cprm.aero is plant.aero,
                            prm=_packed_plant(cprm.plant))  # fmt: skip
    return run, PlantInputs(prm=_packed_plant(plant), ak=fast_args(plant.aero)), ctrl, scenario_inputs(s)


def fast_run(s) -> tuple[np.ndarray, int, int, np.ndarray, np.ndarray]:
    """fast_loop and the controller's final state cs (icelab.layout.CTRL_STATE)."""
    run, plant, ctrl, scen = kernel_inputs(s)
    out = Outputs(rows=np.full((s.n, N_COLUMNS), np.nan), x_fail=np.zeros(NS), cs=np.zeros(layout.CTRL_STATE.size))
    since = reading()  # the counter's rate is measured over the flight (the first run of a process)
    k_end, code = run_loop_nb(run, plant, ctrl, out, scen)
    to_us(out.rows[:, CTRL_TIME], cycles_per_us(since))
    return out.rows, int(k_end), int(code), out.x_fail, out.cs


_PACKED: dict[int, tuple[Any, np.ndarray]] = {}


def _packed_plant(plant) -> np.ndarray:
    """pack_plant, cached per plant object (plants are cached per config and frozen)."""
    hit = _PACKED.get(id(plant))
    if hit is None or hit[0] is not plant:
        hit = (plant, pack_plant(plant))
        _PACKED[id(plant)] = hit
    return hit[1]
