"""Issue 12, item 7: damaged runs are damaged everywhere (one line, never reused); icelab check [--repair]."""

import pytest
from faults import fake_cli, make_unreadable, small_tmpfs  # noqa: F401 (fake_cli is the cli fixture)

from icelab.store import list_runs, read_run
from icelab.store.check import check_store

pytestmark = pytest.mark.reliability
SHORT = "sim.duration_s=0.2"


def _one_run(cli, tmp_path, *extra):
    res = cli("run", "sim1", SHORT, *extra)
    assert res.exit_code == 0, res.output
    (run,) = [r for r in list_runs(tmp_path / "runs") if r.overrides["overrides"] == [SHORT, *extra]]
    return run.path


DAMAGE = {
    "garbage status.json": ("status.json", b"\x00\xffnot json"),
    "status.json a list": ("status.json", b"[1, 2]"),
    "truncated parquet": ("timeseries.parquet", None),
    "bad config.yaml": ("config.yaml", b"a: [unclosed"),
    "bad meta.json": ("meta.json", b"{"),
    "no parquet": ("timeseries.parquet", "unlink"),
    "no metrics": ("metrics.json", "unlink"),
    "same-size edit": ("config.yaml", "flip"),
}


def _damage(path, how):
    name, content = DAMAGE[how]
    f = path / name
    if content is None:
        f.write_bytes(f.read_bytes()[:100])
    elif content == "unlink":
        f.unlink()
    elif content == "flip":
        data = bytearray(f.read_bytes())
        data[-2] ^= 1
        f.write_bytes(bytes(data))
    else:
        f.write_bytes(content)


@pytest.mark.parametrize("how", list(DAMAGE))
def test_a_damaged_run_is_damaged_everywhere(cli, tmp_path, how):
    path = _one_run(cli, tmp_path)
    _damage(path, how)
    assert read_run(path, hashes=True).status["status"] == "damaged"

    listed = cli("list")  # list checks sizes, not hashes (it would read every time series)
    assert listed.exit_code == 0 and path.name in listed.output
    assert ("damaged" in listed.output) == (how != "same-size edit")

    for args in (("show", path.name), ("report", path.name)):
        res = cli(*args)
        assert res.exit_code != 0 and "Traceback" not in res.output, res.output
        (line,) = res.stderr.strip().splitlines()
        assert "damaged" in line

    again = cli("run", "sim1", SHORT)  # dedup: rerun, not reused; the damaged run is replaced
    assert again.exit_code == 0 and "reused" not in again.output
    assert read_run(path, hashes=True).status["status"] == "completed"


def test_resume_reruns_damaged_runs(cli, tmp_path):
    first = cli("run", "sim1", "-m", "seed=0,1", SHORT)
    assert first.exit_code == 0, first.output
    victim = sorted(p for p in (tmp_path / "runs").iterdir() if p.name.startswith("sim1-"))[0]
    _damage(victim, "truncated parquet")
    res = cli("run", "sim1", "-m", "seed=0,1", SHORT, "--resume")
    assert res.exit_code == 0, res.output
    assert "(1 reused)" in res.output
    assert read_run(victim, hashes=True).status["status"] == "completed"


def test_check_lists_and_repairs(cli, tmp_path):
    good = _one_run(cli, tmp_path)
    bad = _one_run(cli, tmp_path, "seed=3")
    _damage(bad, "truncated parquet")
    runs = tmp_path / "runs"
    (runs / f".tmp-{good.name}-0123456789ab").mkdir()
    (runs / "sweeps" / "x").mkdir(parents=True)
    (runs / "sweeps" / "x" / ".summary.parquet.tmp").write_bytes(b"")

    res = cli("check")
    assert res.exit_code == 1, res.output
    kinds = sorted(line.split()[0] for line in res.output.splitlines()[:-2])
    assert kinds == ["damaged", "leftover", "leftover"]
    assert "2 runs checked" in res.output and "1 damaged" in res.output

    fixed = cli("check", "--repair")
    assert fixed.exit_code == 0, fixed.output
    assert check_store(runs) == (1, [])
    assert [p.name.rsplit("-", 1)[0] for p in (runs / ".damaged").iterdir()] == [bad.name]
    assert read_run(good, hashes=True).status["status"] == "completed"


def test_check_needs_a_directory(cli, tmp_path):
    (tmp_path / "afile").write_text("")
    for target in ("nothing", "afile"):
        res = cli("check", target)
        assert res.exit_code == 2 and res.stderr.startswith("error: no run store")


def test_a_run_without_manifest_is_read_but_never_reused(cli, tmp_path):
    path = _one_run(cli, tmp_path)
    (path / "manifest.json").unlink()
    assert read_run(path, hashes=True).status["status"] == "completed"
    (path / "config.yaml").write_text("a: [unclosed")
    res = cli("report", path.name)
    assert res.exit_code == 2 and len(res.stderr.strip().splitlines()) == 1 and "damaged" in res.stderr
    again = cli("run", "sim1", SHORT)
    assert again.exit_code == 0 and "reused" not in again.output
    assert (path / "manifest.json").is_file()


def test_an_unreadable_run_directory_is_named_and_skipped(cli, tmp_path, monkeypatch):
    good = _one_run(cli, tmp_path)
    victim = tmp_path / "runs" / f"{good.name[:-10]}0000000000"  # another user's run, mode 000
    victim.mkdir()
    (victim / "status.json").write_text('{"status": "completed"}')
    make_unreadable(victim, monkeypatch)
    note = f"skipped 1 unreadable entries: {victim.name} (Permission denied)"

    listed = cli("list")
    assert listed.exit_code == 0 and good.name in listed.stdout and note in listed.stdout, listed.output
    as_json = cli("list", "--json")
    assert as_json.exit_code == 0 and as_json.stdout.count('"run_id"') == 1 and note in as_json.stderr
    checked = cli("check")
    assert checked.exit_code == 1, checked.output
    assert f"unreadable  runs/{victim.name}: Permission denied" in checked.stdout
    assert "1 runs checked" in checked.stdout
    repaired = cli("check", "--repair")
    assert repaired.exit_code == 1 and isinstance(repaired.exception, SystemExit) and victim.exists()
    shown = cli("show", good.name[:-10])  # the prefix matches both: the readable one is the run
    assert shown.exit_code == 0, shown.output
    refused = cli("show", victim)
    assert refused.exit_code == 2 and "cannot read" in refused.stderr and "Traceback" not in refused.output
    swept = cli("run", "sim1", "-m", "seed=3,4", SHORT)
    assert swept.exit_code == 0, swept.output
    reported = cli("report", good.name)
    assert reported.exit_code == 0, reported.output


def test_repair_on_a_read_only_store_is_one_line_a_finding(cli):
    import subprocess

    with small_tmpfs("8m") as mnt:
        store = mnt / "runs"
        res = cli("run", "sim1", SHORT, "--out", store)
        assert res.exit_code == 0, res.output
        (run,) = list_runs(store)
        _damage(run.path, "truncated parquet")
        subprocess.run(["mount", "-o", "remount,ro", str(mnt)], check=True)
        try:
            fixed = cli("check", store, "--repair")
        finally:
            subprocess.run(["mount", "-o", "remount,rw", str(mnt)], check=True)
        assert fixed.exit_code == 1 and isinstance(fixed.exception, SystemExit), fixed.output
        (line, _, _) = fixed.stdout.strip().splitlines()
        assert line.startswith("damaged") and "cannot repair: Read-only file system" in line
        assert read_run(run.path).damaged  # left where it was


ODD_SWEEPS = {
    "a list": b"- a\n- b\n",
    "a string": b"just words\n",
    "not UTF-8": b"\xff\xfe\x00",
    "not YAML": b"a: [unclosed\n",
    "its hash, jobs not a list": b"HASH\njobs: 3\n",
    "its hash, a job without overrides": b"HASH\njobs: [{run_id: x}]\n",
    "a FIFO": None,
}


@pytest.mark.parametrize("how", list(ODD_SWEEPS))
def test_an_odd_sweep_definition_is_skipped_by_resume_and_refused_by_report(cli, tmp_path, how):
    import os

    first = cli("run", "sim1", "-m", "seed=0,1", SHORT)
    assert first.exit_code == 0, first.output
    sweeps = tmp_path / "runs" / "sweeps"
    (real,) = sweeps.iterdir()
    digest = next(line for line in (real / "sweep.yaml").read_text().splitlines() if "definition_hash" in line)
    odd = sweeps / "99999999-999999-sim1-odd"  # newer than the real one
    odd.mkdir()
    if ODD_SWEEPS[how] is None:
        os.mkfifo(odd / "sweep.yaml")  # reading it would block
    else:
        body = ODD_SWEEPS[how].replace(b"HASH", f"created: '9999'\n{digest}".encode())
        (odd / "sweep.yaml").write_bytes(body)
    resumed = cli("run", "sim1", "-m", "seed=0,1", SHORT, "--resume")
    assert resumed.exit_code == 0 and "(2 reused)" in resumed.output, resumed.output
    assert str(real.name) in resumed.output
    if ODD_SWEEPS[how] is not None and not how.startswith("its hash"):  # a mapping with odd jobs is reported
        res = cli("report", odd)
        assert res.exit_code == 2 and "Traceback" not in res.output, res.output
        *_, line = res.stderr.strip().splitlines()  # after the progress line
        assert line.startswith("error: cannot report"), line


@pytest.mark.parametrize("how", [".locks a file", "the lock a dangling symlink"])
def test_a_lock_the_store_refuses_is_one_line_before_a_single_run(cli, tmp_path, how):
    probe = cli("run", "sim1", SHORT, "--out", tmp_path / "probe")  # the run's id
    (run_id,) = [p.name for p in (tmp_path / "probe").iterdir() if not p.name.startswith(".")]
    store = tmp_path / "runs"
    store.mkdir()
    if how == ".locks a file":
        (store / ".locks").write_text("")
    else:
        (store / ".locks").mkdir()
        (store / ".locks" / f"{run_id}.lock").symlink_to(tmp_path / "nowhere")
    res = cli("run", "sim1", SHORT)
    assert probe.exit_code == 0 and res.exit_code == 1 and isinstance(res.exception, SystemExit), res.output
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith(f"error: cannot lock run {run_id}") and not (store / run_id).exists()


WRITER = """
import sys
from pathlib import Path
from icelab.store.atomic import id_lock
root, run_id = Path(sys.argv[1]), sys.argv[2]
with id_lock(root, run_id):  # a writer in the middle of its write: its temp dir and trash copy exist
    (root / f".tmp-{run_id}-0123456789ab").mkdir()
    (root / run_id).rename(root / f".trash-{run_id}-0123456789ab")
    print("writing", flush=True)
    sys.stdin.readline()
"""


def test_check_leaves_a_live_write_alone(cli, tmp_path):
    from faults import bounded, python

    path = _one_run(cli, tmp_path)
    writer = python(WRITER, path.parent, path.name)
    try:
        assert writer.stdout.readline().strip() == "writing", writer.stderr.read()
        for args in (("check",), ("check", "--repair")):
            res = bounded(lambda a=args: cli(*a))  # never waits for the writer's lock
            assert res.exit_code == 0 and res.output.strip().startswith("0 runs checked"), res.output  # no finding
        assert (path.parent / f".tmp-{path.name}-0123456789ab").is_dir()
        assert (path.parent / f".trash-{path.name}-0123456789ab").is_dir()
    finally:
        writer.communicate("\n", timeout=20)
