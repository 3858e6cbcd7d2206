"""The figure cache (icelab.report.figcache): a figure is drawn again exactly when what it is drawn from changes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from icelab.report import figcache, plots
from icelab.report.html import figure_item
from icelab.result import RunResult


def _run(alpha_last: float = 1.0, label: str = "a") -> RunResult:
    t = np.arange(50) * 0.01
    data = {"t_s": t, "alpha_deg": np.linspace(0.0, alpha_last, 50)}
    return RunResult(data=data, label=label, metrics={"rms": 0.1}, config={"sim": {"dt_s": 0.01}})


@pytest.fixture(autouse=True)
def cache_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(figcache, "CACHE_DIR", tmp_path / "figures")
    return tmp_path / "figures"


def test_the_key_follows_every_input():
    base = figcache.figure_key("attitude", plots.plot_attitude, _run())
    assert base == figcache.figure_key("attitude", plots.plot_attitude, _run())
    others = [
        figcache.figure_key("attitude", plots.plot_attitude, _run(alpha_last=1.0 + 1e-15)),  # one bit of one sample
        figcache.figure_key("attitude", plots.plot_attitude, _run(label="b")),
        figcache.figure_key("attitude", plots.plot_attitude, dataclasses.replace(_run(), metrics={"rms": 0.2})),
        figcache.figure_key("rates", plots.plot_attitude, _run()),
        figcache.figure_key("attitude", plots.plot_rates, _run()),
        figcache.figure_key("attitude", plots.plot_attitude, [_run(), _run()]),
    ]
    assert base not in others and len(set(others)) == len(others)
    assert figcache.figure_key("attitude", plots.plot_attitude, object()) is None  # cannot hash: no key


def test_a_cached_figure_is_not_drawn_again_and_is_the_same_markup(cache_dir):
    drawn = []

    def make():
        drawn.append(1)
        return plots.plot_attitude(_run())

    key = figcache.figure_key("attitude", plots.plot_attitude, _run())
    first = figure_item("attitude", "Attitude", make, key=key)
    second = figure_item("attitude", "Attitude", make, key=key)
    assert len(drawn) == 1 and first["html"] == second["html"] and "<svg" in str(second["html"])
    assert type(second["html"]) is type(first["html"])  # Markup: the template does not escape it
    none_key = figcache.figure_key("none", plots.plot_attitude, _run(label="x"))
    assert figure_item("none", "None", lambda: None, key=none_key)["html"] is None
    assert figure_item("none", "None", lambda: pytest.fail("drawn again"), key=none_key)["html"] is None
    no_key = [figure_item("attitude", "Attitude", make) for _ in range(2)]
    assert len(drawn) == 3 and all("<svg" in str(i["html"]) for i in no_key)  # no key: drawn each time


def test_a_damaged_entry_is_drawn_again(cache_dir):
    key = figcache.figure_key("attitude", plots.plot_attitude, _run())
    cache_dir.mkdir(parents=True, exist_ok=True)
    (cache_dir / f"{key}.html").write_bytes(b"\xff\xfe not utf-8")
    item = figure_item("attitude", "Attitude", lambda: plots.plot_attitude(_run()), key=key)
    assert "<svg" in str(item["html"])


def test_a_full_cache_keeps_what_was_used_last_and_prunes_in_steps(cache_dir, monkeypatch):
    """Past MAX_ENTRIES the least recently used entries go (a hit counts as a use), down to PRUNE_TO, so that the
    next stores do not prune again."""
    import os

    monkeypatch.setattr(figcache, "MAX_ENTRIES", 5)
    monkeypatch.setattr(figcache, "PRUNE_TO", 3)
    for i in range(5):
        figcache.store(f"k{i}", f"<svg>{i}</svg>")
        os.utime(cache_dir / f"k{i}.html", (1000 + i, 1000 + i))  # k0 drawn first
    assert figcache.load("k0") == (True, "<svg>0</svg>")  # used now
    figcache.store("k5", "<svg>5</svg>")
    assert sorted(p.stem for p in cache_dir.glob("*.html")) == ["k0", "k4", "k5"]
    figcache.store("k6", "<svg>6</svg>")
    assert len(list(cache_dir.glob("*.html"))) == 4 and figcache.load("k5") == (True, "<svg>5</svg>")
