"""`icelab list`: filters on config values and status, sorting by a metric, --json / --csv, and terminal tables
that fit the width without cutting words."""

import csv
import io
import json

import pytest
from sweep_fakes import fake_result
from typer.testing import CliRunner

from icelab.batch.runner import make_spec, store_outcome
from icelab.batch.worker import Outcome
from icelab.cli.format import ID_MIN, ID_SHARE
from icelab.cli.main import app
from icelab.composition.compose import compose_config, to_plain
from icelab.store import resolve_run
from icelab.text_table import table

RUNS = [  # (experiment, overrides, status, rms_alpha_err_deg)
    ("sim1", [], "completed", 0.3),
    ("sim1", ["controller=indipi"], "completed", 0.1),
    ("sim2", ["delta_bar=5.6"], "completed", 0.2),
    ("sim2", ["delta_bar=56.4"], "diverged", 0.9),
]


@pytest.fixture
def store(tmp_path):
    for i, (exp, over, status, rms) in enumerate(RUNS):
        over = [*over, "sim.duration_s=0.1"]
        cfg = to_plain(compose_config(exp, over))
        result = fake_result(cfg)
        result.metrics = {"rms_alpha_err_deg": rms, "effector_cost_integral": 10.0 - i, "ratio": (i + 1) / 3}
        stamp = f"2026-01-01T00:00:0{i}"
        out = Outcome(status, "", None, result, stamp, stamp, 0.1, "host", 1, "")
        store_outcome(tmp_path, make_spec(exp, over, cfg), out)
    return tmp_path


def _list(store, *args, columns=None):
    env = {"COLUMNS": str(columns)} if columns else {}
    res = CliRunner().invoke(app, ["list", str(store), *args], env=env)
    return res


def test_filters_and_sort(store):
    body = json.loads(_list(store, "--where", "controller.name=adp", "--sort", "rms_alpha_err_deg", "--json").output)
    assert [r["name"] for r in body] == ["sim2-adp-db5.6-T0.1", "sim1-adp-T0.1", "sim2-adp-db56.4-T0.1"]
    body = json.loads(_list(store, "--status", "diverged", "--json").output)
    assert [r["name"] for r in body] == ["sim2-adp-db56.4-T0.1"]
    body = json.loads(_list(store, "-w", "delta_bar=5.6", "-w", "experiment=sim2", "--json").output)
    assert [r["name"] for r in body] == ["sim2-adp-db5.6-T0.1"]
    body = json.loads(_list(store, "--sort", "-effector_cost_integral", "--json").output)
    assert [r["effector_cost_integral"] for r in body] == [10.0, 9.0, 8.0, 7.0]
    body = json.loads(_list(store, "--where", "sim.dt_s=0.01", "--json").output)  # a key that does not vary
    assert len(body) == 4


def test_csv_has_the_varying_config_and_the_metrics(store):
    rows = list(csv.DictReader(io.StringIO(_list(store, "--csv", "--status", "completed").output)))
    assert len(rows) == 3 and {"controller.name", "controller.adp.delta_bar", "rms_alpha_err_deg"} <= set(rows[0])
    assert "sim.dt_s" not in rows[0]  # the same in every run


def test_bad_filters_are_one_line_with_a_suggestion(store):
    res = _list(store, "--where", "delta_bbar=3")
    assert res.exit_code == 2 and "did you mean delta_bar" in res.output and "Traceback" not in res.output
    res = _list(store, "--sort", "rms_alpha_err")
    assert res.exit_code == 2 and "did you mean rms_alpha_err_deg" in res.output
    assert "no matching runs" in _list(store, "--status", "failed").output


def _names(body):
    return [r["name"] for r in json.loads(body.output)]


def test_the_table_fits_the_terminal_without_cutting_words(store):
    ids = [r["run_id"] for r in json.loads(_list(store, "--json").output)]
    for columns in (70, 90, 140):
        out = _list(store, columns=columns).output
        assert all(len(line) <= columns for line in out.splitlines() if str(store) not in line), out
        for name in ("delta_bar=56.4", "sim.duration_s=0.1", "completed"):
            assert any(name in line.split() for line in out.splitlines()), (columns, name, out)
        shown = [line.split()[0] for line in out.splitlines()[2:] if line.startswith("sim")]
        assert [resolve_run(s, store).name for s in shown] == ids  # whole, or shortened and still found
        assert all(len(s) <= max(ID_MIN, columns * ID_SHARE) for s in shown)
    assert any("\u2026" in line for line in _list(store, columns=70).output.splitlines())
    assert "\u2026" not in _list(store, columns=140).output


def test_where_compares_numbers_as_the_table_shows_them(store):
    assert _names(_list(store, "-w", "delta_bar>10", "--json")) == ["sim2-adp-db56.4-T0.1"]
    assert len(_names(_list(store, "-w", "delta_bar>=5.6", "--json"))) == 4
    assert _names(_list(store, "-w", "delta_bar!=5.6", "--json")) == ["sim2-adp-db56.4-T0.1"]
    assert _names(_list(store, "-w", "delta_bar<5.6", "--json")) == []
    shown = _list(store, "--all", columns=400).output  # ratio = 1/3, 2/3, 1, 4/3, shown to 4 digits
    assert "0.6667" in shown.split()
    assert _names(_list(store, "-w", "ratio=0.6667", "--json")) == ["sim1-indipi-T0.1"]
    assert _names(_list(store, "-w", "ratio<0.6667", "--json")) == ["sim1-adp-T0.1"]
    assert len(_names(_list(store, "-w", "ratio<=0.6667", "--json"))) == 2
    assert _names(_list(store, "-w", "ratio=0.66666666", "--json")) == []  # more digits: compared to 1e-9
    res = _list(store, "-w", "delta_bar>abc")
    assert res.exit_code == 2 and "> needs a number" in res.output


def test_every_header_sorts_and_limit_or_last_cut(store):
    by_date = _names(_list(store, "--json"))
    assert _names(_list(store, "--sort", "-date", "--json")) == by_date[::-1]
    assert _names(_list(store, "--sort", "id", "--json")) == sorted(by_date)
    assert _names(_list(store, "--sort", "-experiment", "--json"))[:2] == by_date[2:]
    assert _names(_list(store, "--limit", "2", "--json")) == by_date[:2]
    assert _names(_list(store, "--last", "1", "--json")) == by_date[-1:]
    assert _names(_list(store, "--sort", "-date", "--limit", "1", "--json")) == by_date[-1:]
    assert "2 of 4 runs" in _list(store, "--last", "2").output
    for args in (["--limit", "1", "--last", "1"], ["--limit", "0"]):
        assert _list(store, *args).exit_code == 2


def test_an_unknown_status_is_refused_in_one_line(store):
    res = CliRunner().invoke(app, ["list", str(store), "--status", "complete"])
    assert res.exit_code == 2 and res.stdout == "" and len(res.stderr.splitlines()) == 1
    assert "did you mean completed" in res.stderr
    wide = _list(store, columns=400).output
    assert "left out" not in wide and "effector_cost_integral" in wide
    assert "left out" in _list(store, columns=70).output


def test_table_wraps_at_spaces_and_drops_optional_columns():
    rows = [["a", "one two three four", "x" * 10]]
    text = table(["id", "words", "extra"], rows, width=12, wrap=("words",), optional=("extra",))
    lines = text.splitlines()
    assert lines[2:5] == ["a   one two", "    three", "    four"] and "extra" in text[text.index("left out") :]
    assert all(len(line) <= 12 for line in lines)
    assert table(["id", "words"], [["a", "b c"]]).splitlines()[2] == "a   b c"  # no width: no limit
    too_narrow = table(["id", "words"], [["a", "abcdefghij k"]], width=5, wrap=("words",)).splitlines()
    assert too_narrow[2:] == ["a   abcdefghij", "    k"]  # wider than asked rather than a cut word
