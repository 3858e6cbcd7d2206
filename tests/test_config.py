"""Config composition: presets, short names, schemas catching typos and wrong types, sweep expansion.

Source of truth: the paper's section 5 (presets) and Hydra's own override grammar (sweeps).
"""

import pytest

from icelab.composition import compose, sweep
from icelab.composition.compose import ConfigError, compose_config, to_plain
from icelab.composition.sweep import expand_sweep
from icelab.store import config_hash


def test_sim1_is_the_papers_simulation_1():
    cfg = compose_config("sim1")
    assert cfg.experiment == "sim1"
    assert cfg.controller.name == "adp"
    assert cfg.controller.adp.delta_bar == 5.6
    assert cfg.disturbance.kind == "none"
    assert (cfg.interpolation.plant, cfg.interpolation.controller) == ("cubic", "linear")
    assert cfg.sim.duration_s == 50.0 and cfg.sim.dt_s == 0.01
    assert (cfg.controller.adp.lam_per_s, cfg.controller.adp.Q, cfg.controller.adp.K) == (3.0, 5.0, 500.0)


def test_sim2_is_the_papers_simulation_2():
    cfg = compose_config("sim2")
    assert cfg.experiment == "sim2"
    assert cfg.controller.adp.delta_bar == 17.8
    assert cfg.disturbance.kind == "sinusoidal"
    assert list(cfg.disturbance.amplitude_rps2) == [0.06, 0.04, 0.03]
    assert cfg.disturbance.omega_rps == 20.0
    assert cfg.interpolation.controller == "linear"


def test_short_names_dotted_overrides_and_group_choices():
    cfg = compose_config("sim2", ["delta_bar=30", "seed=7", "controller.adp.K=200", "interpolation=matched"])
    assert cfg.controller.adp.delta_bar == 30.0
    assert cfg.sim.seed == 7
    assert cfg.controller.adp.K == 200.0
    assert cfg.interpolation.controller == "cubic"
    assert "delta_bar" not in cfg and "seed" not in cfg


@pytest.mark.parametrize("controller", ["adp", "indipi", "proportional"])
def test_baselines_keep_the_experiment_commands_and_seed(controller):
    cfg = compose_config("sim1", [f"controller={controller}", "seed=3"])
    assert cfg.controller.name == controller
    assert cfg.experiment == "sim1" and cfg.sim.seed == 3
    assert cfg.command == compose_config("sim1").command
    if controller == "proportional":
        assert cfg.controller.adp.learn is False


def test_every_group_option_composes():
    for group in ("aircraft", "controller", "disturbance", "interpolation", "command", "sim"):
        options = compose.group_options(group)
        assert options, group
        for option in options:
            compose_config("sim1", [f"{group}={option}"])


@pytest.mark.parametrize(
    "overrides, needle",
    [
        (["controller.adp.delta_barr=1"], "controller.adp.delta_barr"),
        (["controller.adp.delta_bar=abc"], "controller.adp.delta_bar"),
        (["sim.seed=1.5"], "sim.seed"),
        (["controller=pid"], "controller=pid"),
        (["disturbance=gust"], "disturbance=gust"),
        (["sim.dt_s=0"], "sim.dt_s"),
        (["sim.duration_s=-5"], "sim.duration_s"),
        (["delta_bar=-0.1"], "delta_bar"),
        (["delta_bar=1,2"], "-m"),
        (["delta_bar=[1"], "[1"),
        (["aircraft.aero_db=/nonexistent/tables.npz"], "/nonexistent/tables.npz"),
        (["controller.name=pid"], "controller.name"),
        (["controller=indipi", "controller.indipi.allocator=lp"], "controller.indipi.allocator"),
        (["controller.indipi.wls_axis_weight=max"], "controller.indipi.wls_axis_weight"),
        (["controller.indipi.wls_gamma=0"], "controller.indipi.wls_gamma"),
    ],
)
def test_bad_input_is_one_line_naming_the_key(overrides, needle):
    with pytest.raises(ConfigError) as err:
        compose_config("sim1", overrides)
    msg = str(err.value)
    assert needle in msg and "\n" not in msg, msg


def test_unknown_experiment_lists_the_presets():
    with pytest.raises(ConfigError, match=r"unknown experiment 'sim9' \(available: sim1, sim2\)"):
        compose_config("sim9")


def test_corrupt_aero_file_fails_before_running(tmp_path):
    bad = tmp_path / "tables.npz"
    bad.write_bytes(b"not a zip archive")
    cfg = compose_config("sim1", [f"aircraft.aero_db={bad}"])
    with pytest.raises(ConfigError, match="tables.npz") as err:
        compose.check_aero(cfg)
    assert "\n" not in str(err.value)


def test_sweep_expansion_uses_hydras_grammar():
    jobs = expand_sweep("sim2", ["delta_bar=5.6,17.8,56.4", "seed=range(1,4)", "sim.duration_s=1"])
    assert len(jobs) == 9
    assert jobs[0] == ["delta_bar=5.6", "seed=1", "sim.duration_s=1"]
    assert {j[1] for j in jobs} == {"seed=1", "seed=2", "seed=3"}
    jobs = expand_sweep("sim1", ["controller=glob(*)", "seed=choice(0,1)"])
    assert sorted({j[0] for j in jobs}) == ["controller=adp", "controller=indipi", "controller=proportional"]
    assert len(jobs) == 6


@pytest.mark.parametrize("bad", ["delta_bar=5.6,,", "seed=range(1,", "controller=glob(nothing*)"])
def test_malformed_sweeps_fail(bad):
    with pytest.raises(ConfigError):
        sweep.compose_sweep("sim1", [bad])


def test_config_hash_is_canonical():
    a = to_plain(compose_config("sim2", ["delta_bar=17.8"]))
    b = to_plain(compose_config("sim2"))
    c = to_plain(compose_config("sim2", ["delta_bar=17.80001"]))
    assert config_hash(a) == config_hash(b) != config_hash(c)
    reordered = {k: a[k] for k in reversed(list(a))}
    assert config_hash(reordered) == config_hash(a)


def test_conf_dir_can_be_replaced(tmp_path, monkeypatch):
    import shutil

    mine = tmp_path / "conf"
    shutil.copytree(compose.conf_dir(), mine)
    (mine / "experiment" / "mine.yaml").write_text("# @package _global_\nexperiment: mine\nsim:\n  duration_s: 3.0\n")
    monkeypatch.setenv("ICELAB_CONF_DIR", str(mine))
    assert compose_config("mine").sim.duration_s == 3.0
    monkeypatch.setenv("ICELAB_CONF_DIR", str(tmp_path / "nowhere"))
    with pytest.raises(ConfigError, match="ICELAB_CONF_DIR"):
        compose_config("sim1")


def test_yaml_defaults_match_the_schema_defaults():
    """conf/ (no experiment, default options) and the dataclass defaults of icelab/config.py say the same, so
    library users (Config()) and CLI users fly the same aircraft and controller."""
    import dataclasses

    from icelab.config import Config

    composed = to_plain(compose_config(None, []))
    schema = dataclasses.asdict(Config())

    def diff(a, b, path=""):
        if isinstance(a, dict):
            return [d for k in sorted(set(a) | set(b)) for d in diff(a.get(k), b.get(k), f"{path}.{k}")]
        return [] if a == b else [f"{path}: conf {a!r} vs schema {b!r}"]

    drift = [d for d in diff(composed, schema) if not d.startswith(".experiment")]
    assert not drift, drift


def test_table1_has_one_source():
    """Paper Table 1 (icelab/table1.py) is what the plant's MassGeometry and the config schema both default to,
    bit for bit, and what the composed sim1 config flies."""
    import dataclasses

    from icelab.aircraft.params import MassGeometry
    from icelab.config import AircraftConfig
    from icelab.table1 import TABLE1

    plant, schema = dataclasses.asdict(MassGeometry()), dataclasses.asdict(AircraftConfig())
    composed = to_plain(compose_config("sim1", []))["aircraft"]
    assert set(plant) == set(TABLE1)
    for key, value in TABLE1.items():
        assert plant[key] == schema[key] == composed[key] == value, key
