"""Every example in the browsing commands' `--help` runs as written after `make demo` (= `icelab paper`) and
the sweep the docs start with (STYLE 14), in a fresh store with 0.2 s runs (tests/test_readme.py's conf copy).
The run, paper, scenarios, serve and warmup examples fly or block; docs/cli.md's and the README's copies of
them run in tests/test_cli_docs.py and tests/test_readme.py."""

import re
import shlex

from test_readme import short_conf  # noqa: F401  (a fixture)
from typer.testing import CliRunner

from icelab.cli.main import app

BROWSING = ("list", "show", "report", "reports", "check", "show-config", "trim")


def help_examples(command: str) -> list[list[str]]:
    """The argv of every `icelab ...` line under 'Examples:' in a command's --help."""
    text = CliRunner().invoke(app, [command, "--help"], terminal_width=200).output
    lines = text.split("Examples:", 1)[1].splitlines()
    argvs = [shlex.split(m.group(1), comments=True) for line in lines if (m := re.match(r"^\s+icelab (.*)$", line))]
    return [argv[: argv.index(">")] if ">" in argv else argv for argv in argvs]  # before a shell redirection


def test_every_browsing_example_in_help_runs_after_the_demo(tmp_path, monkeypatch, short_conf):  # noqa: F811
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    for argv in (["paper"], ["run", "sim2", "-m", "delta_bar=5.6,17.8,56.4"]):  # the demo, the docs' first sweep
        res = runner.invoke(app, argv)
        assert res.exit_code == 0, (argv, res.output)
    examples = [argv for command in BROWSING for argv in help_examples(command)]
    assert len(examples) >= 15 and ["report", "sim1-adp", "sim1-indipi", "sim1-proportional"] in examples
    for argv in examples:
        res = runner.invoke(app, argv)
        assert res.exit_code == 0, (argv, res.output)
        assert "Traceback" not in res.output, (argv, res.output)
