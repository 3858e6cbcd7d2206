"""A fresh `icelab run` process does only what the run needs (issue 13): no scipy.signal, scipy.interpolate,
pandas, Hydra or OmegaConf on its path (its config from the compose cache), the same bits as the scipy functions
it no longer imports, the aero models from their disk cache, and `icelab warmup` (what `make install` runs)
compiling the fast engine."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys

import numpy as np
import pytest
from scipy import signal
from scipy.signal import lfilter
from scipy.signal import tf2ss as scipy_tf2ss
from typer.testing import CliRunner

from icelab.cli import warmup as warmup_mod
from icelab.cli.main import app
from icelab.scenario import butterworth
from icelab.scenario.shaping import tf2ss
from icelab.sim import model_cache
from icelab.sim.critic_diag import _first_order

HEAVY = ("scipy.signal", "scipy.interpolate", "scipy.optimize", "matplotlib", "jinja2", "pandas", "hydra", "omegaconf")


@pytest.mark.parametrize(
    "num,den",
    [([0.5], [5.0, 2.0, 0.5]), ([1.0], [1.0, 2.0, 3.0, 4.0]), ([0.0, 0.3, 1.0], [2.0, 1.0, 1.0]), ([1, 2], [3, 4, 5])],
)
def test_tf2ss_is_scipys_bit_for_bit(num, den):
    ours, theirs = tf2ss(num, den), scipy_tf2ss(num, den)
    for a, b in zip(ours, theirs, strict=True):
        assert a.shape == b.shape and np.array_equal(a, b)


def test_tf2ss_refuses_an_improper_filter():
    with pytest.raises(ValueError, match="Improper"):
        tf2ss([1.0, 2.0, 3.0], [1.0, 2.0])


@pytest.mark.parametrize("shape", [(3000, 7), (1200, 7, 7)])
def test_first_order_filter_is_lfilter_bit_for_bit_across_blocks(shape):
    rng = np.random.default_rng(3)
    x = rng.normal(size=shape) * 10.0 ** rng.uniform(-6, 6, size=shape)
    gain, decay = 0.0125, 0.9875
    zi, z = np.zeros((1, *shape[1:])), np.zeros(int(np.prod(shape[1:])))
    for start in range(0, shape[0], 700):  # blocks, the state carried from one to the next
        xs = x[start : start + 700]
        want, zi = lfilter([gain], [1.0, -decay], xs, axis=0, zi=zi)
        got = _first_order(np.ascontiguousarray(xs).reshape(len(xs), -1), gain, decay, z).reshape(xs.shape)
        assert np.array_equal(got, want)


@pytest.mark.parametrize("order", [2, 4, 6])
@pytest.mark.parametrize("cutoff_hz,dt_s", [(2.0, 0.01), (2.0, 0.02), (0.5, 0.001), (10.0, 0.0125), (49.0, 0.01)])
def test_butterworth_highpass_design_is_scipys_bit_for_bit(order, cutoff_hz, dt_s):
    want = signal.butter(order, cutoff_hz, btype="highpass", fs=1.0 / dt_s, output="sos")
    got = butterworth.butter_highpass_sos(order, cutoff_hz, 1.0 / dt_s)
    assert got.shape == want.shape and np.array_equal(got, want)
    assert np.array_equal(butterworth.sosfilt_zi(got), signal.sosfilt_zi(want))


@pytest.mark.parametrize("n", [28, 64, 1000, 5001])
@pytest.mark.parametrize("cutoff_hz,dt_s", [(2.0, 0.01), (0.3, 0.01), (8.0, 0.05)])
def test_sosfiltfilt_is_scipys_bit_for_bit(n, cutoff_hz, dt_s):
    rng = np.random.default_rng(n)
    sos = signal.butter(4, cutoff_hz, btype="highpass", fs=1.0 / dt_s, output="sos")
    x = np.cumsum(rng.normal(size=n)) * 10.0 ** rng.uniform(-6, 6) + rng.normal()  # a drifting signal
    assert np.array_equal(butterworth.sosfiltfilt(sos, x), signal.sosfiltfilt(sos, x))
    lowpass = signal.butter(3, 0.2, output="sos")  # an odd order: a first-order section (b2 = a2 = 0)
    assert np.array_equal(butterworth.sosfiltfilt(lowpass, x), signal.sosfiltfilt(lowpass, x))


def test_the_own_butterworth_refuses_what_it_does_not_design():
    with pytest.raises(ValueError, match="even"):
        butterworth.butter_highpass_sos(3, 2.0, 100.0)
    with pytest.raises(ValueError, match="cutoff"):
        butterworth.butter_highpass_sos(4, 50.0, 100.0)
    with pytest.raises(ValueError, match="padlen"):
        butterworth.sosfiltfilt(butterworth.butter_highpass_sos(4, 2.0, 100.0), np.ones(15))


def test_a_fresh_run_process_imports_nothing_heavy_it_does_not_need(tmp_path):
    code = (
        "import sys, json\n"
        "from icelab.cli.main import app\n"
        "try:\n"
        "    app(['run', 'sim1', 'sim.duration_s=1.0', '--force', '-o', sys.argv[1]])\n"
        "except SystemExit as e:\n"
        "    code = e.code\n"
        f"print(json.dumps([code, sorted(m for m in {HEAVY!r} if m in sys.modules)]))\n"
    )
    # 1 s: 100 rows, enough for the chatter high-pass (64 rows) of icelab.scenario.metrics
    for _ in range(2):  # the first may build the aero model cache (scipy.interpolate); the second reads it
        out = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, check=True)
    code_, heavy = json.loads(out.stdout.strip().splitlines()[-1])
    assert code_ == 0 and heavy == [], out.stderr


def test_a_sweep_client_leaves_the_simulator_to_its_workers(tmp_path):
    """`icelab run -m` hands its runs to pool workers and imports neither the simulator nor numba itself (~0.45 s
    of its CPU, on the cores where the workers start; the compile notice is a file check when the kernel is
    cached); the runs are flown and stored all the same."""
    code = (
        "import sys, json\n"
        "from icelab.cli.main import app\n"
        "if __name__ == '__main__':\n"
        "    try:\n"
        "        app(['run', 'sim1', '-m', 'seed=0,1', 'sim.duration_s=0.05', '--jobs', '1', '-o', sys.argv[1]])\n"
        "    except SystemExit as e:\n"
        "        code = e.code\n"
        "    mods = sorted(m for m in ('numba', 'icelab.sim.loop', 'icelab.fast.loop_nb') if m in sys.modules)\n"
        "    print(json.dumps([code, mods]))\n"
    )
    script = tmp_path / "client.py"
    script.write_text(code)
    out = subprocess.run([sys.executable, str(script), str(tmp_path / "runs")], capture_output=True, text=True)
    code_, imported = json.loads(out.stdout.strip().splitlines()[-1])
    assert code_ == 0 and imported == [], out.stderr
    assert len([p for p in (tmp_path / "runs").iterdir() if p.name.startswith("sim1-")]) == 2


def test_aero_models_from_the_cache_are_the_built_ones(tmp_path, monkeypatch):
    from icelab.aero import load_tables, make_aero_model
    from icelab.aero.tables import surrogate_path

    monkeypatch.setattr(model_cache, "CACHE_DIR", tmp_path)
    tables, path = load_tables("surrogate"), surrogate_path()
    built = []

    def build(t, kind):
        built.append(kind)
        return make_aero_model(t, kind)

    first = model_cache.cached_models(tables, path, ("linear", "cubic"), build)
    assert built == ["linear", "cubic"] and len(list(tmp_path.glob("*.pkl"))) == 1
    again = model_cache.cached_models(tables, path, ("linear", "cubic"), build)
    assert built == ["linear", "cubic"]  # read, not rebuilt

    def unread():  # a loader is called on a miss only: a hit was built from the same file bytes
        raise AssertionError("the tables were loaded on a cache hit")

    assert model_cache.cached_models(unread, path, ("linear", "cubic"), build).keys() == again.keys()
    assert model_cache.cached_models(lambda: tables, path, ("cubic",), build)["cubic"].kind == "cubic"
    assert built == ["linear", "cubic", "cubic"]  # another key: loaded and built
    for kind in ("linear", "cubic"):
        for a, b in zip(first[kind].kernel_args, again[kind].kernel_args, strict=True):
            assert np.array_equal(np.asarray(a), np.asarray(b))
        C1, J1 = first[kind].coefficients_and_jacobian(2.0, 1.0, np.ones(11))
        C2, J2 = again[kind].coefficients_and_jacobian(2.0, 1.0, np.ones(11))
        assert np.array_equal(C1, C2) and np.array_equal(J1, J2)


def test_a_damaged_or_foreign_cache_entry_is_rebuilt(tmp_path, monkeypatch):
    from icelab.aero import load_tables, make_aero_model
    from icelab.aero.tables import surrogate_path

    monkeypatch.setattr(model_cache, "CACHE_DIR", tmp_path)
    tables, path = load_tables("surrogate"), surrogate_path()
    entry = tmp_path / f"{model_cache.cache_key(path, ('linear',))}.pkl"
    for content in (b"truncated", pickle.dumps({"cubic": 1})):
        entry.write_bytes(content)
        models = model_cache.cached_models(tables, path, ("linear",), make_aero_model)
        assert models["linear"].kind == "linear"
    other = tmp_path / "other.npz"
    other.write_bytes(path.read_bytes() + b"\0")  # other table bytes: another key
    assert model_cache.cache_key(other, ("linear",)) != model_cache.cache_key(path, ("linear",))


def test_warmup_flies_every_compiled_path_and_reports_it(monkeypatch):
    flown = []
    from icelab.sim import loop

    real = loop.simulate

    def spy(cfg, progress=None):
        flown.append((cfg["experiment"], cfg["controller"]["name"], cfg["disturbance"]["kind"], cfg["sim"]["engine"]))
        return real(cfg, progress)

    monkeypatch.setattr(loop, "simulate", spy)
    from icelab.scenario import metrics

    filtered, real_hp = [], metrics.high_passed  # the chatter high-pass (numba) needs 64 rows: more than a warm-up run

    def hp_spy(y, dt_s, *a):
        filtered.append(len(y) >= 64 and dt_s < 0.25)  # long enough and below the cutoff's Nyquist limit
        return real_hp(y, dt_s, *a)

    monkeypatch.setattr(metrics, "high_passed", hp_spy)
    res = CliRunner().invoke(app, ["warmup"])
    assert res.exit_code == 0, res.output
    assert "fast engine" in res.output
    assert {c for _, c, _, _ in flown} == {"adp", "indipi", "proportional"}
    assert "sinusoidal" in {d for _, _, d, _ in flown} and {e for *_, e in flown} == {"fast"}
    from icelab.fast.loop_nb import compile_pending

    assert not compile_pending()
    assert len(flown) == len(warmup_mod.WARMUP_RUNS)
    assert True in filtered


@pytest.fixture
def compose_cache_dir(tmp_path, monkeypatch):
    from icelab.composition import cache as compose_cache

    monkeypatch.setattr(compose_cache, "CACHE_DIR", tmp_path / "composed")
    return compose_cache


@pytest.mark.parametrize(
    "experiment,overrides",
    [("sim1", []), ("sim2", ["delta_bar=17.8", "controller=indipi", "sim.duration_s=2.5"]), (None, ["seed=3"])],
)
def test_a_cached_compose_is_hydras_and_a_hit_does_not_compose(compose_cache_dir, monkeypatch, experiment, overrides):
    from icelab.composition import compose
    from icelab.store import config_hash

    first = compose_cache_dir.composed(experiment, overrides)
    assert first == compose.to_plain(compose.compose_config(experiment, overrides))
    monkeypatch.setattr(compose, "compose_config", lambda *a, **k: pytest.fail("a hit composed again"))
    again = compose_cache_dir.composed(experiment, overrides)
    assert again == first and config_hash(again) == config_hash(first)


def test_the_compose_cache_follows_the_config_tree_and_revalidates(compose_cache_dir, tmp_path, monkeypatch):
    import shutil

    from icelab.composition import compose

    tree = tmp_path / "conf"
    shutil.copytree(compose.conf_dir(), tree)
    monkeypatch.setenv("ICELAB_CONF_DIR", str(tree))
    aero = tmp_path / "tables.npz"
    from icelab.aero.tables import surrogate_path

    aero.write_bytes(surrogate_path().read_bytes())
    ov = [f"aircraft.aero_db={aero}"]
    assert compose_cache_dir.composed("sim1", ov)["sim"]["duration_s"] == 50.0
    sim = tree / "experiment" / "sim1.yaml"
    sim.write_text(sim.read_text().replace("duration_s: 50.0", "duration_s: 7.0"))
    assert compose_cache_dir.composed("sim1", ov)["sim"]["duration_s"] == 7.0  # a changed tree: a new key
    aero.unlink()  # the hit is validated again: the missing aero file is an error, not a stale success
    with pytest.raises(compose.ConfigError, match="no such file"):
        compose_cache_dir.composed("sim1", ov)
    sim.write_text(sim.read_text() + "\nextra_note: ${oc.env:HOME,x}\n")
    assert compose_cache_dir.cache_key("sim1", ov) is None  # a tree that reads the environment: never cached
