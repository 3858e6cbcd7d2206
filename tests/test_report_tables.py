"""Table functions: status banners, metrics side by side, config flattening and differences."""

from __future__ import annotations

import math

import numpy as np
from report_synth import synth_run

from icelab.report import tables


def test_format_value():
    assert tables.format_value(None) == "-"
    assert tables.format_value(float("nan")) == "-"
    assert tables.format_value(math.inf) == "inf"
    assert tables.format_value(True) == "yes" and tables.format_value(np.bool_(False)) == "no"
    assert tables.format_value(np.int64(3)) == "3"
    assert tables.format_value(0.123456789) == "0.1235"
    assert tables.format_value(12345.678) == "1.235e+04"
    assert tables.format_value([1.0, 2.5]) == "[1, 2.5]"
    assert tables.format_value("<b>") == "<b>"  # escaping is the template's job


def test_status_info_and_summary():
    ok = synth_run("adp", n=101)
    bad = synth_run("proportional", diverge_at=0.5)
    assert tables.status_info(ok) == {
        "status": "completed",
        "text": "completed: 1.01 s simulated",
        "css": "ok",
    }
    info = tables.status_info(bad)
    assert info["css"] == "bad" and info["text"] == "diverged at t = 0.5 s: |p| > 400 deg/s"
    assert tables.status_summary([ok, bad, ok]) == "2 completed, 1 diverged"
    assert tables.status_summary(["failed", "completed"]) == "1 completed, 1 failed"
    assert tables.status_summary([]) == "no runs"


def test_metrics_table_side_by_side():
    a, b = synth_run("adp"), synth_run("indipi")
    b.metrics["only_in_b"] = 1.0
    frame = tables.metrics_table([a, b])
    assert list(frame.columns) == ["adp", "indipi"]
    assert frame.loc["only_in_b", "adp"] is None and frame.loc["only_in_b", "indipi"] == 1.0
    assert frame.loc["W_converged", "adp"] is True
    same = tables.metrics_table([a, synth_run("adp")])
    assert list(same.columns) == ["adp", "adp (2)"]
    rows = tables.table_rows(frame)
    assert rows["header"] == ["metric", "adp", "indipi"]
    assert ["W_converged", "yes", "no"] in rows["rows"]


def test_flatten_config_yaml_and_diff():
    a, b = synth_run("adp", delta_bar=5.6), synth_run("adp", delta_bar=56.4, label="high")
    assert ("controller.adp.delta_bar", 5.6) in tables.flatten(a.config)
    diff = tables.config_diff([a, b])
    assert list(diff.index) == ["controller.adp.delta_bar"]
    assert diff.loc["controller.adp.delta_bar"].tolist() == [5.6, 56.4]
    text = tables.config_yaml({"sim": {"dt_s": np.float64(0.01)}, "tags": ("a", "b")})
    assert "dt_s: 0.01" in text and "- a" in text
    assert tables.config_yaml({}) == "(no config stored)"
    assert tables.provenance_rows({"git": {"commit": "abc"}, "n": 3}) == [("git.commit", "abc"), ("n", "3")]


def test_colliding_labels_get_the_differing_config_values():
    from icelab.report.pages import distinct_labels

    runs = [synth_run("adp", delta_bar=d, label="sim2:adp") for d in (5.6, 17.8)]
    assert [r.label for r in distinct_labels(runs, [{}, {}])] == [
        "sim2:adp delta_bar=5.6",
        "sim2:adp delta_bar=17.8",
    ]
    same = [synth_run("adp", label="x"), synth_run("adp", label="x")]
    assert [r.label for r in distinct_labels(same, [{"run_id": "a"}, {"run_id": "b"}])] == ["a", "b"]
    assert runs[0].label == "sim2:adp"  # the inputs are not changed
