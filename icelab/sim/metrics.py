"""Run metrics (issue 3): tracking, effector use, critic convergence, controller time.

Definitions (also in docs/interpretation.md, "Experiments and metrics"):
- tracking errors: x - x_c for alpha, beta, mu (deg) and p, q, r against x2_c (deg/s), RMS and max |.|;
- effector_cost_integral: the integral over the run of delta^T R delta (deg^2 s by default);
- per effector: peak |delta| (deg) and, for active effectors, the fraction of time at a limit (position and
  the clipped command both within 0.05 deg of it; 0 for an effector that is not active);
- n_effectors_active: effectors whose deflection departs from its initial value by more than 1 deg for
  more than 10 % of the run;
- n_effectors_sharing: effectors whose RMS deviation from the initial deflection is at least 10 % of the
  largest effector's (a scale-free count of who shares the work);
- critic: final W; the settling time, after which every weight stays within a band of
  controller.adp.converge_band (5 %) of its final value (band floor: that fraction of ||W_final||);
  converged = the run completed and settled within the first 80 % of the run; the time and size of the
  largest ||dW/dt||.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from icelab import schema

AT_LIMIT_TOL_DEG = 0.05
ACTIVE_DEG, ACTIVE_FRACTION = 1.0, 0.10
SETTLE_FRACTION = 0.8


def _rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e**2))) if e.size else float("nan")


def _max(e: np.ndarray) -> float:
    return float(np.max(np.abs(e))) if e.size else float("nan")


def tracking_metrics(data: dict[str, np.ndarray]) -> dict[str, float]:
    out = {}
    pairs = [("alpha", "deg"), ("beta", "deg"), ("mu", "deg"), ("p", "dps"), ("q", "dps"), ("r", "dps")]
    for name, unit in pairs:
        e = data[f"{name}_{unit}"] - data[f"{name}_c_{unit}"]
        e = e[np.isfinite(e)]
        out[f"rms_{name}_err_{unit}"] = _rms(e)
        out[f"max_{name}_err_{unit}"] = _max(e)
    return out


def effector_metrics(data: dict[str, np.ndarray], lo, hi, dt: float) -> dict[str, Any]:
    delta = np.column_stack([data[c] for c in schema.TS_DELTA])
    cmd = np.column_stack([data[c] for c in schema.TS_DELTA_CMD])
    lo, hi = np.asarray(lo), np.asarray(hi)
    # Every controller clips its command to the limits, so "at a limit" = position and command both there.
    at_hi = (delta >= hi - AT_LIMIT_TOL_DEG) & (cmd >= hi - AT_LIMIT_TOL_DEG)
    at_lo = (delta <= lo + AT_LIMIT_TOL_DEG) & (cmd <= lo + AT_LIMIT_TOL_DEG)
    moved = np.abs(delta - delta[:1]) > ACTIVE_DEG if len(delta) else np.zeros((0, schema.N_EFF), bool)
    active = moved.mean(axis=0) > ACTIVE_FRACTION if len(delta) else np.zeros(schema.N_EFF, bool)
    # a surface resting on a stop it never leaves (a one-sided SSD at 0) is unused, not saturated
    frac_limit = np.where(active, (at_hi | at_lo).mean(axis=0), 0.0) if len(delta) else np.full(schema.N_EFF, np.nan)
    out: dict[str, Any] = {
        "effector_cost_integral": float(np.sum(data["effector_cost"]) * dt),
        "effector_cost_abs_integral": float(np.sum(data["effector_cost_abs"]) * dt),
        "effector_cost_mean": float(np.mean(data["effector_cost"])) if len(delta) else float("nan"),
        "n_effectors_active": int(active.sum()),
        "n_effectors_saturated": int(((frac_limit > 0.0) & active).sum()),
        "n_effectors_sharing": _sharing(delta),
        "peak_dev_deg": float(np.max(np.abs(delta - delta[:1]))) if len(delta) else float("nan"),
        "effectors_active": [e for e, a in zip(schema.EFFECTORS, active) if a],
    }
    for i, e in enumerate(schema.EFFECTORS):
        out[f"peak_abs_{e}_deg"] = float(np.max(np.abs(delta[:, i]))) if len(delta) else float("nan")
        out[f"frac_at_limit_{e}"] = float(frac_limit[i])
    return out


SHARE_FRACTION = 0.10


def _sharing(delta: np.ndarray) -> int:
    if not len(delta):
        return 0
    rms = np.sqrt(np.mean((delta - delta[:1]) ** 2, axis=0))
    return int(np.sum(rms >= SHARE_FRACTION * rms.max())) if rms.max() > 0 else 0


def settling_time(t: np.ndarray, W: np.ndarray, band: float) -> float | None:
    """First time after which every weight stays within band*max(|W_i,final|, ||W_final||*band) of its final value."""
    final = W[-1]
    tol = band * np.maximum(np.abs(final), band * np.linalg.norm(final))
    outside = np.any(np.abs(W - final) > tol, axis=1)
    idx = np.nonzero(outside)[0]
    if idx.size == 0:
        return float(t[0])
    return float(t[idx[-1] + 1]) if idx[-1] + 1 < len(t) else None


def critic_metrics(data: dict[str, np.ndarray], dt: float, band: float, completed: bool, duration: float):
    W = np.column_stack([data[f"W{i}"] for i in range(1, 8)])
    if not len(W) or not np.isfinite(W).all():
        return {"critic": False}
    w_dot = np.linalg.norm(np.diff(W, axis=0), axis=1) / dt
    t_settle = settling_time(data["t_s"], W, band)
    converged = completed and t_settle is not None and t_settle <= SETTLE_FRACTION * duration
    return {
        "critic": True,
        "W_final": [float(v) for v in W[-1]],
        "W_max_abs": float(np.max(np.abs(W))),
        "W_settle_time_s": t_settle,
        "W_converged": bool(converged),
        "W_peak_rate_time_s": float(data["t_s"][int(np.argmax(w_dot))]) if w_dot.size else None,
        "W_peak_rate": float(np.max(w_dot)) if w_dot.size else None,
        "lambda_min_P_final": float(data["lambda_min_P"][-1]),
    }


def compute_metrics(result, cfg, tp, critic_gain=None) -> dict[str, Any]:
    """All metrics of a run; critic_gain: the ADP's learning gain K per weight, for the W_dot decomposition."""
    from icelab.sim.critic_diag import critic_diagnostics

    data, dt = result.data, float(cfg.sim.dt_s)
    from icelab.sim.setup import aircraft_from_config

    act = aircraft_from_config(cfg.aircraft).act
    m: dict[str, Any] = {
        "status": result.status,
        "t_end_s": float(data["t_s"][-1] + dt) if len(data["t_s"]) else 0.0,
    }
    m["t_fail_s"] = result.t_fail_s
    m.update(tracking_metrics(data))
    m.update(effector_metrics(data, act.min_deg, act.max_deg, dt))
    m.update(
        critic_metrics(
            data,
            dt,
            float(cfg.controller.adp.converge_band),
            result.status == "completed",
            float(cfg.sim.duration_s),
        )
    )
    m.update(critic_diagnostics(data, cfg, critic_gain))
    ct = data["ctrl_time_us"]
    m["ctrl_time_mean_us"] = float(np.mean(ct)) if len(ct) else float("nan")
    m["trim_alpha_deg"] = tp.alpha_deg
    return m
