"""The console script's quick path for one run (icelab.cli.quick): the same exit code, stdout and stderr as the
Typer command, without importing Typer or pydantic; everything it does not read exactly as Typer does goes to
Typer."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import icelab
import icelab.cli.main as main
from icelab.cli import quick

ROOT = Path(icelab.__file__).resolve().parents[1]  # this checkout, whatever the subprocess's working directory

SHORT = "sim.duration_s=0.2"
# tqdm: for a long run only; multiprocessing: for a sweep's pool
NOT_ON_THE_QUICK_PATH = ("typer", "click", "pydantic", "rich", "icelab.cli.main", "tqdm", "multiprocessing")

# argv -> sys.modules of NOT_ON_THE_QUICK_PATH in a file, so that stdout and stderr are the command's own
ENTRY = f"""import json, sys
mods, how = sys.argv[1], sys.argv[2]
sys.argv = ["icelab", *sys.argv[3:]]
try:
    if how == "console":
        from icelab.cli import run
        run()
    else:
        from icelab.cli.main import app
        app()
finally:
    import gc
    found = sorted(m for m in {NOT_ON_THE_QUICK_PATH!r} if m in sys.modules)
    open(mods, "w").write(json.dumps([found, gc.isenabled(), gc.get_freeze_count()]))
"""


def _icelab(tmp_path: Path, how: str, *args: str) -> tuple[int, str, str, list[str], bool, int]:
    """(exit code, stdout, stderr, the modules of NOT_ON_THE_QUICK_PATH it imported, whether the cyclic garbage
    collector was on at the end, how many objects it had frozen out of its scans)"""
    mods = tmp_path / f"modules-{how}.json"
    res = subprocess.run(
        [sys.executable, "-c", ENTRY, str(mods), how, *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    return res.returncode, res.stdout, res.stderr, *json.loads(mods.read_text())


@pytest.mark.parametrize(
    "args",
    [
        ("run", "sim1", SHORT, "--force", "-o", "store"),  # flown and stored
        ("run", "sim1", "bogus.key=1", "-o", "store"),  # bad input: one line, exit 2
        ("run", "nosuch", "-o", "store"),  # an unknown experiment
        ("run", "sim1", SHORT, "-o", "a-file"),  # a store that is a file
    ],
)
def test_the_quick_path_prints_what_typer_prints_without_importing_typer(tmp_path, args):
    (tmp_path / "a-file").write_text("")
    _icelab(tmp_path, "app", "run", "sim1", SHORT, "-o", "store")  # both see the same store (the run reused)
    code, out, err, mods, gc_on, frozen = _icelab(tmp_path, "console", *args)
    assert mods == [], err
    assert (code, out, err) == _icelab(tmp_path, "app", *args)[:3]
    if "--force" in args:  # flown: the collector back on, numba's objects frozen out of its scans
        assert gc_on and frozen > 100_000


def test_a_stored_run_is_reused_without_flying(tmp_path):
    args = ("run", "sim1", SHORT, "-o", "store")
    _icelab(tmp_path, "app", *args)
    code, out, _, _, _, frozen = _icelab(tmp_path, "console", *args)
    assert code == 0 and "[reused: identical config already stored" in out and frozen == 0


def test_what_the_quick_path_does_not_take_goes_to_typer(tmp_path):
    code, out, err, mods, *_ = _icelab(tmp_path, "console", "run", "sim1", "--jobs", "0")
    assert "typer" in mods and code == 2 and err == "error: --jobs: must be >= 1\n"
    code, out, _, mods, *_ = _icelab(tmp_path, "console", "run", "--help")
    assert "typer" in mods and code == 0 and "Examples:" in out


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "sim1"],
        ["run", "sim1", "--force"],
        ["run", "--force", "sim1", "seed=3", "-o", "x"],
        ["run", "sim2", "seed=1", "--out", "some dir", "delta_bar=17.8", "--force", "--force"],
        ["run", "-o", "runs2", "sim1", "controller=indipi"],
    ],
)
def test_the_quick_path_reads_argv_as_typer_does(monkeypatch, argv):
    seen = []
    monkeypatch.setattr(main, "fly_one", lambda *a: seen.append(a[:4]) or 0)
    with pytest.raises(SystemExit) as exc:
        main.app(argv)
    assert exc.value.code == 0
    assert tuple(quick.parse(argv, environ={})) == seen[0]


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["run"],
        ["run", "--help"],
        ["run", "sim1", "-h"],
        ["run", "sim1", "-m", "seed=1,2"],
        ["run", "sim1", "--jobs", "2"],
        ["run", "sim1", "-o"],
        ["run", "sim1", "-o", ""],
        ["run", "sim1", "-o", "--force"],
        ["run", "sim1", "-o", "a", "-o", "b"],
        ["run", "sim1", "--out=a"],
        ["run", "sim1", "--", "seed=1"],
        ["run", "sim1", ""],
        ["run", "sim1", "seed=\udcff"],
        ["show-config", "sim1"],
        ["--version"],
    ],
)
def test_the_quick_path_leaves_the_rest_to_typer(argv):
    assert quick.parse(argv, environ={}) is None


def test_shell_completion_goes_to_typer():
    assert quick.parse(["run", "sim1"], environ={"_ICELAB_COMPLETE": "bash_complete"}) is None
