"""The study end to end on short runs: planned, run through the store, evaluated, written, resumed."""

from __future__ import annotations

import json

import pytest

from icelab.batch.executors import SerialExecutor
from icelab.study import run as study
from icelab.study.controllers import RUNS
from icelab.study.readings import PAPER_RUNS, READINGS, reading

SHORT = ("sim.duration_s=0.5",)


def test_defaults_are_found_by_config_hash_and_readings_touch_only_their_runs():
    plan = study.plan_study(seeds=(0,), frontier_seeds=(), extra=SHORT, readings=[reading("indipi_K_rate")])
    assert plan.defaults == {
        ("indipi_K_rate", "10"): True,
        ("indipi_K_rate", "3"): False,
        ("indipi_K_rate", "5"): False,
    }
    base = plan.cells[study.Cell("default", "default", 0)]
    k3 = plan.cells[study.Cell("indipi_K_rate", "3", 0)]
    changed = {k for k in PAPER_RUNS if k3[k].config_hash != base[k].config_hash}
    assert changed == {"sim1_indipi"}
    assert k3["sim1_indipi"].config["controller"]["indipi"]["K_rate_per_s"] == [3.0, 3.0, 3.0]


def test_every_reading_has_one_default_value():
    plan = study.plan_study(seeds=(0,), frontier_seeds=(), extra=SHORT)
    for r in READINGS:
        marks = [plan.defaults[(r.key, v.label)] for v in r.values]
        assert marks.count(True) == 1, (r.key, marks)


def test_seeds_change_every_run_and_nothing_else(tmp_path):
    plan = study.plan_study(seeds=(0, 1), frontier_seeds=(), extra=SHORT, readings=[])
    a, b = (plan.cells[study.Cell("default", "default", s)] for s in (0, 1))
    assert all(a[k].config_hash != b[k].config_hash for k in PAPER_RUNS)
    assert all(b[k].config["sim"]["seed"] == 1 for k in PAPER_RUNS)


def test_the_controller_runs_fly_on_the_first_seed():
    plan = study.plan_study(seeds=(0, 1), frontier_seeds=(), extra=SHORT, readings=[])
    assert plan.controllers and all(s.config["sim"]["seed"] == 0 for s in plan.controllers.values())


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    readings = [reading("indipi_K_rate"), reading("convergence")]
    kw = dict(seeds=(0, 1), frontier_seeds=(0,), extra=SHORT, executor=SerialExecutor(), readings=readings)
    first = study.run_study(root / "runs", root / "reports", **kw)
    again = study.run_study(root / "runs", root / "reports", **kw)
    return root, first, again


def test_study_writes_its_tables_and_resumes_from_the_store(small_study):
    root, first, again = small_study
    data = json.loads((root / "reports" / "study" / "study.json").read_text())
    for name in ("matrix.csv", "seeds.csv", "frontier.csv"):
        assert (root / "reports" / "study" / name).stat().st_size > 0
    assert data["n_runs"] == first.data["n_runs"] and first.data["n_reused"] == 0
    assert again.data["n_reused"] == again.data["n_runs"]  # everything comes back from the store
    assert again.data["matrix"] == first.data["matrix"]
    # 2 seeds x (6 default + 2 INDIPI gains) + the frontier (5 families x 7 gains, some shared with the cells)
    assert len(data["seed_verdicts"]) == 2 * 8
    assert {(m["reading"], m["value"]) for m in data["matrix"]} == {
        ("indipi_K_rate", "10"), ("indipi_K_rate", "3"), ("indipi_K_rate", "5"),
        ("convergence", "per weight"), ("convergence", "shared axis"),
    }  # fmt: skip
    assert all(m["n"] == 2 for m in data["matrix"])
    assert set(data["controllers"]["runs"]) == set(RUNS)  # the Controllers section's runs, on the first seed
    assert data["controllers"]["runs"] == again.data["controllers"]["runs"]


def test_the_default_column_equals_the_seed_verdicts(small_study):
    _, first, _ = small_study
    d = first.data
    for m in d["matrix"]:
        if m["default"]:
            seeds = [s for s in d["seed_verdicts"] if s["claim"] == m["claim"]]
            assert m["reproduced"] == sum(s["verdict"] == "reproduced" for s in seeds)


def _seed_verdicts(data, seed):
    return [(r["claim"], r["verdict"], r["margin"]) for r in data["seed_verdicts"] if r["seed"] == seed]


def test_the_preregistered_verdicts_are_the_first_seeds(small_study):
    _, first, _ = small_study
    d = first.data
    pre = [(v["id"], v["verdict"], v["margin"]) for v in d["preregistered"]]
    assert pre == _seed_verdicts(d, 0) and pre != _seed_verdicts(d, 1)  # the seeds differ: this tells them apart


def test_seeds_given_out_of_order_label_the_first_seeds_verdicts_as_seed_0(small_study, tmp_path):
    from icelab.study import findings

    root, first, _ = small_study
    readings = [reading("indipi_K_rate"), reading("convergence")]
    kw = dict(seeds=(1, 0), frontier_seeds=(0,), extra=SHORT, executor=SerialExecutor(), readings=readings)
    d = study.run_study(root / "runs", tmp_path / "reports", **kw).data  # every run comes back from the store
    assert "pre-registered criteria on seed 0:" in findings.headline(d)
    assert "pre-registered (seed 0)" in findings.seeds(d)
    assert d["preregistered"] == first.data["preregistered"] and d["seeds"] == [0, 1]
    assert d["n_reused"] == d["n_runs"]


def test_the_paper_report_draws_the_study(small_study, tmp_path):
    from icelab.report.paper import render_paper_report

    _, first, _ = small_study
    page = render_paper_report({}, [], tmp_path / "paper.html", study=first.data).read_text()
    assert 'id="study"' in page and 'id="study-frontier"' in page
    n_values = sum(len(r["values"]) for r in first.data["readings"])
    matrix = page[page.index('<table class="matrix">') : page.index("</table>", page.index('<table class="matrix">'))]
    assert matrix.count("<tr") == 1 + n_values  # the header and one row per reading value
    assert matrix.count('class="default"') == len(first.data["readings"])  # one default per reading
    assert "<svg" in page[page.index('id="study-frontier"') :]


def test_the_paper_report_says_when_the_study_was_not_run(tmp_path):
    from icelab.report.paper import render_paper_report

    page = render_paper_report({}, [], tmp_path / "paper.html").read_text()
    assert "no robustness study" in page and "icelab paper --study" in page and 'id="study"' not in page
