"""Numbers in the docs are generated (icelab.study.findings): every block matches the kept study data, and the
kept data's paper runs match the golden record of the physics. Regenerate both with:

    .venv/bin/icelab paper --study && .venv/bin/python scripts/golden.py && .venv/bin/python scripts/findings.py
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from icelab import golden
from icelab.study import findings

ROOT = Path(__file__).resolve().parents[1]
KEPT = ROOT / "docs" / "study" / "study.json"
DOCS = ("README.md", "docs/interpretation.md")
REGEN = "run `icelab paper --study` then `python scripts/findings.py`"


@pytest.fixture(scope="module")
def kept() -> dict:
    return json.loads(KEPT.read_text())


@pytest.mark.parametrize("doc", DOCS)
def test_generated_blocks_match_the_kept_study(doc, kept):
    text = (ROOT / doc).read_text()
    assert findings.BLOCK.search(text), f"{doc} has no generated block"
    stale = findings.stale(text, kept)
    assert not stale, f"{doc}: stale generated blocks {stale}; {REGEN}"


def test_the_kept_study_is_the_golden_physics(kept):
    gold = json.loads((ROOT / "tests" / "golden" / "paper_runs.json").read_text())
    for key, g in gold["runs"].items():
        m = kept["runs"][key]
        assert m["status"] == g["status"], key
        rel = golden.SENSITIVE_REL if key in golden.SENSITIVE else golden.REL  # the golden record's own tolerances
        for name in golden.METRICS:
            if name in m:  # golden.drift's rule: within tolerance, or inside the run's widened rounding spread
                band = (g.get("spread") or {}).get(name)
                near = m[name] == pytest.approx(g[name], rel=rel) or golden.in_spread(band, m[name])
                assert near, (key, name, m[name], g[name], band, REGEN)
    verdicts = {v["id"]: v["verdict"] for v in kept["preregistered"]}
    assert verdicts == {v["id"]: v["verdict"] for v in gold["verdicts"]["per_weight"]}, REGEN


def test_a_changed_number_makes_its_block_stale(kept):
    text = (ROOT / "docs/interpretation.md").read_text()
    body = findings.render("paper-runs", kept)
    first_number = next(tok for tok in body.split() if tok[0].isdigit() and "." in tok)
    tampered = text.replace(body, body.replace(first_number, first_number + "1", 1))
    assert findings.stale(tampered, kept) == ["paper-runs"]


def test_unknown_block_is_one_clear_error(kept):
    with pytest.raises(ValueError, match="unknown generated block 'nope'"):
        findings.refresh("<!-- generated:nope -->\nx\n<!-- /generated:nope -->", kept)
