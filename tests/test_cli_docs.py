"""Every `icelab` command in docs/cli.md runs (STYLE 14), with runs shortened to 0.2 s.

Run commands get `sim.duration_s=0.2` appended; `show` gets the id of a stored run; the dask lines need
a cluster and are covered by tests/test_sweep.py.
"""

import re
import shlex
from pathlib import Path

from typer.testing import CliRunner

from icelab.cli.main import app
from icelab.store import list_runs

DOC = Path(__file__).resolve().parents[1] / "docs" / "cli.md"


def doc_commands() -> list[list[str]]:
    cmds = []
    for line in DOC.read_text().splitlines():
        m = re.match(r"^ {4}icelab (.*)$", line)
        if not m:
            continue
        argv = shlex.split(m.group(1), comments=True)
        if "--executor" in argv:
            continue
        if ">" in argv:  # a shell redirection: the command is what comes before it
            argv = argv[: argv.index(">")]
        cmds.append(argv)
    return cmds


def test_the_doc_has_the_three_habits():
    first = {c[0] for c in doc_commands()}
    assert {"run", "show-config", "trim", "list", "show"} <= first
    assert any("-m" in c for c in doc_commands())


def test_every_doc_command_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    for argv in doc_commands():
        if argv[0] == "run":
            argv = [*argv, "sim.duration_s=0.2"]
        if argv[0] == "show":
            runs = list_runs(Path("runs"))
            argv = ["show", runs[0].run_id, *argv[2:]]
        res = runner.invoke(app, argv)
        assert res.exit_code in (0, 1), (argv, res.output)  # 1: a run in a sweep may diverge
        assert "Traceback" not in res.output, (argv, res.output)
