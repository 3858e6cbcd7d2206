"""compose.Composer gives the same resolved config (and hash) as Hydra's compose, override for override."""

from __future__ import annotations

import pytest

from icelab.composition import compose
from icelab.store import config_hash

CASES = [
    ("sim1", []),
    ("sim1", ["controller=indipi", "controller.indipi.K_rate_per_s=[3,3,3]", "seed=4"]),
    ("sim1", ["controller=proportional", "controller.adp.lam_per_s=5", "controller.adp.W0_bandwidth_rps=0"]),
    ("sim2", ["delta_bar=17.8", "command.alpha_noise_power_deg2s=2", "sim.duration_s=2.5"]),
    ("sim2", ["delta_bar=56", "controller=adp", "interpolation=matched"]),
    ("sim1", ["seed=1", "sim.duration_s=3", "seed=2"]),  # the last of one key wins
    ("sim1", ["controller.adp.K_scaling=none", "controller.adp.learn=false", "controller.adp.K=2"]),  # str, bool, int
    ("sim1", ["controller.adp={K:2.5,lam_per_s:4}"]),  # a whole node: merged into a copy of the base
    ("sim1", ["controller.indipi.K_rate_per_s.1=7"]),  # a list item
]


@pytest.mark.parametrize("experiment,overrides", CASES)
def test_composer_equals_hydra_compose(experiment, overrides):
    with compose.hydra_context():
        fast = compose.Composer()(experiment, overrides)
        full = compose.to_plain(compose.compose_config(experiment, overrides))
    assert fast == full and config_hash(fast) == config_hash(full)


def test_composer_reuses_its_base_and_never_leaks_values_between_calls():
    """Each value is set on the shared base, read back and put back: nothing of one job reaches the next, not after
    a list, a whole node or a refused value either."""
    with compose.hydra_context():
        c = compose.Composer()
        a = c("sim1", ["seed=3"])
        b = c("sim1", [])
        assert len(c._bases) == 1
        assert a["sim"]["seed"] == 3 and b["sim"]["seed"] == 0
        jobs = [
            ["controller.indipi.K_rate_per_s=[3,3,3]", "seed=5"],
            ["controller.adp={K:2.5}"],  # merged into a copy of the base: it would carry any leak
            ["controller.adp.K=abc"],  # refused
            ["controller.indipi={K_rate_per_s:[1,2,3]}"],
            [],
        ]
        for job in jobs:
            try:
                got = c("sim1", job)
            except compose.ConfigError:
                continue
            assert got == compose.to_plain(compose.compose_config("sim1", job)), job


@pytest.mark.parametrize(
    "overrides,match",
    [
        (["controller.adp.nope=1"], "unknown config key"),
        (["controller.adp.K=abc"], "controller.adp.K"),
        (["controller.adp.K=-1"], "must be > 0"),
        (["seed=1,2"], "sweep"),
        (["aircraft.name=${nope}"], "cannot resolve"),
    ],
)
def test_composer_bad_input_is_the_same_one_line_error(overrides, match):
    with compose.hydra_context(), pytest.raises(compose.ConfigError, match=match):
        compose.Composer()("sim1", overrides)


def _batch(tmp_path, monkeypatch, name="t"):
    from icelab.composition import cache

    monkeypatch.setattr(cache, "CACHE_DIR", tmp_path / "composed")
    return cache.BatchCache(name)


BATCH = [("sim1", ["seed=3"]), ("sim2", ["delta_bar=17.8", "controller=indipi"]), ("sim1", [])]


def test_a_batch_cache_gives_the_composed_configs_and_a_second_batch_does_not_compose(tmp_path, monkeypatch):
    with compose.hydra_context():
        first = compose.Composer(_batch(tmp_path, monkeypatch))
        made = [first(e, o) for e, o in BATCH]
        assert made == [compose.Composer()(e, o) for e, o in BATCH]
        first.save()
        again = compose.Composer(_batch(tmp_path, monkeypatch))
        monkeypatch.setattr(again, "_compose", lambda *a: pytest.fail("a batch-cache hit composed again"))
        hits = [again(e, o) for e, o in BATCH]
    assert hits == made and [config_hash(h) for h in hits] == [config_hash(m) for m in made]
    hits[0]["sim"]["seed"] = 99  # a hit is the caller's copy
    assert again(*BATCH[0])["sim"]["seed"] == 3


def test_a_batch_cache_keeps_what_the_batch_used_and_follows_the_tree(tmp_path, monkeypatch):
    import shutil

    with compose.hydra_context():
        c = compose.Composer(_batch(tmp_path, monkeypatch))
        for e, o in BATCH:
            c(e, o)
        c.save()
        c = compose.Composer(_batch(tmp_path, monkeypatch))
        c(*BATCH[0])
        c.save()
    files = list((tmp_path / "composed" / "batches").glob("t-*.json"))
    assert len(files) == 1 and len(__import__("json").loads(files[0].read_text())) == 1  # only what was used
    tree = tmp_path / "conf"
    shutil.copytree(compose.conf_dir(), tree)
    monkeypatch.setenv("ICELAB_CONF_DIR", str(tree))
    sim = tree / "experiment" / "sim1.yaml"
    sim.write_text(sim.read_text().replace("duration_s: 50.0", "duration_s: 7.0"))
    with compose.hydra_context():
        fresh = compose.Composer(_batch(tmp_path, monkeypatch))
        assert fresh(*BATCH[0])["sim"]["duration_s"] == 7.0  # a changed tree: another file, composed again
