"""Every `.venv/bin/icelab` command in the README runs (STYLE 14), shortened to 0.2 s runs."""

import re
import shlex
from pathlib import Path

from typer.testing import CliRunner

from icelab.cli.main import app

README = Path(__file__).resolve().parents[1] / "README.md"


def readme_commands() -> list[list[str]]:
    cmds = []
    for line in README.read_text().splitlines():
        m = re.match(r"^ {4}\.venv/bin/icelab (.*)$", line)
        if m:
            cmds.append(shlex.split(m.group(1), comments=True))
    return cmds


def test_readme_commands_run_in_order(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    cmds = readme_commands()
    assert {c[0] for c in cmds} >= {"run", "list", "show", "report", "reports", "serve"}
    for argv in cmds:
        if argv[0] == "serve":  # blocks; its bad-input path is checked instead
            res = runner.invoke(app, ["serve", "--dir", "no-such-dir"])
            assert res.exit_code == 2 and "no report directory" in res.output
            continue
        if argv[0] == "run":
            argv = [*argv, "sim.duration_s=0.2"]
        res = runner.invoke(app, argv)
        assert res.exit_code in (0, 1), (argv, res.output)  # 1: a run in a sweep may diverge
        assert "Traceback" not in res.output, (argv, res.output)
    pages = sorted(p.name for p in (tmp_path / "reports").glob("*.html"))
    assert "index.html" in pages and any(p.startswith("compare-") for p in pages)
