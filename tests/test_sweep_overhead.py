"""The per-run work outside the kernel, made cheap without changing what it produces (issue 13).

- a plain config dict becomes the Config dataclass without OmegaConf, exactly as OmegaConf's merge builds it;
- a sweep's summary files are rewritten each time the rows double (linear in the sweep size);
- a run of a new id is written without fsync; replacing a stored run fsyncs;
- URL stores are refused in one line.
"""

import pytest
from omegaconf import OmegaConf

import icelab.store.atomic as atomic
import icelab.store.sweep as sweep_mod
from icelab.cfgutil import build_plain, coerce
from icelab.composition.compose import compose_config, to_plain
from icelab.config import CommandConfig, Config
from icelab.sim.setup import to_config
from icelab.store import StoreError, SweepDir, commit_run, ensure_writable, load_sweep


def _omegaconf(cls, plain):
    return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cls), plain))


CASES = [
    ("sim1", []),
    ("sim1", ["controller=indipi"]),
    ("sim1", ["controller=proportional", "seed=4"]),
    ("sim2", ["delta_bar=5", "sim.duration_s=10", "trim.V_fps=1100"]),  # ints in float fields
    ("sim2", ["controller.indipi.K_rate_per_s=[3,4,5]", "controller.adp.learn=false"]),
]


@pytest.mark.parametrize(("experiment", "overrides"), CASES)
def test_a_plain_config_is_built_as_omegaconf_builds_it(experiment, overrides):
    plain = to_plain(compose_config(experiment, overrides))
    fast = build_plain(Config, plain)
    assert fast is not None
    assert repr(fast) == repr(_omegaconf(Config, plain))  # repr: 5 and 5.0 differ
    assert repr(to_config(plain)) == repr(fast)


def test_partial_and_unusual_input():
    partial = {"sim": {"seed": 3, "dt_s": 1}, "command": {"alpha_filter_num": [1]}}
    assert repr(build_plain(Config, partial)) == repr(_omegaconf(Config, partial))
    for odd in (
        {"nope": 1},  # unknown key: OmegaConf words the error
        {"sim": {"dt_s": "0.02"}},  # a string for a float
        {"sim": {"seed": 1.0}},  # a float for an int
        {"sim": {"dt_s": True}},  # a bool for a float
        {"sim": None},
        {"controller": {"indipi": {"K_rate_per_s": [1, "a", 2]}}},
    ):
        assert build_plain(Config, odd) is None, odd
    assert to_config({"sim": {"dt_s": "0.02"}}).sim.dt_s == 0.02  # OmegaConf still converts what it can
    with pytest.raises(Exception, match="nope"):
        to_config({"nope": 1})
    with pytest.raises(ValueError, match="CommandConfig"):
        coerce(CommandConfig, {"alpha_noise_sample_s": "soon"})
    assert repr(coerce(CommandConfig, {"mu_amp_deg": 6})) == repr(_omegaconf(CommandConfig, {"mu_amp_deg": 6}))


def test_the_summary_is_written_in_linear_time(tmp_path, monkeypatch):
    n = 100
    jobs = [{"overrides": [f"seed={i}"], "run_id": f"r{i}"} for i in range(n)]
    sweep = SweepDir.create(tmp_path, "sim1", ["seed=range(0,100)"], jobs)
    monkeypatch.setattr(sweep_mod, "SUMMARY_EVERY_S", 0.0)
    written = []
    real = SweepDir._write_summary
    monkeypatch.setattr(SweepDir, "_write_summary", lambda self: written.append(len(self.rows)) or real(self))
    for i in range(n):
        sweep.record(f"r{i}", [f"seed={i}"], None, status="completed", metrics={"rms_alpha_err_deg": 0.1 * i})
    assert written == [1, 2, 4, 8, 16, 32, 64]  # each time the rows double
    assert sum(written) <= 2 * n
    sweep.write_summary()  # what run_sweep does at the end
    _, summary = load_sweep(sweep.path)
    assert len(summary) == n and summary["m.rms_alpha_err_deg"].iloc[-1] == pytest.approx(9.9)
    assert list(summary["seed"]) == list(range(n))

    monkeypatch.setattr(sweep_mod, "SUMMARY_EVERY_S", 3600.0)  # and at most one rewrite per interval
    written.clear()
    again = SweepDir.create(tmp_path, "sim1", ["seed=range(0,100)"], jobs)
    for i in range(n):
        again.record(f"r{i}", [f"seed={i}"], None, status="completed")
    assert written == [1]


def _commit(root, status="completed"):
    return commit_run(
        root, "x-adp-0123456789", config={"a": 1}, overrides={}, meta={}, status={"status": status}, log=""
    )


@pytest.mark.reliability
def test_only_a_replacement_is_fsynced(tmp_path, monkeypatch):
    calls = []
    real = atomic.os.fsync
    monkeypatch.setattr(atomic.os, "fsync", lambda fd: calls.append(fd) or real(fd))
    _commit(tmp_path, "failed")
    assert calls == []  # a new id: nothing earlier at stake
    _commit(tmp_path, "failed")
    assert len(calls) >= 3  # files, manifest, directories: the earlier run must survive a power cut


@pytest.mark.reliability
@pytest.mark.parametrize("url", ["s3://bucket/prefix", "gcs://b/p", "file:///tmp/x", "memory://x"])
def test_url_stores_are_refused(url, tmp_path):
    from pathlib import Path

    with pytest.raises(StoreError, match="URLs .* are not run stores"):
        ensure_writable(Path(url))
    assert ensure_writable(tmp_path / "c:d") == tmp_path / "c:d"  # a colon inside a path is fine


def test_a_prestarted_pool_is_handed_out_once_and_discarded_if_unused(monkeypatch):
    from concurrent.futures import ThreadPoolExecutor

    import icelab.batch.worker as worker
    from icelab.batch.executors import Prestarted

    warmed, made = [], []
    monkeypatch.setattr(worker, "warm_up", lambda cfg: warmed.append(cfg["sim"]["seed"]))

    def factory():
        made.append(ThreadPoolExecutor(1))
        return made[-1]

    pre = Prestarted(factory, 2, {"sim": {"seed": 7}})
    assert len(made) == 1  # made at once
    assert pre() is made[0] and pre() is made[1]  # the warm one first, then fresh ones
    made[0].shutdown(wait=True)
    assert warmed == [7, 7]  # one warm-up per worker
    pre.discard()  # taken: nothing to do
    unused = Prestarted(factory, 1, {"sim": {"seed": 1}})
    unused.discard()
    assert unused.first is None and made[2]._shutdown


def test_the_worker_side_never_imports_the_runner():
    """No import circle runner <-> worker (issue 14): the worker and the store writer stand alone."""
    import ast
    from pathlib import Path

    import icelab.batch.storing as storing
    import icelab.batch.worker as worker

    for mod in (worker, storing):
        tree = ast.parse(Path(mod.__file__).read_text())
        names = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        names |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert not {n for n in names if n and n.startswith("icelab.batch.runner")}, mod.__name__


def test_a_pool_worker_ends_without_the_interpreter_teardown(tmp_path):
    """The sweep's shutdown waits for its workers to exit; a worker with numba loaded spent ~0.2 s tearing the
    interpreter down. Source of truth: an object kept alive in the worker, whose __del__ (run by that teardown)
    writes a file; a plain spawned process without the pool initializer does write it."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from sweep_fakes import leave_teardown_marker

    from icelab.batch.executors import process_pool

    ex = process_pool(1)()
    marked = tmp_path / "pool_worker"
    ex.submit(leave_teardown_marker, str(marked)).result()
    procs = list(ex._processes.values())
    ex.shutdown(wait=True)
    assert [p.exitcode for p in procs] == [0] and not marked.exists()
    plain = tmp_path / "plain_worker"  # the control: the same task in a pool without icelab's initializer
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as bare:
        bare.submit(leave_teardown_marker, str(plain)).result()
    assert plain.read_text() == "torn down"
