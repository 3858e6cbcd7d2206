"""The stability detector's evidence (docs/interpretation.md, "Stability and limit cycles"): the runs its
thresholds were chosen from and the onsets it finds. scripts/stability_runs.py flies CASES; scripts/findings.py
--stability FILE keeps the results in docs/study/study.json (as stability_runs) and writes the blocks."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

# (label, experiment, overrides), seed 0. Sensor runs fly on whichever engine takes them.
CASES: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("sim1 150 s, ADP", "sim1", ("sim.duration_s=150",)),
    ("sim1 150 s, proportional", "sim1", ("sim.duration_s=150", "controller=proportional")),
    ("sim1 150 s, bias_neuron=true", "sim1", ("sim.duration_s=150", "controller.adp.bias_neuron=true")),
    ("sim1 150 s, INDIPI", "sim1", ("sim.duration_s=150", "controller=indipi")),
    ("sim1 50 s, ADP", "sim1", ()),
    ("sim2 delta_bar 5.6, ADP", "sim2", ("delta_bar=5.6",)),
    ("sim2 delta_bar 17.8, ADP", "sim2", ()),
    ("sim2, INDIPI", "sim2", ("controller=indipi",)),
    ("sensors=imu 50 s, ADP", "sim1", ("sensors=imu",)),
    ("sensors=imu 50 s, proportional", "sim1", ("sensors=imu", "controller=proportional")),
    ("sensors=imu 50 s, INDIPI", "sim1", ("sensors=imu", "controller=indipi")),
    ("sensors=imu 50 s, bias_neuron=true", "sim1", ("sensors=imu", "controller.adp.bias_neuron=true")),
    ("mu_doublet, ADP", "sim1", ("command=mu_doublet",)),
    ("mu_doublet, INDIPI", "sim1", ("command=mu_doublet", "controller=indipi")),
    ("turn, ADP", "sim1", ("command=turn",)),
    ("large_bank, ADP", "sim1", ("command=large_bank",)),
    ("large_bank, INDIPI", "sim1", ("command=large_bank", "controller=indipi")),
)
FIELDS = (
    "status", "t_fail_s", "engine_used", "stability", "stability_onset_s", "limit_cycle_axis", "limit_cycle_freq_hz",
    "limit_cycle_amp_dps", "stability_onset_p_s", "stability_onset_q_s", "stability_onset_r_s", "peak_amp_dps",
)  # fmt: skip


def _n(v: Any, fmt: str = ".3g") -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)


def table(runs: Mapping[str, Mapping[str, Any]]) -> str:
    """One row per run: verdict, onset and axis, the onset on each axis, frequency, amplitude, peak amplitude."""
    cols = ("run", "verdict", "onset (s), axis", "onset p / q / r (s)", "frequency (Hz)", "amplitude (deg/s)")
    lines = ["| " + " | ".join(cols + ("peak (deg/s)",)) + " |", "|" + "---|" * 7]
    for label, m in runs.items():
        verdict = m["stability"] + (f" at {m['t_fail_s']:.3g} s" if m["status"] == "diverged" else "")
        onset = f"{_n(m['stability_onset_s'], '.1f')} {m['limit_cycle_axis'] or ''}".strip()
        axes = " / ".join(_n(m[f"stability_onset_{a}_s"], ".1f") for a in "pqr")
        cells = [label, verdict, onset, axes, _n(m["limit_cycle_freq_hz"], ".2f"), _n(m["limit_cycle_amp_dps"])]
        lines.append("| " + " | ".join(cells + [_n(m["peak_amp_dps"])]) + " |")
    return "\n".join(lines) + "\n"


def margin(runs: Mapping[str, Mapping[str, Any]], threshold_dps: float) -> str:
    """The threshold against the largest peak of a run without an onset and the smallest limit-cycle amplitude."""
    stable = {k: m["peak_amp_dps"] for k, m in runs.items() if m["stability_onset_s"] is None}
    cycles = {k: m["limit_cycle_amp_dps"] for k, m in runs.items() if m["limit_cycle_amp_dps"] is not None}
    if not stable or not cycles:
        return "The kept runs do not give both a stable run and a limit cycle to set the threshold between.\n"
    hi, lo = max(stable, key=stable.get), min(cycles, key=cycles.get)
    return (
        f"The threshold, {threshold_dps:g} deg/s, is {threshold_dps / stable[hi]:.1f} times the largest windowed "
        f"amplitude of a run without an onset ({stable[hi]:.3g} deg/s, {hi}); the smallest limit-cycle amplitude "
        f"({cycles[lo]:.3g} deg/s, {lo}) is {cycles[lo] / threshold_dps:.1f} times the threshold.\n"
    )
