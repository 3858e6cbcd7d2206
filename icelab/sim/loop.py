"""The one simulation loop: it alone advances time and assigns the next state."""

from __future__ import annotations

import dataclasses
import logging
import time
from typing import Any, NamedTuple

import numpy as np

from icelab import layout, schema
from icelab.aircraft.actuators import actuator_derivative
from icelab.choices import ENGINES
from icelab.control.base import Measurement, Reference
from icelab.control.factory import learned_gain
from icelab.dynamics import envelope
from icelab.dynamics.plant import Plant, derivative_from_forces, forces_moments, plant_derivative, thrust_lbf
from icelab.layout import PQR, X
from icelab.result import RunResult
from icelab.scenario.metrics import scenario_metrics
from icelab.sim.metrics import compute_metrics, horizon_metrics
from icelab.sim.setup import build_plant, flown_plant, initial_state, to_config, trim_plant
from icelab.units import RAD2DEG


def rk4_step(x, u, thrust, d_fn, t, dt, plant: Plant, k1=None):
    """One classical RK4 step (ode4) with the command u held over the step; k1 may be given."""
    f = plant_derivative
    k1 = f(x, u, thrust, d_fn(t), plant) if k1 is None else k1
    k2 = f(x + 0.5 * dt * k1, u, thrust, d_fn(t + 0.5 * dt), plant)
    k3 = f(x + 0.5 * dt * k2, u, thrust, d_fn(t + 0.5 * dt), plant)
    k4 = f(x + dt * k3, u, thrust, d_fn(t + dt), plant)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def loss_of_control(x: np.ndarray, plant: Plant, max_rate_rps: float) -> str:
    """'' while the state is healthy, else the reason the run has diverged (the test is envelope.loss_code)."""
    a_lo, a_hi = plant.aero.alpha_range_deg
    b_lo, b_hi = plant.aero.beta_range_deg
    x = np.ascontiguousarray(x, dtype=float)
    code = envelope.loss_code(x, float(a_lo), float(a_hi), float(b_lo), float(b_hi), float(max_rate_rps))
    if code == envelope.HEALTHY:
        return ""
    if code == envelope.NON_FINITE:
        return "non-finite state"
    if code == envelope.ALPHA_OUT:
        return f"alpha {x[X.alpha_rad] * RAD2DEG:.1f} deg left the aero table [{a_lo:g}, {a_hi:g}]"
    if code == envelope.BETA_OUT:
        return f"beta {x[X.beta_rad] * RAD2DEG:.1f} deg left the aero table [{b_lo:g}, {b_hi:g}]"
    if code == envelope.RATE_OUT:
        rate = np.max(np.abs(x[PQR]))
        return f"body rate {rate * RAD2DEG:.0f} deg/s beyond {max_rate_rps * RAD2DEG:.0f} deg/s"
    return "airspeed or altitude non-positive"


def _thrust(cfg, tp, V_fps: float) -> float:
    """The thrust of the configured mode (icelab.dynamics.plant.thrust_lbf)."""
    mode = cfg.aircraft.thrust_mode
    if mode not in layout.THRUST_MODES:
        raise ValueError(f"aircraft.thrust_mode must be 'hold' or 'autothrottle', not {mode!r}")
    gain = float(cfg.aircraft.autothrottle_gain_lbf_per_fps)
    return thrust_lbf(layout.THRUST_MODES.index(mode), float(tp.thrust_lbf), gain, float(tp.V_fps), float(V_fps))


class RunSetup(NamedTuple):
    """Everything one run needs, built once from the config; both engines read it."""

    cfg: Any
    dt: float
    n: int
    plant: Plant
    tp: Any
    x0: np.ndarray
    t_grid: np.ndarray
    x1_c: np.ndarray
    x1_c_dot: np.ndarray
    d_fn: Any
    ctrl: Any
    R_units: float  # effector_cost = R_units |delta - cost_origin|^2: the controller's EffortWeights, per deg^2
    cost_origin: np.ndarray  # deg
    max_rate: float
    fault: Any = None  # icelab.scenario.faults.Fault, or None (faults=none)
    sensors: Any = None  # icelab.scenario.sensors.SensorModel, or None (sensors=ideal: the truth)
    compiled: bool = False  # the controller's law is in icelab.fast (icelab.control.factory.capabilities)
    n_features: int = 0  # its critic weights (0: none)


def setup_run(cfg: Any) -> RunSetup:
    """Plant, trim, initial state, commands, disturbance and controller of a resolved config."""
    from icelab.control.factory import capabilities, make_controller
    from icelab.scenario.commands import build_commands
    from icelab.scenario.disturbance import make_disturbance
    from icelab.scenario.faults import resolve_fault
    from icelab.scenario.manoeuvres import zero_lift_alpha_rad
    from icelab.scenario.sensors import make_sensors

    cfg = to_config(cfg)
    dt, n = float(cfg.sim.dt_s), int(round(cfg.sim.duration_s / cfg.sim.dt_s))
    every = cfg.sim.store_every_steps
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ValueError(f"sim.store_every_steps must be an integer >= 1, not {every!r}")
    if not all(np.isfinite(h) and h > 0 for h in cfg.sim.horizons_s):
        raise ValueError(f"sim.horizons_s must be positive times in s, not {list(cfg.sim.horizons_s)}")
    model, ctrl_aero = build_plant(cfg)  # the controllers' airframe; the flown one differs under plant_uncertainty
    plant = flown_plant(cfg, model)
    tp = trim_plant(plant, cfg)  # the flown airframe's trim: every run starts in equilibrium
    x = initial_state(cfg, tp)
    t_grid = np.arange(n) * dt
    a0 = zero_lift_alpha_rad(model, tp) if cfg.command.kind == "turn" else 0.0
    cmds = build_commands(cfg.command, t_grid, np.radians(tp.alpha_deg), cfg.sim.seed, a0)
    d_fn = make_disturbance(cfg.disturbance)
    ctrl = make_controller(cfg, model, ctrl_aero, tp.delta, dt)
    cap = capabilities(ctrl, cfg, tp.delta)
    fault = resolve_fault(cfg.faults, dt, n)
    sensors = make_sensors(cfg.sensors, n, dt, cfg.sim.seed)
    return RunSetup(
        cfg=cfg,
        dt=dt,
        n=n,
        plant=plant,
        tp=tp,
        x0=x,
        t_grid=t_grid,
        x1_c=cmds.x1_c,
        x1_c_dot=cmds.x1_c_dot,
        d_fn=d_fn,
        ctrl=ctrl,
        R_units=cap.effort.R_per_deg2,
        cost_origin=cap.effort.origin_deg,
        max_rate=cfg.sim.max_rate_dps / RAD2DEG,
        fault=fault,
        sensors=sensors,
        compiled=cap.compiled,
        n_features=cap.n_features,
    )


def simulate(cfg: Any, progress: Any = None) -> RunResult:
    """Fly one closed-loop run of a resolved config and return its RunResult.

    A run that loses control ends with status 'diverged' and keeps its data up to that time.
    ``sim.engine`` picks the compiled kernel ("fast", icelab.fast.loop_nb) or this module's loop
    ("reference"); both give the same time series (tests/test_fast_path.py).
    ``progress``, if given, is called as progress(k, n_steps) every 500 steps (the fast engine calls it
    once, at the end).
    """
    return fly(setup_run(cfg), progress)


def fly(s: RunSetup, progress: Any = None) -> RunResult:
    """simulate() from its setup: a RunSetup of setup_run, possibly changed (say, x0 by a rounding-level
    perturbation for an ensemble, icelab.golden)."""
    cfg = s.cfg
    engine = cfg.sim.engine
    handover = ""  # why the fast engine handed the run to the reference engine (recorded in the metrics)
    if engine == "fast":
        handover = _fast_refusal(s)
        if handover:
            handover = f"{handover}; using the reference engine"
            logging.getLogger(__name__).warning(handover)
            engine = "reference"
    if engine == "fast":
        from numba.core.errors import NumbaError

        from icelab.fast.loop_nb import fast_run

        try:
            rows, k_end, code, x_fail, cs = fast_run(s)
            nw = s.n_features
            gain = cs[layout.CTRL_STATE.at.K : layout.CTRL_STATE.at.K + nw].copy() if nw else None
        except NumbaError as exc:  # a kernel that does not compile here: the numpy reference engine instead
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            logging.getLogger(__name__).warning(
                "the fast engine did not compile (%s); using the reference engine", first
            )
            engine = "reference"
    if engine == "fast":
        status, reason, t_fail = "completed", "", None
        if code:
            status, reason, t_fail = (
                "diverged",
                loss_of_control(x_fail, s.plant, s.max_rate),
                float(s.t_grid[k_end - 1] + s.dt),
            )
        if progress is not None:
            progress(k_end, s.n)
    elif engine == "reference":
        rows, k_end, status, reason, t_fail, cstate = _reference_loop(s, progress)
        gain = learned_gain(s.ctrl, cstate)  # the critic's learning gains
    else:
        raise ValueError(f"sim.engine must be one of {ENGINES}, not {engine!r}")
    columns = rows[:k_end].T.copy()  # one copy, a contiguous row per column (the columns are views of it)
    names = layout.recording(s.plant.effectors).columns
    data = {c: columns[i] for i, c in enumerate(names)}
    result = RunResult(
        data=data,
        status=status,
        t_fail_s=t_fail,
        reason=reason,
        config=dataclasses.asdict(cfg),  # = OmegaConf.to_container(OmegaConf.structured(cfg)), 500x faster
        label=f"{cfg.experiment}:{cfg.controller.name}",
    )
    result.metrics = compute_metrics(result, cfg, s.tp, s.cost_origin, critic_gain=gain)
    result.metrics.update(scenario_metrics(result.data, cfg, engine, handover))
    if cfg.sim.horizons_s:
        result.metrics["horizons"] = horizon_metrics(result, cfg, s.tp, s.cost_origin, gain)
    every = int(cfg.sim.store_every_steps)
    if every > 1:  # the record kept; the metrics above saw every step
        result.data = {c: v[::every].copy() for c, v in result.data.items()}
    return result


def _fast_refusal(s: RunSetup) -> str:
    """'' when the fast engine flies the run (a compiled controller, no refused option), else why not."""
    from icelab.fast.control_nb import KINDS
    from icelab.fast.options import refusal

    if not s.compiled:
        return f"the fast engine flies {', '.join(KINDS)}, not {s.ctrl.name!r}"
    return refusal(s.cfg)


def _reference_loop(s: RunSetup, progress: Any):
    """The readable loop: -> (rows, k_end, status, reason, t_fail, final controller state)."""
    from icelab.scenario.faults import engage
    from icelab.scenario.sensors import measure, sensors_reset

    cfg, plant, tp, dt, n = s.cfg, s.plant, s.tp, s.dt, s.n
    x, t_grid, x1_c, x1_c_dot, d_fn, ctrl = s.x0, s.t_grid, s.x1_c, s.x1_c_dot, s.d_fn, s.ctrl
    R_units, cost_origin, max_rate = s.R_units, s.cost_origin, s.max_rate
    rec = layout.recording(plant.effectors)  # the ICE's signals and columns, or another aircraft's
    sig_at = rec.signals.at
    sig_index = {name: getattr(sig_at, name) for name in rec.signals.names}
    state_sig, delta_cmd_sig = slice(0, x.size), [sig_index[c] for c in rec.columns if c.startswith("delta_c_")]
    x1c_sig = slice(sig_at.mu_c_rad, sig_at.mu_c_rad + 3)
    moment_sig, dist_sig = [sig_index[c] for c in schema.TS_MOMENT], [sig_index[c] for c in schema.TS_DISTURBANCE]
    act_pos, act_rate = plant.act_slices
    cstate = ctrl.reset()
    rows = np.full((n, len(rec.columns)), np.nan)
    status, reason, t_fail, k_end = "completed", "", None, n
    sstate = sensors_reset(s.sensors) if s.sensors is not None else None
    with np.errstate(all="ignore"):
        for k in range(n):
            t = t_grid[k]
            if s.fault is not None and k == s.fault.k_start:  # from now on: the faulted plant (and controller)
                (plant, ctrl), x = engage(s.fault, x, plant, ctrl)
            thrust = _thrust(cfg, tp, x[X.V_fps])
            d = d_fn(t)
            F_v, M_b = forces_moments(x, thrust, plant)  # one aero evaluation: measurement, record and k1
            xdot = derivative_from_forces(x, F_v, M_b, x[act_pos], d, plant)
            meas = Measurement(x=x, xdot=xdot, thrust_lbf=thrust)
            if s.sensors is not None:  # what the controller sees instead of the truth
                meas, sstate = measure(s.sensors, sstate, k, meas)
            t0 = time.perf_counter()
            u, cstate, info = ctrl.step(cstate, t, meas, Reference(x1_c[k], x1_c_dot[k]))
            ctrl_us = (time.perf_counter() - t0) * 1e6
            sig = np.full(rec.signals.size, np.nan)
            sig[sig_at.t_s], sig[state_sig], sig[x1c_sig] = t, x, x1_c[k]
            for name, v in info.items():  # a controller's info named like a recorded column is recorded
                if name in rec.direct:
                    sig[sig_index[name]] = v
            sig[moment_sig], sig[dist_sig], sig[delta_cmd_sig] = M_b, d, u
            delta = x[act_pos]
            sig[sig_at.thrust_lbf] = thrust
            sig[sig_at.effector_cost] = R_units * float(np.sum((delta - cost_origin) ** 2))
            sig[sig_at.effector_cost_abs] = R_units * float(np.sum(delta**2))
            sig[sig_at.ctrl_time_us] = ctrl_us
            layout.record_row(sig, rows[k], rec)
            k1 = xdot.copy()  # the rigid part does not depend on the command; the actuators' does
            k1[act_pos], k1[act_rate] = actuator_derivative(x[act_pos], x[act_rate], u, plant.act)
            x_next = rk4_step(x, u, thrust, d_fn, t, dt, plant, k1=k1)
            why = loss_of_control(x_next, plant, max_rate)
            if why:
                status, reason, t_fail, k_end = "diverged", why, float(t + dt), k + 1
                break
            x = x_next
            if progress is not None and k % 500 == 0:
                progress(k, n)
    return rows, k_end, status, reason, t_fail, cstate
