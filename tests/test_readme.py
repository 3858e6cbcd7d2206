"""The README's "Three habits" commands, run in order after `make demo` (= `icelab paper`) in a fresh store
(STYLE 14). The runs are shortened to 0.2 s by a copy of conf/ with shorter experiment durations, so every
command line runs exactly as the README prints it."""

import json
import re
import shlex
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from icelab.cli.main import app

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def readme_section(title: str) -> str:
    text = README.read_text()
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end >= 0 else None]


def readme_commands(title: str = "Three habits") -> list[tuple[list[str], str]]:
    """(argv, comment) of every indented `.venv/bin/icelab ...` line of a README section."""
    cmds = []
    for line in readme_section(title).splitlines():
        m = re.match(r"^ {4}\.venv/bin/icelab ([^#]*)(#.*)?$", line)
        if m:
            cmds.append((shlex.split(m.group(1)), m.group(2) or ""))
    return cmds


@pytest.fixture
def short_conf(tmp_path, monkeypatch):
    conf = tmp_path / "conf"
    shutil.copytree(ROOT / "conf", conf)
    for yaml in conf.glob("experiment/*.yaml"):
        yaml.write_text(re.sub(r"duration_s: [0-9.]+", "duration_s: 0.2", yaml.read_text()))
    with open(conf / "sim" / "default.yaml", "a") as f:  # the schema's 50 s for a run with no experiment
        f.write("duration_s: 0.2\n")
    monkeypatch.setenv("ICELAB_CONF_DIR", str(conf))
    return conf


def test_readme_commands_run_in_order_after_the_demo(tmp_path, monkeypatch, short_conf):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    runner = CliRunner()
    cmds = readme_commands()
    assert {c[0] for c, _ in cmds} >= {"run", "list", "show", "report", "reports", "serve"}
    demo = runner.invoke(app, ["paper"])  # what `make demo` runs
    assert demo.exit_code == 0, demo.output
    assert "[9/9]" in demo.output and "writing the paper report" in demo.output  # progress before the claims
    shown = runner.invoke(app, ["show", "sim1-adp", "--json"])  # the paper's run, not its printed-W0 variant
    assert shown.exit_code == 0 and json.loads(shown.output)["overrides"]["overrides"] == [], shown.output
    for argv, comment in cmds:
        if argv[0] == "serve":  # blocks; its bad-input path is checked instead
            res = runner.invoke(app, ["serve", "--dir", "no-such-dir"])
            assert res.exit_code == 2 and "no report directory" in res.output
            continue
        res = runner.invoke(app, argv)
        allowed = (0, 1) if "diverge" in comment else (0,)  # 1 only where the README says a run diverges
        assert res.exit_code in allowed, (argv, res.output)
        assert "Traceback" not in res.output, (argv, res.output)
    pages = sorted(p.name for p in (work / "reports").glob("*.html"))
    assert "index.html" in pages and any(p.startswith("compare-") for p in pages)
