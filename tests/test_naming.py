"""Run names: the settings that differ from the experiment's preset, and the short-name rule."""

from collections import Counter

import pytest
from sweep_fakes import fake_result

from icelab.batch.runner import make_spec
from icelab.composition.compose import compose_config, to_plain
from icelab.store import StoreError, load_run, resolve_run, write_run
from icelab.store.naming import MAX_TAG_CHARS, _fit, abbreviate, format_value, run_name, settings_tag
from icelab.store.runs import find_finished
from icelab.study.run import plan_study


def _id(experiment, overrides):
    return make_spec(experiment, overrides, to_plain(compose_config(experiment, overrides))).run_id


def test_names_carry_the_settings_that_differ_from_the_preset():
    assert run_name(_id("sim2", ["delta_bar=5.6"])) == "sim2-adp-db5.6"
    assert run_name(_id("sim2", ["delta_bar=17.8"])) == "sim2-adp"  # sim2's own delta_bar
    assert run_name(_id("sim1", ["controller=indipi"])) == "sim1-indipi"  # the option's own values are no change
    assert run_name(_id("sim1", ["controller=proportional"])) == "sim1-proportional"
    assert run_name(_id("sim2", ["seed=2", "delta_bar=56.4"])) == "sim2-adp-db56.4-seed2"  # config order
    many = ["seed=2", "delta_bar=1", "sim.duration_s=3", "controller.adp.K=9"]
    assert run_name(_id("sim2", many)) == "sim2-adp-K9-db1-T3-seed2"  # every setting while the name is short


def test_a_group_set_to_another_option_reads_as_that_option():
    assert run_name(_id("sim1", ["controller=indipi", "sensors=imu"])) == "sim1-indipi-imu"
    assert run_name(_id("sim1", ["sensors=imu_unsync"])) == "sim1-adp-imu_unsync"
    assert run_name(_id("sim1", ["sensors=imu_uncalibrated"])) == "sim1-adp-imu_uncalibrated"
    assert run_name(_id("sim1", ["sensors=imu", "sensors.delay_steps=3"])) == "sim1-adp-imu-delaysteps3"
    assert run_name(_id("sim1", ["faults=elevon_stuck"])) == "sim1-adp-elevon_stuck"
    assert run_name(_id("sim1", ["command=mu_step"])) == "sim1-adp-mu_step"
    assert run_name(_id("sim2", ["disturbance=none"])) == "sim2-adp-disturbance_none"  # 'none' is in two groups


def test_values_are_never_cut():
    over = ["controller.adp.W0_convention=coefficient_per_deg"]
    assert run_name(_id("sim1", over)) == "sim1-adp-W0convention_coefficient_per_deg"
    assert format_value(0.1) == "0.1" and format_value(0.1234567) == "0.1234567"  # not 0.123457


def test_long_tags_count_what_they_leave_out():
    tokens = [f"key{i}_{'v' * 20}" for i in range(10)]
    tag = _fit(tokens)
    assert len(tag) <= MAX_TAG_CHARS and tag.endswith(f"+{10 - tag.count('key')}") and tag.startswith("key0_")


def test_no_two_runs_of_the_study_share_a_name():
    names = Counter(run_name(s.run_id) for s in plan_study().specs)
    assert [n for n, c in names.items() if c > 1] == []


def test_the_hash_is_the_config_hash_whatever_the_name():
    spec = make_spec("sim2", ["delta_bar=5.6"], to_plain(compose_config("sim2", ["delta_bar=5.6"])))
    assert spec.run_id.endswith("-" + spec.config_hash[:10])


def test_values_and_keys_as_file_name_text():
    assert format_value([3.0, 3.0, 3.0]) == "3" and format_value([1, 2]) == "1_2"
    assert format_value(-0.5) == "m0.5" and format_value(False) == "off"
    assert format_value("/data/my tables.npz") == "my_tables"
    assert abbreviate("controller.adp.lam_per_s") == "lam" and abbreviate("trim.V_fps") == "V"
    assert abbreviate("sensors.gyro_noise_dps_rthz") == "gyronoise"  # a compound unit goes as a whole
    assert abbreviate("aircraft.autothrottle_gain_lbf_per_fps") == "autothrottlegain"
    assert abbreviate("command.alpha_noise_sample_s") == "alphanoisesample"  # only unit words are stripped
    assert settings_tag({"a": {"b": 1}}, None) == ""
    assert settings_tag({"a": {"b": 1, "c": "x y"}}, {"a": {"b": 1, "c": "z"}}) == "c_x_y"


def _store(root, run_id, cfg, digest="d"):
    return write_run(
        root,
        run_id,
        config=cfg,
        overrides={"experiment": "sim1", "overrides": []},
        meta={"config_hash": digest, "started_at": "2026-01-01T00:00:00"},
        status={"status": "completed", "reason": "", "t_fail_s": None},
        result=fake_result(cfg),
    )


def test_short_names_exact_name_then_unique_prefix_else_candidates(tmp_path):
    cfg = to_plain(compose_config("sim1", ["sim.duration_s=0.5"]))
    plain = _store(tmp_path, "sim1-adp-0123456789", cfg)
    tagged = _store(tmp_path, "sim1-adp-W0bw0-abcdef0123", cfg)
    _store(tmp_path, "sim1-indipi-1111111111", cfg)
    _store(tmp_path, "sim1-indipi-2222222222", cfg)
    assert resolve_run("sim1-adp", tmp_path) == plain  # an exact name wins over the longer names it prefixes
    assert resolve_run("sim1-adp-W", tmp_path) == tagged  # a unique prefix
    assert load_run(tagged).label == "sim1-adp-W0bw0"  # titles and legends carry the name
    with pytest.raises(StoreError, match=r"'sim1-indipi' matches 2 runs .*: sim1-indipi-1111111111, sim1-indipi-2"):
        resolve_run("sim1-indipi", tmp_path)
    with pytest.raises(StoreError, match="no run 'sim9'"):
        resolve_run("sim9", tmp_path)


def test_a_run_stored_under_an_older_name_is_still_reused(tmp_path):
    cfg = to_plain(compose_config("sim2", ["delta_bar=5.6", "sim.duration_s=0.5"]))
    spec = make_spec("sim2", ["delta_bar=5.6"], cfg)
    old = _store(tmp_path, f"sim2-adp-{spec.config_hash[:10]}", cfg, digest=spec.config_hash)
    assert spec.run_id != old.name
    found = find_finished(tmp_path, spec.run_id, spec.config_hash)
    assert found is not None and found.path == old
    assert find_finished(tmp_path, spec.run_id, "0" * 64) is None
