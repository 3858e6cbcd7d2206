"""Stability verdict of a run: whether, when, on which axis, how fast and how large the body rates oscillate.

The rule (docs/interpretation.md, "Stability and limit cycles"), on the recorded true rates p, q, r (deg/s):
1. high-pass each rate at CUTOFF_HZ: the chatter metric's 4th-order zero-phase Butterworth
   (icelab.scenario.metrics.high_passed), which removes the commands' band (mu_c at 0.08 Hz, the manoeuvres'
   2 rad/s shaping at 0.32 Hz);
2. its amplitude over a sliding window of WINDOW_S: sqrt(2) x RMS (a sinusoid's amplitude), at the window's centre;
3. an axis' onset: in the first window of a stretch whose amplitude exceeds AMP_THRESHOLD_DPS for more than
   HOLD_S + WINDOW_S of window positions (an oscillation lasting HOLD_S), or until the record ends (a run that
   diverges, or ends, inside the oscillation), the first sample where |high-passed rate| reaches
   AMP_THRESHOLD_DPS (the envelope's crossing; the window's centre if none does);
4. the run's onset is the earliest axis onset (limit_cycle_axis); its frequency is the FFT peak (Hann window,
   zero-padded) and its amplitude sqrt(2) x RMS of that axis' high-passed rate over ANALYSIS_S after the onset.
The verdict: "diverged" for a diverged run (with the onset, if any, before it), else "limit_cycle" with an
onset, else "stable".

The thresholds were chosen from measured runs (stable and limit-cycling, with noise, sensors, disturbance and
manoeuvres): scripts/stability_runs.py flies them and docs/interpretation.md ("Stability and limit cycles")
shows the margin on both sides, generated.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from icelab.scenario.metrics import CHATTER_CUTOFF_HZ, high_passed

AXES = ("p", "q", "r")
CUTOFF_HZ = CHATTER_CUTOFF_HZ  # 2 Hz
WINDOW_S = 1.0
AMP_THRESHOLD_DPS = 2.0
HOLD_S = 2.0
ANALYSIS_S = 4.0
VERDICTS = ("stable", "limit_cycle", "diverged")


def window_amplitude(y: np.ndarray, n: int) -> np.ndarray:
    """sqrt(2) x RMS of y over each window y[j : j + n] (len(y) - n + 1 values; empty if y is shorter)."""
    if n < 1 or len(y) < n:
        return np.zeros(0)
    c = np.concatenate(([0.0], np.cumsum(np.asarray(y, dtype=float) ** 2)))
    return np.sqrt(2.0 * np.maximum(c[n:] - c[:-n], 0.0) / n)


def sustained_start(above: np.ndarray, hold_n: int) -> int | None:
    """Index of the first stretch of True that lasts more than hold_n entries or reaches the end, or None."""
    edges = np.diff(np.concatenate(([0], above.astype(np.int8), [0])))
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
    for s, e in zip(starts, ends):
        if e - s > hold_n or e == len(above):
            return int(s)
    return None


def dominant_frequency_hz(y: np.ndarray, dt_s: float) -> float:
    """Frequency (Hz) of the largest FFT peak of y (Hann window, zero-padded to 8 times its length and more)."""
    n_fft = 8 * (1 << int(np.ceil(np.log2(max(len(y), 2)))))
    spectrum = np.abs(np.fft.rfft((y - np.mean(y)) * np.hanning(len(y)), n_fft))
    return float(np.fft.rfftfreq(n_fft, dt_s)[int(np.argmax(spectrum[1:])) + 1])


def axis_onset_s(t_s: np.ndarray, y_hp: np.ndarray, dt_s: float) -> float | None:
    """The onset (s) on one axis from its high-passed rate (rule 3), or None."""
    n = max(1, int(round(WINDOW_S / dt_s)))
    amp = window_amplitude(y_hp, n)
    j = sustained_start(amp > AMP_THRESHOLD_DPS, int(round((HOLD_S + WINDOW_S) / dt_s)))  # windows overlapping it
    if j is None:
        return None
    reach = np.nonzero(np.abs(y_hp[j : j + n]) >= AMP_THRESHOLD_DPS)[0]
    return float(t_s[j + reach[0]] if reach.size else t_s[j] + 0.5 * (n - 1) * dt_s)


def _finite_prefix(data: dict[str, np.ndarray]) -> int:
    """Rows before the first non-finite time or rate."""
    ok = np.isfinite(data["t_s"])
    for ax in AXES:
        ok &= np.isfinite(data[f"{ax}_dps"])
    bad = np.nonzero(~ok)[0]
    return int(bad[0]) if bad.size else len(ok)


def stability_metrics(data: dict[str, np.ndarray], dt_s: float, status: str) -> dict[str, Any]:
    """The stability verdict and limit-cycle metrics of a run (module docstring); None where there is none."""
    k = _finite_prefix(data)
    t = np.asarray(data["t_s"][:k], dtype=float)
    hp = {ax: high_passed(data[f"{ax}_dps"][:k], dt_s, CUTOFF_HZ) for ax in AXES}
    onsets = {ax: axis_onset_s(t, hp[ax], dt_s) for ax in AXES}
    found = [(onsets[ax], ax) for ax in AXES if onsets[ax] is not None]
    out: dict[str, Any] = {"stability": "diverged" if status == "diverged" else "limit_cycle" if found else "stable"}
    out.update({"stability_onset_s": None, "limit_cycle_axis": None})
    out.update({"limit_cycle_freq_hz": None, "limit_cycle_amp_dps": None})
    if found:
        onset, ax = min(found)
        seg = _after(t, hp[ax], onset, dt_s)
        out["stability_onset_s"], out["limit_cycle_axis"] = onset, ax
        out["limit_cycle_freq_hz"] = dominant_frequency_hz(seg, dt_s)
        out["limit_cycle_amp_dps"] = float(np.sqrt(2.0 * np.mean(seg**2)))
    out.update({f"stability_onset_{ax}_s": onsets[ax] for ax in AXES})
    return out


def peak_amplitude_dps(data: dict[str, np.ndarray], dt_s: float) -> float:
    """The largest windowed amplitude (rule 2) over the run and the three axes (deg/s; 0 for a short record):
    how close a run comes to AMP_THRESHOLD_DPS."""
    k, n = _finite_prefix(data), max(1, int(round(WINDOW_S / dt_s)))
    amps = [window_amplitude(high_passed(data[f"{ax}_dps"][:k], dt_s, CUTOFF_HZ), n) for ax in AXES]
    return max((float(a.max()) for a in amps if a.size), default=0.0)


def _after(t: np.ndarray, y: np.ndarray, onset_s: float, dt_s: float) -> np.ndarray:
    """y over [onset, onset + ANALYSIS_S), or its last window when less than a window remains."""
    i = int(np.searchsorted(t, onset_s - 0.5 * dt_s))
    n_seg, n_win = int(round(ANALYSIS_S / dt_s)), max(1, int(round(WINDOW_S / dt_s)))
    return y[min(i, len(y) - n_win) :][:n_seg] if len(y) > n_win else y
