"""The stability / limit-cycle detector (icelab.sim.stability) on signals built here with a known answer, its
marks on the report pages, and two closed-loop runs (slow): sim1 over 150 s with the default ADP, and without.

Tolerances: a growing oscillation's onset is where its envelope crosses AMP_THRESHOLD_DPS; the centred window
finds it at most a fraction of WINDOW_S early (0.3 s here); the frequency is an FFT peak over ANALYSIS_S with
zero padding (0.05 Hz); the amplitude sqrt(2) x RMS of a sinusoid (2 %)."""

from __future__ import annotations

import numpy as np
import pytest
from report_synth import synth_run

from icelab.report import pages, plots
from icelab.sim.stability import AMP_THRESHOLD_DPS, HOLD_S, stability_metrics, sustained_start, window_amplitude

DT = 0.01


def _run(seconds: float = 40.0, **rates: np.ndarray) -> dict[str, np.ndarray]:
    """Time series with the paper's slow command content on every rate; ``rates`` add to it (deg/s)."""
    t = np.arange(int(round(seconds / DT))) * DT
    data = {"t_s": t}
    for k, ax in enumerate("pqr"):
        data[f"{ax}_dps"] = 3.0 * np.cos(0.5 * t + k) + rates.get(ax, 0.0 * t)
    return data


def _t(seconds: float = 40.0) -> np.ndarray:
    return np.arange(int(round(seconds / DT))) * DT


def test_a_growing_oscillation_is_found_at_its_threshold_crossing_with_its_frequency_and_amplitude():
    t = _t()
    sigma, a0, t0, a_max = 1.5, 0.01, 10.0, 20.0
    envelope = np.minimum(a0 * np.exp(sigma * np.clip(t - t0, 0.0, None)), a_max)  # grows, then a limit cycle
    m = stability_metrics(_run(q=envelope * np.sin(2 * np.pi * 6.0 * t)), DT, "completed")
    t_cross = t0 + np.log(AMP_THRESHOLD_DPS / a0) / sigma  # 13.53 s
    assert m["stability"] == "limit_cycle" and m["limit_cycle_axis"] == "q"
    assert t_cross - 0.3 <= m["stability_onset_s"] <= t_cross + 0.05
    assert m["stability_onset_q_s"] == m["stability_onset_s"]
    assert m["stability_onset_p_s"] is None and m["stability_onset_r_s"] is None
    assert abs(m["limit_cycle_freq_hz"] - 6.0) < 0.05
    # over the ANALYSIS_S after the onset the envelope reaches a_max within about 2 s: below it, not far
    assert 0.6 * a_max < m["limit_cycle_amp_dps"] < 1.02 * a_max


def test_the_earliest_axis_is_the_limit_cycle_axis_and_its_amplitude_is_that_of_the_sinusoid():
    t = _t()
    on = lambda t_on, amp, hz: np.where(t >= t_on, amp * np.sin(2 * np.pi * hz * t), 0.0)  # noqa: E731
    m = stability_metrics(_run(p=on(20.0, 12.0, 6.2), q=on(30.0, 15.0, 4.4)), DT, "completed")
    assert m["limit_cycle_axis"] == "p"
    assert abs(m["stability_onset_s"] - 20.0) <= 0.5  # an abrupt start: within half a window
    assert abs(m["stability_onset_q_s"] - 30.0) <= 0.5
    assert abs(m["limit_cycle_freq_hz"] - 6.2) < 0.05
    assert abs(m["limit_cycle_amp_dps"] / 12.0 - 1.0) < 0.02


def test_a_clean_run_has_no_onset():
    m = stability_metrics(_run(), DT, "completed")
    assert m["stability"] == "stable"
    assert [m[k] for k in ("stability_onset_s", "limit_cycle_axis", "limit_cycle_freq_hz", "limit_cycle_amp_dps")] == [
        None
    ] * 4


def test_a_noisy_but_stable_run_has_no_onset():
    """White noise of 0.5 deg/s RMS (above any stable run measured: 0.29 deg/s RMS) plus sim2's disturbance
    frequency (20 rad/s, inside the pass band) at 0.3 deg/s."""
    t = _t()
    rng = np.random.default_rng(1)
    noisy = {ax: 0.5 * rng.standard_normal(len(t)) + 0.3 * np.sin(20.0 * t) for ax in "pqr"}
    m = stability_metrics(_run(**noisy), DT, "completed")
    assert m["stability"] == "stable" and m["stability_onset_s"] is None


def test_a_large_sinusoid_below_the_high_pass_cutoff_has_no_onset():
    t = _t()
    m = stability_metrics(_run(p=10.0 * np.sin(2 * np.pi * 1.0 * t)), DT, "completed")
    assert m["stability"] == "stable"


def test_a_burst_shorter_than_the_hold_time_is_not_a_limit_cycle_and_a_longer_one_is():
    t = _t()

    def burst(length_s):
        return np.where((t >= 20.0) & (t < 20.0 + length_s), 10.0 * np.sin(2 * np.pi * 6.0 * t), 0.0)

    assert stability_metrics(_run(p=burst(HOLD_S - 0.5)), DT, "completed")["stability"] == "stable"
    long = stability_metrics(_run(p=burst(HOLD_S + 0.5)), DT, "completed")
    assert long["stability"] == "limit_cycle" and abs(long["stability_onset_s"] - 20.0) <= 0.5


def test_an_oscillation_still_on_when_the_record_ends_counts_and_a_diverged_run_says_so():
    t = _t(21.0)
    late = np.where(t >= 20.0, 10.0 * np.sin(2 * np.pi * 6.0 * t), 0.0)  # 1 s before the end < HOLD_S
    m = stability_metrics(_run(21.0, r=late), DT, "diverged")
    assert m["stability"] == "diverged" and m["limit_cycle_axis"] == "r" and abs(m["stability_onset_s"] - 20) < 0.5
    assert stability_metrics(_run(21.0), DT, "diverged")["stability"] == "diverged"
    short = {k: v[:50] for k, v in _run(21.0, r=late).items()}  # shorter than a window
    assert stability_metrics(short, DT, "diverged")["stability_onset_s"] is None


def test_window_amplitude_and_sustained_start():
    y = np.sin(2 * np.pi * 5.0 * _t(2.0))
    assert np.allclose(window_amplitude(y, 100), 1.0, atol=1e-9)  # whole periods: sqrt(2) x RMS = 1
    assert window_amplitude(y[:10], 100).size == 0
    above = np.array([0, 1, 1, 0, 1, 1, 1, 1, 0, 1], bool)
    assert sustained_start(above, 3) == 4  # the stretch of 2 is too short, the one of 4 lasts
    assert sustained_start(above, 4) == 9  # only the one that reaches the end
    assert sustained_start(above[:-1], 4) is None


def _limit_cycle_run():
    run = synth_run("adp", n=3000)
    t = run.data["t_s"]
    run.data["q_dps"] = run.data["q_dps"] + np.where(t >= 20.0, 15.0 * np.sin(2 * np.pi * 4.4 * t), 0.0)
    run.metrics.update(stability_metrics(run.data, DT, run.status))
    return run


def test_the_run_page_banner_and_the_rate_plots_mark_the_onset(tmp_path):
    run = _limit_cycle_run()
    onset = f"limit cycle onset {run.metrics['stability_onset_s']:.1f} s, 4.4 Hz (q)"
    banner = pages.banner(run, "adp")
    assert banner["stability_verdict"] == "limit_cycle" and banner["stability"].startswith("stability: " + onset)
    for fig in (plots.plot_rates(run), plots.plot_rate_error(run)):
        labels = [line.get_label() for ax in fig.axes for line in ax.get_lines()]
        assert labels.count(onset) == 3  # one vertical line per rate panel
    assert pages.banner(synth_run("adp", n=3000), "adp")["stability"] == "stability: stable"
    html = pages.render_run_page(run, {}, tmp_path / "run.html").read_text()
    assert 'data-stability="limit_cycle"' in html and onset in html


def test_the_comparison_page_marks_each_run_with_its_label(tmp_path):
    runs = [_limit_cycle_run(), synth_run("proportional", n=3000)]
    labels = [line.get_label() for ax in plots.plot_rates(runs).axes for line in ax.get_lines()]
    assert sum("limit cycle onset" in lab for lab in labels) == 3
    assert all(lab.startswith("adp limit cycle onset") for lab in labels if "limit cycle onset" in lab)
    html = pages.render_comparison_page(runs, None, tmp_path / "cmp.html").read_text()
    assert html.count('data-stability="limit_cycle"') == 1 and html.count('data-stability="stable"') == 1


@pytest.mark.slow
def test_sim1_over_150_s_the_default_adp_enters_a_6_hz_roll_then_pitch_limit_cycle():
    """Measured (seed 0): the roll rate at 118.8 s, 6.2 Hz, the pitch rate joins at 147.7 s."""
    import icelab

    m = icelab.simulate("sim1", ["sim.duration_s=150"]).metrics
    assert m["stability"] == "limit_cycle" and m["limit_cycle_axis"] == "p"
    assert abs(m["stability_onset_s"] - 118.8) < 2.0 and abs(m["stability_onset_q_s"] - 147.7) < 2.0
    assert abs(m["limit_cycle_freq_hz"] - 6.2) < 0.3 and m["limit_cycle_amp_dps"] > 10.0


@pytest.mark.slow
@pytest.mark.parametrize("override", ["controller=proportional", "controller.adp.bias_neuron=true"])
def test_sim1_over_150_s_without_the_drift_stays_stable(override):
    import icelab

    m = icelab.simulate("sim1", ["sim.duration_s=150", override]).metrics
    assert m["stability"] == "stable" and m["stability_onset_s"] is None


def test_the_evidence_table_and_margin_name_the_runs_closest_to_the_threshold():
    from icelab.study.stability_table import margin, table

    none = {f"stability_onset_{a}_s": None for a in "pqr"}
    calm = {"status": "completed", "stability": "stable", "stability_onset_s": None, "limit_cycle_axis": None,
            "limit_cycle_freq_hz": None, "limit_cycle_amp_dps": None, "peak_amp_dps": 0.4, **none}  # fmt: skip
    runs = {"calm": calm, "calmer": {**calm, "peak_amp_dps": 0.1}}
    runs["cycle"] = {**calm, "stability": "limit_cycle", "stability_onset_s": 40.1, "limit_cycle_axis": "p",
                     "limit_cycle_freq_hz": 4.52, "limit_cycle_amp_dps": 24.0, "stability_onset_p_s": 40.1}  # fmt: skip
    runs["small cycle"] = {**runs["cycle"], "limit_cycle_amp_dps": 16.0}
    text = margin(runs, 2.0)
    assert "is 5.0 times the largest" in text and "(0.4 deg/s, calm)" in text
    assert "(16 deg/s, small cycle) is 8.0 times" in text
    assert "| cycle | limit_cycle | 40.1 p | 40.1 / - / - | 4.52 | 24 | 0.4 |" in table(runs)


def test_a_legend_with_the_long_onset_labels_takes_fewer_columns_than_the_figure_is_wide():
    from icelab.report.figures import legend_columns

    assert legend_columns(["adp", "command", "proportional"], 9.0, 5) == 3
    onset = "sim1:adp limit cycle onset 118.8 s, 6.2 Hz (p)"
    assert legend_columns(["sim1:adp", "command (sim1:adp)", onset, "sim1:proportional", "command (x)"], 9.0, 5) == 3
