"""The disk caches under icelab/__pycache__/ stay bounded and keep what was used last (icelab.diskcache)."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

from icelab import diskcache


def _entries(d, n, suffix=".json"):
    d.mkdir(parents=True, exist_ok=True)
    for i in range(n):
        (d / f"e{i}{suffix}").write_text(str(i))
        os.utime(d / f"e{i}{suffix}", (1000 + i, 1000 + i))  # e0 used first


def _names(d, suffix=".json"):
    return sorted(p.name for p in d.glob(f"*{suffix}") if not p.name.startswith("."))


def test_bound_removes_the_least_recently_used_down_to_keep_and_only_past_the_maximum(tmp_path):
    _entries(tmp_path, 5)
    (tmp_path / "other.pkl").write_text("x")  # another suffix: not counted, not removed
    (tmp_path / ".e9.json").write_text("x")  # a temp file being written: left alone
    diskcache.bound(tmp_path, ".json", max_entries=5, keep=2)
    assert len(_names(tmp_path)) == 5  # at the maximum: nothing goes
    diskcache.mark_used(tmp_path / "e0.json")
    (tmp_path / "e5.json").write_text("5")
    diskcache.bound(tmp_path, ".json", max_entries=5, keep=2)
    assert _names(tmp_path) == ["e0.json", "e5.json"]
    assert (tmp_path / "other.pkl").exists() and (tmp_path / ".e9.json").exists()


def test_bound_and_mark_used_ignore_a_missing_directory(tmp_path):
    diskcache.bound(tmp_path / "nothing", ".json", 1, 0)
    diskcache.mark_used(tmp_path / "nothing.json")


def test_the_composed_cache_is_bounded_and_a_hit_is_a_use(tmp_path, monkeypatch):
    from icelab.composition import cache

    d = tmp_path / "composed"
    monkeypatch.setattr(cache, "CACHE_DIR", d)
    monkeypatch.setattr(cache, "MAX_ENTRIES", 3)
    monkeypatch.setattr(cache, "KEEP", 2)
    first = cache.composed("sim1", ["seed=1"])
    key = cache.cache_key("sim1", ["seed=1"])
    os.utime(d / f"{key}.json", (1000, 1000))
    _entries(d, 2)  # used after the first entry...
    assert cache.composed("sim1", ["seed=1"]) == first  # ...until this hit
    cache.composed("sim1", ["seed=2"])  # a fourth entry: down to the two used last
    assert _names(d) == sorted([f"{key}.json", f"{cache.cache_key('sim1', ['seed=2'])}.json"])


def test_the_aero_model_cache_is_bounded_and_a_hit_is_a_use(tmp_path, monkeypatch):
    from icelab.sim import model_cache

    d = tmp_path / "aero_models"
    monkeypatch.setattr(model_cache, "CACHE_DIR", d)
    monkeypatch.setattr(model_cache, "MAX_ENTRIES", 2)
    monkeypatch.setattr(model_cache, "KEEP", 2)
    files = []
    for i in range(3):
        files.append(tmp_path / f"t{i}.npz")
        np.savez(files[-1], x=np.array([i]))
    build = lambda tables, kind: {"kind": kind}  # noqa: E731
    model_cache.cached_models(None, files[0], ("cubic",), build)
    model_cache.cached_models(None, files[1], ("cubic",), build)
    key0 = model_cache.cache_key(files[0], ("cubic",))
    os.utime(d / f"{key0}.pkl", (1000, 1000))
    os.utime(d / f"{model_cache.cache_key(files[1], ('cubic',))}.pkl", (2000, 2000))
    never = lambda tables, kind: pytest.fail("a hit built the model")  # noqa: E731
    assert model_cache.cached_models(None, files[0], ("cubic",), never) == {"cubic": {"kind": "cubic"}}
    model_cache.cached_models(None, files[2], ("cubic",), build)  # three entries: down to the two used last
    assert _names(d, ".pkl") == sorted(f"{model_cache.cache_key(f, ('cubic',))}.pkl" for f in (files[0], files[2]))


def test_the_study_model_cache_is_bounded_and_a_hit_is_a_use(tmp_path, monkeypatch):
    from icelab.study import controllers as CT

    @dataclasses.dataclass(frozen=True)
    class Spec:
        config_hash: str
        reuse_key: str = "code"
        config: dict = dataclasses.field(default_factory=dict)

    monkeypatch.setattr(CT, "MODEL_CACHE_DIR", tmp_path)
    monkeypatch.setattr(CT, "MODEL_CACHE_BOUND", (2, 2))
    computed = []
    monkeypatch.setattr(CT, "model", lambda config: computed.append(1) or {"n": 1})
    CT.cached_model(Spec("a"))
    os.utime(next(tmp_path.glob("*.json")), (1000, 1000))
    CT.cached_model(Spec("b"))
    os.utime(max(tmp_path.glob("*.json"), key=lambda p: p.stat().st_mtime_ns), (2000, 2000))
    CT.cached_model(Spec("a"))  # a hit: "a" is now used after "b"
    CT.cached_model(Spec("c"))  # three entries: down to the two used last, "a" and "c"
    assert len(_names(tmp_path)) == 2 and len(computed) == 3
    assert CT.cached_model(Spec("a")) == CT.cached_model(Spec("c")) == {"n": 1} and len(computed) == 3
    CT.cached_model(Spec("b"))
    assert len(computed) == 4


def test_single_composes_never_evict_a_batch_file(tmp_path, monkeypatch):
    """Batch files (the study's configs, read by every warm `make demo`) have their own directory and bound."""
    from icelab.composition import cache

    d = tmp_path / "composed"
    monkeypatch.setattr(cache, "CACHE_DIR", d)
    monkeypatch.setattr(cache, "MAX_ENTRIES", 2)
    monkeypatch.setattr(cache, "KEEP", 1)
    batch = cache.BatchCache("study")
    batch.put("sim1", ["seed=1"], cache.composed("sim1", ["seed=1"]))
    batch.save()
    for seed in range(2, 6):
        cache.composed("sim1", [f"seed={seed}"])
    assert len(_names(d)) == 1 and batch.path.is_file()
    assert cache.BatchCache("study").get("sim1", ["seed=1"]) is not None
