"""Scenario metrics of a run: which engine flew it, the fault, and chatter (docs/interpretation.md, Scenarios).

- engine_used, engine_handover: the engine that flew the run and, if the fast engine handed it over, why.
- fault_kind, fault_effector, fault_t_s; after the fault (t >= fault_t_s): fault_effector_travel_deg (max - min
  of its recorded position), rms_<x>_err_after_fault_<unit> for mu, alpha, beta (deg) and p, q, r (deg/s).
- chatter: <p|q|r>_hp_rms_dps, the RMS of the true rate high-passed at CHATTER_CUTOFF_HZ (4th-order
  Butterworth, zero phase: icelab.scenario.butterworth, scipy.signal's bits), i.e. the content above the
  commands' band; effector_rate_rms_dps, the RMS over time and effectors of the recorded position rates
  (backward differences), the effector rate usage.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from icelab import schema
from icelab.scenario.butterworth import butter_highpass_sos, sosfiltfilt
from icelab.scenario.faults import fault_metrics

CHATTER_CUTOFF_HZ = 2.0
_TRACKED = (("mu", "deg"), ("alpha", "deg"), ("beta", "deg"), ("p", "dps"), ("q", "dps"), ("r", "dps"))


def high_passed(y: np.ndarray, dt_s: float, cutoff_hz: float = CHATTER_CUTOFF_HZ) -> np.ndarray:
    """y high-passed at cutoff_hz (4th-order Butterworth, forward-backward); y itself minus its mean if short."""
    y = np.asarray(y, dtype=float)
    if len(y) < 64 or cutoff_hz >= 0.5 / dt_s:
        return y - np.mean(y) if len(y) else y
    return sosfiltfilt(butter_highpass_sos(4, cutoff_hz, 1.0 / dt_s), y)


def chatter_metrics(data: dict[str, np.ndarray], dt_s: float) -> dict[str, float]:
    out = {}
    for ax in "pqr":
        y = data[f"{ax}_dps"]
        y = y[np.isfinite(y)]
        out[f"{ax}_hp_rms_dps"] = float(np.sqrt(np.mean(high_passed(y, dt_s) ** 2))) if len(y) else float("nan")
    delta = np.column_stack([data[f"delta_{e}_deg"] for e in schema.effectors_in(data)])
    rates = np.diff(delta, axis=0) / dt_s
    out["effector_rate_rms_dps"] = float(np.sqrt(np.mean(rates**2))) if rates.size else float("nan")
    return out


def after_fault_metrics(data: dict[str, np.ndarray], effector: str, t_s: float) -> dict[str, float]:
    after = data["t_s"] >= t_s - 1e-9
    out: dict[str, float] = {}
    pos = data[f"delta_{effector}_deg"][after]
    out["fault_effector_travel_deg"] = float(np.ptp(pos)) if pos.size else float("nan")
    for name, unit in _TRACKED:
        e = (data[f"{name}_{unit}"] - data[f"{name}_c_{unit}"])[after]
        e = e[np.isfinite(e)]
        out[f"rms_{name}_err_after_fault_{unit}"] = float(np.sqrt(np.mean(e**2))) if e.size else float("nan")
    return out


def scenario_metrics(data: dict[str, np.ndarray], cfg: Any, engine: str, handover: str) -> dict[str, Any]:
    """Every scenario metric of a run (module docstring)."""
    m: dict[str, Any] = {"engine_used": engine, "engine_handover": handover, "sensors_kind": cfg.sensors.kind}
    m.update(fault_metrics(cfg.faults))
    if m["fault_effector"] is not None:
        m.update(after_fault_metrics(data, m["fault_effector"], m["fault_t_s"]))
    m.update(chatter_metrics(data, float(cfg.sim.dt_s)))
    return m
