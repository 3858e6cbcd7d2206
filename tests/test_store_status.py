"""Issue 28, items 1 and 2: the store's status is the only status. metrics.json carries the flight's own
"status" key; no reader lets it stand for the store's (damaged, failed) status."""

import csv
import io
import json
import re
import shutil

import pytest
import sweep_fakes
from faults import fake_cli  # noqa: F401 (fake_cli is the cli fixture)
from typer.testing import CliRunner

import icelab
import icelab.batch.runner as runner
from icelab.cli.main import app
from icelab.report import write_runs_page
from icelab.store import StoreError, list_runs

pytestmark = pytest.mark.reliability
SHORT = "sim.duration_s=0.2"


def _append(text):
    return lambda b: b + text


TAMPER = {  # every file of a run, each edit changing its size (what icelab list checks without hashes)
    "metrics.json": lambda b: json.dumps({**json.loads(b), "rms_alpha_err_deg": 111.0}).encode(),
    "status.json": lambda b: b.replace(b'"completed"', b'"diverged"'),
    "config.yaml": _append(b"# edited\n"),
    "overrides.yaml": _append(b"# edited\n"),
    "meta.json": lambda b: b.replace(b'"seed"', b'"seed_"'),
    "timeseries.parquet": lambda b: b[:-8] + b"PAR1",
    "run.log": _append(b"edited\n"),
    "manifest.json": lambda b: b[: len(b) // 2],
}


def _statuses_in_page(page):
    rows = re.findall(r'<tr(?: class="bad")?><td>(?:<a href="[^"]*">)?([^<]+)(?:</a>)?</td><td>([^<]*)</td>', page)
    return dict(rows)


def _readers(store, invoke, tmp_path):
    """{reader: {run_id: status}} from every reader of the store."""
    frame = icelab.load_runs(store)
    out = {"load_runs": dict(zip(frame["run_id"], frame["status"], strict=True))}
    listed = invoke("list", store, "--json")
    assert listed.exit_code == 0, listed.output
    out["list --json"] = {r["run_id"]: r["status"] for r in json.loads(listed.stdout)}
    listed = invoke("list", store, "--csv")
    out["list --csv"] = {r["run_id"]: r["status"] for r in csv.DictReader(io.StringIO(listed.stdout))}
    listed = invoke("list", store)
    assert listed.exit_code == 0, listed.output
    lines = listed.stdout.splitlines()
    at = lines[0].index(" status ") + 1  # the column's offset (overrides hold spaces)
    ids = set(out["load_runs"])
    out["list"] = {w[0]: line[at:].split()[0] for line in lines if (w := line.split()) and w[0] in ids}
    page = write_runs_page(store, tmp_path / "reports").read_text(encoding="utf-8")
    out["runs.html"] = _statuses_in_page(page)
    return out


def test_a_tampered_file_makes_the_run_damaged_in_every_reader(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runner_ = CliRunner()

    def invoke(*args):
        return runner_.invoke(app, [str(a) for a in args])

    assert invoke("run", "sim1", SHORT).exit_code == 0  # the real engine: its metrics.json has a "status"
    store = tmp_path / "runs"
    (good,) = list_runs(store)
    assert json.loads((good.path / "metrics.json").read_text())["status"] == "completed"
    tampered = {}
    for i, (name, edit) in enumerate(TAMPER.items()):
        copy = store / f"{good.run_id[:-10]}{i:010d}"
        shutil.copytree(good.path, copy)
        f = copy / name
        f.write_bytes(edit(f.read_bytes()))
        tampered[copy.name] = name

    want = {good.run_id: "completed", **dict.fromkeys(tampered, "damaged")}
    for reader, got in _readers(store, invoke, tmp_path).items():
        assert got == want, (reader, {tampered.get(k, k): v for k, v in got.items()})

    frame = icelab.load_runs(store)
    completed = frame[frame["status"] == "completed"]
    assert completed["rms_alpha_err_deg"].mean() == good.metrics["rms_alpha_err_deg"]  # no tampered value
    damaged = invoke("list", store, "--status", "damaged", "--json")
    assert sorted(r["run_id"] for r in json.loads(damaged.stdout)) == sorted(tampered)
    for run_id in tampered:
        with pytest.raises(StoreError, match="damaged"):
            icelab.load_run(run_id, store=store)


def test_a_failed_run_beside_completed_ones_is_listed_as_failed(cli, tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "default_task", lambda: sweep_fakes.engine_task)
    res = cli("run", "sim1", "-m", "delta_bar=1,13,99", SHORT)  # completed, failed (no metrics), diverged
    assert res.exit_code == 1, res.output
    store = tmp_path / "runs"
    by_delta = {o: r.run_id for r in list_runs(store) for o in r.overrides["overrides"] if o.startswith("delta")}
    want = {by_delta["delta_bar=1"]: "completed", by_delta["delta_bar=13"]: "failed"}
    want[by_delta["delta_bar=99"]] = "diverged"

    for reader, got in _readers(store, cli, tmp_path).items():
        assert got == want, reader
    for status in ("failed", "diverged", "completed"):
        listed = cli("list", "--status", status, "--json")
        assert [r["status"] for r in json.loads(listed.stdout)] == [status], listed.output
    page = (tmp_path / "reports" / "runs.html").read_text(encoding="utf-8")
    assert ">nan<" not in page
