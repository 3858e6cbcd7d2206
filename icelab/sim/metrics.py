"""Run metrics (issue 3): tracking, effector use, critic convergence, controller time.

Definitions (also in docs/interpretation.md, "Experiments and metrics"):
- tracking errors: x - x_c for alpha, beta, mu (deg) and p, q, r against x2_c (deg/s), RMS and max |.|;
- effector_cost_integral: the integral over the run of delta^T R delta (deg^2 s by default), with the ADP's R,
  units and origin (controller.adp.R, delta_units, delta_origin) for every controller: the cost the ADP minimises;
- effector_cost_fixed_integral: the integral over the run of sum_i (delta_i - delta_trim_i)^2, deg^2 s, with a fixed
  weight (FIXED_COST_WEIGHT_PER_DEG2 = 1 per deg^2, deflections in deg, from the run's trim deflections) whatever
  the controller's settings: it moves only when the flight does (a swept controller.adp.R scales the other);
- per effector: peak |delta| (deg) and, for active effectors, the fraction of time at a limit (position and
  the clipped command both within 0.05 deg of it; 0 for an effector that is not active);
- n_effectors_active: effectors whose deflection departs from its initial value by more than 1 deg for
  more than 10 % of the run;
- n_effectors_sharing: effectors whose RMS deviation from the initial deflection is at least 10 % of the
  largest effector's (a scale-free count of who shares the work);
- participation, for every effector whatever its travel (issue 9 part 5): share_<e>, its fraction of the
  integral of delta^T R delta with delta measured from the cost origin (controller.adp.delta_origin; R = r I,
  so the shares do not depend on r or on the cost units); n_effectors_effective = 1 / sum(share^2) (11 if all
  share equally, 1 if one does all the work); frac_on_stop_<e>, the fraction of the run its position is within
  0.05 deg of a limit; effectors_on_stop_whole_run (and n_): those on a stop at every sample;
- critic: final W; the settling time, after which every weight stays within a band of
  controller.adp.converge_band (5 %) of its final value (band floor: that fraction of ||W_final||);
  converged = the run completed and settled within the first 80 % of the run; the time and size of the
  largest ||dW/dt||. The "shared" reading (W_settle_time_shared_s, W_converged_shared) uses one band for
  every weight, converge_band * max_i |W_i,final|, as a plot with one axis for all weights shows them;
- stability (icelab.sim.stability): the verdict stable / limit_cycle / diverged, stability_onset_s,
  limit_cycle_axis, limit_cycle_freq_hz, limit_cycle_amp_dps and stability_onset_<p|q|r>_s (None where none).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from icelab import schema

AT_LIMIT_TOL_DEG = 0.05
ACTIVE_DEG, ACTIVE_FRACTION = 1.0, 0.10
SETTLE_FRACTION = 0.8
FIXED_COST_WEIGHT_PER_DEG2 = 1.0  # effector_cost_fixed_integral's weight: no controller setting changes it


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


def effector_metrics(data: dict[str, np.ndarray], lo, hi, dt: float, origin=None) -> dict[str, Any]:
    """Effector use; ``origin``: the cost origin (deg) the shares of the work are measured from (default 0)."""
    names = schema.effectors_in(data)  # the ICE's schema.EFFECTORS, or another aircraft's
    ne = len(names)
    delta = np.column_stack([data[f"delta_{e}_deg"] for e in names])
    cmd = np.column_stack([data[f"delta_c_{e}_deg"] for e in names])
    lo, hi = np.asarray(lo), np.asarray(hi)
    # Every controller clips its command to the limits, so "at a limit" = position and command both there.
    at_hi = (delta >= hi - AT_LIMIT_TOL_DEG) & (cmd >= hi - AT_LIMIT_TOL_DEG)
    at_lo = (delta <= lo + AT_LIMIT_TOL_DEG) & (cmd <= lo + AT_LIMIT_TOL_DEG)
    dev = np.abs(delta - delta[:1])  # |deflection - initial|
    moved = dev > ACTIVE_DEG if len(delta) else np.zeros((0, ne), bool)
    active = moved.mean(axis=0) > ACTIVE_FRACTION if len(delta) else np.zeros(ne, bool)
    # a surface resting on a stop it never leaves (a one-sided SSD at 0) is unused, not saturated
    frac_limit = np.where(active, (at_hi | at_lo).mean(axis=0), 0.0) if len(delta) else np.full(ne, np.nan)
    out: dict[str, Any] = {
        "effector_cost_integral": float(np.sum(data["effector_cost"]) * dt),
        "effector_cost_abs_integral": float(np.sum(data["effector_cost_abs"]) * dt),
        "effector_cost_mean": float(np.mean(data["effector_cost"])) if len(delta) else float("nan"),
        "n_effectors_active": int(active.sum()),
        "n_effectors_saturated": int(((frac_limit > 0.0) & active).sum()),
        "n_effectors_sharing": _sharing(dev),
        "peak_dev_deg": float(np.max(dev)) if len(delta) else float("nan"),
        "effectors_active": [e for e, a in zip(names, active) if a],
    }
    for i, e in enumerate(names):
        out[f"peak_abs_{e}_deg"] = float(np.max(np.abs(delta[:, i]))) if len(delta) else float("nan")
        out[f"frac_at_limit_{e}"] = float(frac_limit[i])
    out.update(participation(delta, lo, hi, np.zeros(ne) if origin is None else origin, names))
    return out


def fixed_effector_cost(data: dict[str, np.ndarray], trim_delta_deg, dt: float) -> dict[str, float]:
    """effector_cost_fixed_integral: FIXED_COST_WEIGHT_PER_DEG2 * the integral of |delta - delta_trim|^2 (deg^2 s)."""
    delta = np.column_stack([data[f"delta_{e}_deg"] for e in schema.effectors_in(data)])
    dev2 = np.sum((delta - np.asarray(trim_delta_deg, dtype=float)) ** 2, axis=1)
    return {"effector_cost_fixed_integral": float(FIXED_COST_WEIGHT_PER_DEG2 * np.sum(dev2) * dt)}


def participation(delta: np.ndarray, lo, hi, origin, names: tuple[str, ...] = schema.EFFECTORS) -> dict[str, Any]:
    """Scale-free effector participation: shares of the work and time on a stop, for every effector."""
    work = np.sum((delta - np.asarray(origin)) ** 2, axis=0)  # integral of (delta_i - origin_i)^2, / dt
    total = float(work.sum())
    share = work / total if total > 0 else np.full(len(names), np.nan)
    on_stop = (delta <= np.asarray(lo) + AT_LIMIT_TOL_DEG) | (delta >= np.asarray(hi) - AT_LIMIT_TOL_DEG)
    frac_stop = on_stop.mean(axis=0) if len(delta) else np.full(len(names), np.nan)
    whole = [e for e, s in zip(names, on_stop.T) if len(delta) and s.all()]
    out: dict[str, Any] = {
        "n_effectors_effective": float(1.0 / np.sum(share**2)) if total > 0 else float("nan"),
        "effectors_on_stop_whole_run": whole,
        "n_effectors_on_stop_whole_run": len(whole),
    }
    for i, e in enumerate(names):
        out[f"share_{e}"] = float(share[i])
        out[f"frac_on_stop_{e}"] = float(frac_stop[i])
    return out


SHARE_FRACTION = 0.10


def _sharing(dev: np.ndarray) -> int:
    """dev: |deflection - initial deflection| (n, effectors)."""
    if not len(dev):
        return 0
    rms = np.sqrt(np.mean(dev**2, axis=0))
    return int(np.sum(rms >= SHARE_FRACTION * rms.max())) if rms.max() > 0 else 0


def settling_time(t: np.ndarray, W: np.ndarray, band: float, shared: bool = False) -> float | None:
    """First time after which every weight stays within its band of its final value, or None.

    Per weight (default): band * max(|W_i,final|, band * ||W_final||); shared: band * max_i |W_i,final| for all.
    """
    final = W[-1]
    scale = np.max(np.abs(final)) if shared else np.maximum(np.abs(final), band * np.linalg.norm(final))
    tol = band * scale
    outside = np.any(np.abs(W - final) > tol, axis=1)
    idx = np.nonzero(outside)[0]
    if idx.size == 0:
        return float(t[0])
    return float(t[idx[-1] + 1]) if idx[-1] + 1 < len(t) else None


def converged(t_settle: float | None, completed: bool, duration_s: float) -> bool:
    """The weights converged: the run completed and settled within the first SETTLE_FRACTION of it."""
    return bool(completed and t_settle is not None and t_settle <= SETTLE_FRACTION * duration_s)


def critic_metrics(data: dict[str, np.ndarray], dt: float, band: float, completed: bool, duration: float):
    W = np.column_stack([data[f"W{i}"] for i in range(1, 8)])
    if not len(W) or not np.isfinite(W).all():
        return {"critic": False}
    w_dot = np.linalg.norm(np.diff(W, axis=0), axis=1) / dt
    t_settle = settling_time(data["t_s"], W, band)
    t_shared = settling_time(data["t_s"], W, band, shared=True)
    return {
        "critic": True,
        "W_final": [float(v) for v in W[-1]],
        "W_max_abs": float(np.max(np.abs(W))),
        "W_settle_time_s": t_settle,
        "W_converged": converged(t_settle, completed, duration),
        "W_settle_time_shared_s": t_shared,
        "W_converged_shared": converged(t_shared, completed, duration),
        "W_peak_rate_time_s": float(data["t_s"][int(np.argmax(w_dot))]) if w_dot.size else None,
        "W_peak_rate": float(np.max(w_dot)) if w_dot.size else None,
        "lambda_min_P_final": float(data["lambda_min_P"][-1]),
    }


def compute_metrics(result, cfg, tp, cost_origin, critic_gain=None) -> dict[str, Any]:
    """Every metric of a run. ``cost_origin`` (deg): where effector_cost measures delta from (RunSetup);
    ``critic_gain``: the ADP's learning gain K per weight, for the W_dot decomposition."""
    from icelab.sim.critic_diag import critic_diagnostics

    data, dt = result.data, float(cfg.sim.dt_s)
    from icelab.sim.setup import aircraft_from_config

    act = aircraft_from_config(cfg.aircraft).act
    m: dict[str, Any] = {
        "status": result.status,
        "t_end_s": float(data["t_s"][-1] + dt) if len(data["t_s"]) else 0.0,
    }
    m["t_fail_s"] = result.t_fail_s
    from icelab.sim.stability import stability_metrics  # here: its filter is compiled (numba), claims import us

    m.update(stability_metrics(data, dt, result.status))
    m.update(tracking_metrics(data))
    m.update(effector_metrics(data, act.min_deg, act.max_deg, dt, cost_origin))
    m.update(fixed_effector_cost(data, tp.delta, dt))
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
    if cfg.controller.name in ("adp", "proportional"):  # claim 5 reads it: the bandwidth rule's W0 is admissible
        m["W0_rule"] = "bandwidth" if float(cfg.controller.adp.W0_bandwidth_rps) > 0 else "printed"
    return m


def _nested(v: Any) -> bool:
    """A table-shaped metric (a dict, a list of lists): the whole run keeps it, a horizon window does not."""
    return isinstance(v, dict) or (isinstance(v, list) and any(isinstance(x, (list, dict)) for x in v))


def horizon_metrics(result, cfg, tp, cost_origin, critic_gain=None) -> dict[str, dict[str, Any]]:
    """{"<H>": metrics of the run's window [0, H)} for each H of cfg.sim.horizons_s shorter than the run.

    The loop is causal, so a window is the run of duration H (tests/test_horizons.py checks it against one):
    a run that diverged after H is a completed window; one that diverged before H is its whole record."""
    import dataclasses

    out: dict[str, dict[str, Any]] = {}
    dt, n = float(cfg.sim.dt_s), len(result.data["t_s"])
    for H in sorted(float(h) for h in cfg.sim.horizons_s):
        k = int(round(H / dt))
        if not 0 < k < int(round(float(cfg.sim.duration_s) / dt)):
            continue
        if k >= n:  # the run ended (diverged) before H: the window is the whole run
            window = result
        else:
            window = dataclasses.replace(
                result, data={c: v[:k] for c, v in result.data.items()}, status="completed", t_fail_s=None, reason=""
            )
        wcfg = dataclasses.replace(cfg, sim=dataclasses.replace(cfg.sim, duration_s=H, horizons_s=[]))
        m = compute_metrics(window, wcfg, tp, cost_origin, critic_gain)
        out[f"{H:g}"] = {key: v for key, v in m.items() if not _nested(v)}
    return out
