"""Scale-out on a real dask LocalCluster with worker processes: workers write their runs into a shared store.

One 2-worker cluster serves the module (start-up is most of the time); fakes of sweep_fakes keep runs short.
"""

import os
from pathlib import Path

import pytest
from sweep_fakes import KillOnce, fake_task

import icelab.batch.runner as runner
from icelab.batch.executors import DaskExecutor, make_executor
from icelab.batch.experiment import run_sweep
from icelab.batch.runner import make_spec, run_batch
from icelab.batch.worker import SHARE_DIR, drop_stale_tokens, execute_and_store, token_text
from icelab.composition.compose import to_plain
from icelab.composition.sweep import compose_sweep
from icelab.store import list_runs, load_run, load_sweep
from icelab.store.atomic import verify_manifest

distributed = pytest.importorskip("distributed")

RUN_FILES = {"config.yaml", "overrides.yaml", "meta.json", "metrics.json", "status.json", "run.log", "manifest.json"}


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as lc:
        yield lc


@pytest.fixture
def dask(cluster):
    ex = DaskExecutor(cluster.scheduler_address)
    yield ex
    ex.close()


@pytest.fixture
def no_client_store(monkeypatch):
    """The client must not store anything itself: a shared store gets only the small record back."""

    def refuse(*args, **kwargs):
        raise AssertionError("the client stored a run")

    monkeypatch.setattr(runner, "store_outcome", refuse)


def _jobs(sweep, extra=("sim.duration_s=0.2",)):
    return [(job, to_plain(cfg)) for job, cfg in compose_sweep("sim1", [*sweep, *extra])]


def _specs(sweep, extra=("sim.duration_s=0.2",)):
    return [make_spec("sim1", job, cfg) for job, cfg in _jobs(sweep, extra)]


def _worker_pids(dask):
    return set(dask.client.run(os.getpid).values())


def test_shared_store_sweep_stores_every_run_once(dask, tmp_path, no_client_store):
    dask.prepare(tmp_path)
    assert dask.share and (tmp_path / SHARE_DIR / dask.share).is_file()
    assert dask.mode_line.startswith("store: shared, 2 workers")
    specs = _specs(["delta_bar=1,13,99,2,3,4"])
    report = run_batch(specs, tmp_path, task=fake_task, executor=dask, jobs=4)
    by = {r.spec.run_id: r for r in report.records}
    assert {r.spec.config["controller"]["adp"]["delta_bar"]: r.status for r in report.records} == {
        1.0: "completed",
        13.0: "failed",
        99.0: "diverged",
        2.0: "completed",
        3.0: "completed",
        4.0: "completed",
    }
    stored = list_runs(tmp_path)
    assert sorted(r.run_id for r in stored) == sorted(by)  # every run once, under its own id
    workers = _worker_pids(dask)
    for run in stored:
        assert run.path == tmp_path.resolve() / run.run_id
        assert RUN_FILES <= {p.name for p in run.path.iterdir()}
        assert verify_manifest(run.path) == ""
        assert run.meta["pid"] in workers and run.meta["pid"] != os.getpid()  # written by a worker
        assert run.status["status"] == by[run.run_id].status
        assert by[run.run_id].metrics == run.metrics  # the record carried the metrics
    assert not list(tmp_path.glob(".tmp-*")) and not list(tmp_path.glob(".trash-*"))


def test_a_real_sweep_through_the_cli_on_a_shared_store(cluster, tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from icelab.cli.main import app

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(runner, "store_outcome", lambda *a, **k: pytest.fail("the client stored a run"))
    args = ["run", "sim1", "-m", "seed=1,2", "sim.duration_s=0.2", "--executor", "dask"]
    res = CliRunner().invoke(app, [*args, "--address", cluster.scheduler_address, "--out", "store"])
    assert res.exit_code == 0, res.output
    assert "store: shared, 2 workers write their runs into" in res.stderr
    runs = list_runs(tmp_path / "store")
    assert len(runs) == 2 and all(r.status["status"] == "completed" for r in runs)
    for run in runs:  # the real engine's files, readable back
        result = load_run(run.path)
        assert result.status == "completed" and len(result.data["t_s"]) == 20
    (sweep,) = (tmp_path / "store" / "sweeps").iterdir()
    _, summary = load_sweep(sweep)
    assert sorted(summary["seed"]) == [1, 2] and set(summary["status"]) == {"completed"}
    assert not list((tmp_path / "store" / SHARE_DIR).iterdir())  # the client removed its token


@pytest.mark.reliability
def test_a_second_client_reuses_what_the_workers_finished(cluster, tmp_path, no_client_store):
    jobs = _jobs(["delta_bar=1,2,3,4"])
    first = DaskExecutor(cluster.scheduler_address).prepare(tmp_path)
    try:
        report, sweep = run_sweep("sim1", ["delta_bar=1,2"], jobs[:2], tmp_path, executor=first, task=fake_task)
    finally:
        first.close()
    assert [r.reused for r in report.records] == [False, False]
    second = DaskExecutor(cluster.scheduler_address).prepare(tmp_path)
    try:
        report, again = run_sweep("sim1", ["delta_bar=1,2,3,4"], jobs, tmp_path, executor=second, task=fake_task)
        # a run finished by any worker since this client looked is reused by the worker itself
        spec = make_spec("sim1", *jobs[3])
        before = (tmp_path / spec.run_id / "manifest.json").stat().st_mtime_ns
        args = (fake_task, spec.config, str(tmp_path.resolve()), spec, second.share)
        out = second.client.submit(execute_and_store, *args).result()
    finally:
        second.close()
    assert {r.spec.config["controller"]["adp"]["delta_bar"]: r.reused for r in report.records} == {
        1.0: True,
        2.0: True,
        3.0: False,
        4.0: False,
    }
    assert out.reused and out.status == "completed" and out.result is None
    assert (tmp_path / spec.run_id / "manifest.json").stat().st_mtime_ns == before
    assert len(list_runs(tmp_path)) == 4
    _, summary = load_sweep(again.path)
    assert len(summary) == 4 and set(summary["status"]) == {"completed"}


@pytest.mark.reliability
def test_a_killed_worker_run_is_retried_without_duplicate_or_half_run(dask, tmp_path, no_client_store):
    markers = tmp_path / "markers"
    markers.mkdir()
    store = tmp_path / "store"
    dask.prepare(store)
    specs = _specs(["seed=1,2"])
    report = run_batch(specs, store, task=KillOnce(str(markers)), executor=dask, jobs=2)
    assert [r.status for r in report.records] == ["completed", "completed"]
    killed = {int(p.name): int(p.read_text()) for p in markers.iterdir()}  # seed -> the worker its first try killed
    assert len(killed) >= 1  # each first attempt died in the middle of its write
    runs = list_runs(store)
    assert sorted(r.run_id for r in runs) == sorted(s.run_id for s in specs)
    for run in runs:  # written by another worker than the one that died on it (which may have written the other)
        seed = int(next(o for o in run.overrides["overrides"] if o.startswith("seed="))[5:])
        assert verify_manifest(run.path) == "" and run.meta["pid"] != killed.get(seed)
    assert not list(store.glob(".tmp-*")) and not list(store.glob(".trash-*"))


def test_no_shared_store_brings_results_back(dask, tmp_path, monkeypatch):
    stored_here = []
    real = runner.store_outcome
    monkeypatch.setattr(runner, "store_outcome", lambda *a: stored_here.append(a[1].run_id) or real(*a))
    dask.want = "no"
    dask.prepare(tmp_path)
    assert dask.share is None and "results come back whole" in dask.mode_line
    specs = _specs(["delta_bar=1,2"])
    run_batch(specs, tmp_path, task=fake_task, executor=dask, jobs=2)
    assert sorted(stored_here) == sorted(s.run_id for s in specs)
    assert all(r.meta["pid"] != os.getpid() for r in list_runs(tmp_path))  # the worker's pid, stored here


def test_a_worker_that_does_not_see_the_store_sends_the_run_back(tmp_path):
    (spec,) = _specs(["delta_bar=1"])
    out = execute_and_store(fake_task, spec.config, str(tmp_path), spec, share="no-such-token")
    assert out.path is None and out.result is not None and out.status == "completed"
    assert not list_runs(tmp_path)
    (tmp_path / SHARE_DIR).mkdir()
    (tmp_path / SHARE_DIR / "tok").write_text("x")
    out = execute_and_store(fake_task, spec.config, str(tmp_path), spec, share="tok")
    assert out.result is None and Path(out.path) == tmp_path / spec.run_id


@pytest.mark.reliability
def test_tokens_left_by_killed_clients_of_this_host_are_dropped(tmp_path):
    """A client killed before it removed its token leaves it in <store>/.share; the next client removes the tokens
    of this host's dead clients, and keeps those of live clients and of other hosts (it cannot tell those)."""
    import subprocess
    import sys

    share = tmp_path / SHARE_DIR
    share.mkdir()
    code = "import sys; from icelab.batch.worker import token_text; open(sys.argv[1], 'w').write(token_text())"
    subprocess.run([sys.executable, "-c", code, str(share / "dead")], check=True)  # its pid is gone now
    (share / "live").write_text(token_text())
    dead_pid = (share / "dead").read_text().split()[-1]
    (share / "elsewhere").write_text(f"icelab client on some-other-host pid {dead_pid}\n")  # its pid, not here
    (share / "odd").write_text("not a token")
    assert drop_stale_tokens(share) == ["dead"]
    assert sorted(p.name for p in share.iterdir()) == ["elsewhere", "live", "odd"]


@pytest.mark.reliability
def test_a_fifo_in_the_share_is_skipped_not_read(tmp_path):
    import os

    from faults import bounded

    share = tmp_path / SHARE_DIR
    share.mkdir()
    os.mkfifo(share / "trap")  # opening it for reading blocks until a writer comes
    (share / "link").symlink_to(share / "trap")
    assert bounded(lambda: drop_stale_tokens(share)) == []
    assert sorted(p.name for p in share.iterdir()) == ["link", "trap"]


@pytest.mark.reliability
def test_a_worker_with_other_code_refuses_the_run(tmp_path):
    import dataclasses

    (spec,) = _specs(["delta_bar=1"])
    out = execute_and_store(fake_task, spec.config, str(tmp_path), dataclasses.replace(spec, reuse_key="x-y"))
    assert out.status == "failed" and "other icelab code" in out.reason and not list_runs(tmp_path)


@pytest.mark.reliability
def test_blind_workers_and_bad_values(cluster, tmp_path, monkeypatch):
    """The client's decision when a worker answers that it does not see the token (the answers are patched in:
    every worker of a LocalCluster sees this machine's files; the worker's own check is tested above)."""
    with pytest.raises(ValueError, match="--shared-store must be one of auto, yes, no"):
        DaskExecutor(cluster.scheduler_address, shared="maybe")
    for want in ("auto", "yes"):
        ex = DaskExecutor(cluster.scheduler_address, shared=want)
        real_run = ex.client.run
        monkeypatch.setattr(ex.client, "run", lambda fn, *a, run=real_run: {k: False for k in run(fn, *a)})
        try:
            if want == "yes":
                with pytest.raises(ValueError, match="--shared-store yes: 2 of 2 workers do not see"):
                    ex.prepare(tmp_path)
            else:
                assert ex.prepare(tmp_path).share is None
                assert ex.mode_line.endswith("2 of 2 workers do not see it, so results come back whole")
        finally:
            ex.close()
        assert not list((tmp_path / SHARE_DIR).iterdir())
    with pytest.raises(ValueError, match="needs --address"):
        make_executor("dask", 2, None, tmp_path)


@pytest.mark.reliability
def test_a_worker_with_several_threads_is_refused():
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=True, dashboard_address=None, silence_logs=40
    ) as lc:
        with pytest.raises(ValueError, match=r"has 2 threads: .* --nthreads 1") as err:
            make_executor("dask", 2, lc.scheduler_address)
    assert "\n" not in str(err.value)


def _silent_listener():
    """A TCP port that takes connections and never answers, as an HTTP server waiting for its request line: the
    kernel completes the handshake of a listening socket's backlog without accept(), and nothing closes them."""
    import socket

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    return srv


@pytest.mark.reliability
def test_a_dask_address_that_is_not_a_scheduler_is_one_line_and_bounded(tmp_path):
    """issue 28: `--address http://...` left an unclosed client that printed a traceback 20 s later; a tcp port that
    is not dask hung for minutes (distributed waits for the handshake without a bound). Each case runs in its own
    process, bounded, so a hang fails the test instead of stalling the suite."""
    import subprocess
    import sys

    srv = _silent_listener()
    code = (
        "import sys; import icelab.batch.executors as ex; ex.CONNECT_TIMEOUT_S = 1.0\n"
        "try: ex.make_executor('dask', 2, sys.argv[1])\n"
        "except ValueError as e: print(e)\n"
    )
    silent = f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    expect = {
        "http://127.0.0.1:9": "--address http://127.0.0.1:9: unknown address scheme 'http'",
        silent: f"cannot reach the dask scheduler at {silent}: no dask scheduler answered within 1 s",
    }
    for address, line in expect.items():
        res = subprocess.run(
            [sys.executable, "-c", code, address], capture_output=True, text=True, timeout=40, cwd=tmp_path
        )
        assert res.stdout.startswith(line), res.stdout
        assert "Traceback" not in res.stderr and "Exception ignored" not in res.stderr, res.stderr
    srv.close()
