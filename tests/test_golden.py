"""Golden regression of the paper's six runs (icelab.golden): a silent change in the physics or the controllers
fails here. Tolerances and their reasons are in icelab/golden.py; regenerate with scripts/golden.py."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from icelab.golden import COMMAND, drift, format_drift, record

GOLDEN = Path(__file__).parent / "golden" / "paper_runs.json"


@pytest.fixture(scope="module")
def golden() -> dict:
    return json.loads(GOLDEN.read_text())


def test_the_paper_runs_match_the_golden_file(golden):
    now = record()
    rows = drift(golden, now)
    assert not rows, format_drift(rows)


def test_the_golden_file_holds_the_six_runs_and_both_readings(golden):
    assert list(golden["runs"]) == ["sim1_adp", "sim1_indipi", "sim1_proportional", "sim2_db5.6", "sim2_db17.8",
                                    "sim2_db56.4"]  # fmt: skip
    assert set(golden["verdicts"]) == {"per_weight", "shared"}
    assert all([v["id"] for v in vs] == list(range(1, 9)) for vs in golden["verdicts"].values())
    assert golden["regenerate"] == COMMAND == ".venv/bin/python scripts/golden.py"


def _moved(golden: dict, edit) -> list[tuple]:
    now = copy.deepcopy(golden)
    edit(now)
    return drift(golden, now)


def test_drift_reports_what_moved_beyond_its_tolerance(golden):
    def scale(key, field, f):
        return lambda g: g["runs"][key].__setitem__(field, g["runs"][key][field] * f)

    assert _moved(golden, lambda g: None) == []
    assert _moved(golden, scale("sim1_adp", "rms_mu_err_deg", 1 + 1e-8)) == []
    rows = _moved(golden, scale("sim1_adp", "rms_mu_err_deg", 1 + 1e-5))
    assert [(r[0], r[1]) for r in rows] == [("sim1_adp", "rms_mu_err_deg")]
    # the rounding-sensitive run: percent-level spread allowed, not more
    assert _moved(golden, scale("sim2_db17.8", "rms_alpha_err_deg", 1.01)) == []
    assert len(_moved(golden, scale("sim2_db17.8", "rms_alpha_err_deg", 1.06))) == 1
    assert len(_moved(golden, scale("sim1_indipi", "effector_cost_integral", 1 - 1e-5))) == 1
    assert len(_moved(golden, scale("sim2_db56.4", "t_fail_s", 1.05))) == 1  # 0.72 -> 0.756 s
    assert len(_moved(golden, lambda g: g["runs"]["sim1_adp"].__setitem__("W_settle_time_s", None))) == 1
    assert len(_moved(golden, lambda g: g["runs"]["sim1_adp"].__setitem__("status", "diverged"))) == 1
    w_rows = _moved(golden, lambda g: g["runs"]["sim1_adp"]["W_final"].__setitem__(3, 0.1))
    assert [r[1] for r in w_rows] == ["W4_final"]
    flip = _moved(golden, lambda g: g["verdicts"]["shared"][6].__setitem__("vacuous", True))
    assert [(r[0], r[1]) for r in flip] == [("claim 7 (shared)", "vacuous")]
    margin = _moved(golden, lambda g: g["verdicts"]["per_weight"][1].__setitem__("margin", 0.29))
    assert [(r[0], r[1]) for r in margin] == [("claim 2 (per_weight)", "margin")]
    text = format_drift(rows)
    assert "sim1_adp" in text and "rms_mu_err_deg" in text and "scripts/golden.py" in text


def test_a_sensitive_value_beyond_the_loose_tolerance_passes_within_the_rounding_spread(golden):
    """golden.in_spread: the band kept in the file, widened by its width on each side, and nothing more."""
    g = copy.deepcopy(golden)
    run = g["runs"]["sim2_db17.8"]
    x = run["rms_beta_err_deg"]
    run["spread"] = {**(run.get("spread") or {}), "rms_beta_err_deg": [x, 1.2 * x]}

    def beta_rows(f):
        now = copy.deepcopy(g)
        now["runs"]["sim2_db17.8"]["rms_beta_err_deg"] = f * x
        return [r for r in drift(g, now) if r[1] == "rms_beta_err_deg"]

    assert beta_rows(1.3) == []  # 30 % off: beyond 5 %, inside [0.8 x, 1.4 x]
    assert len(beta_rows(1.45)) == 1 and "spread" in beta_rows(1.45)[0][4]
    assert len(beta_rows(0.75)) == 1


def test_drift_reports_a_number_that_became_nan(golden):
    g = copy.deepcopy(golden)
    g["runs"]["sim1_adp"]["rms_mu_err_deg"] = 1.0
    now = copy.deepcopy(g)
    now["runs"]["sim1_adp"]["rms_mu_err_deg"] = float("nan")
    assert drift(g, g) == []
    assert [(r[0], r[1]) for r in drift(g, now)] == [("sim1_adp", "rms_mu_err_deg")]
