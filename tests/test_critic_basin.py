"""docs/interpretation.md's critic-basin block is what scripts/critic_basin.py computes now (regenerate it with
`.venv/bin/python scripts/critic_basin.py`), and the script's check and errors work."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REGEN = "run `.venv/bin/python scripts/critic_basin.py`"


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("critic_basin", ROOT / "scripts" / "critic_basin.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def body(script):
    return script.render()


def test_the_block_is_what_the_script_computes_now(script, body):
    text = (ROOT / "docs" / "interpretation.md").read_text()
    assert script.refresh(text, body) == text, REGEN
    assert "diverged at" in body and "K_scaling" in body


def test_check_flags_a_stale_block_and_a_missing_one(script, body, tmp_path, monkeypatch, capsys):
    doc = tmp_path / "interpretation.md"
    fresh = script.refresh((ROOT / "docs" / "interpretation.md").read_text(), body)
    monkeypatch.setattr(script, "DOC", doc)
    monkeypatch.setattr(script, "render", lambda: body)
    doc.write_text(fresh)
    assert script.main(["--check"]) == 0
    doc.write_text(fresh.replace(body, body.replace("diverged at", "diverged near", 1)))
    assert script.main(["--check"]) == 1
    assert script.main([]) == 0 and doc.read_text() == fresh  # rewritten
    doc.write_text("no block here\n")
    capsys.readouterr()
    assert script.main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1
