"""The console script's quick path for the commonest command, one run: `icelab run EXPERIMENT [OVERRIDES]
[--force] [-o DIR]`, parsed here and flown by icelab.cli.single without importing Typer (Typer 0.2x coerces
every parameter through pydantic: about 0.1-0.2 s of imports and schema building before the run starts).

Anything else - another command or option, --help, -m, a value that looks like an option, `--`, shell
completion, Windows, an ASCII-only stream - goes to Typer as before, so its help pages and its usage errors
are unchanged. On the quick path the exit code, stdout and stderr are the Typer command's (tests/test_cli_quick.py).
"""

from __future__ import annotations

import errno
import gc
import os
import sys
from pathlib import Path
from typing import NamedTuple

from icelab.cli.single import EXIT_INTERRUPTED, EXIT_RUNS_FAILED, RUNS_DIR


class QuickRun(NamedTuple):
    experiment: str
    overrides: list[str]
    out: Path
    force: bool


def _plain_streams() -> bool:
    """Streams Click would write to as they are (not Windows, an encoding that is not ASCII): Click's echo is
    then icelab.cli.single.echo."""
    import codecs

    if os.name == "nt":
        return False
    for stream in (sys.stdout, sys.stderr):
        try:
            if codecs.lookup(getattr(stream, "encoding", None) or "ascii").name == "ascii":
                return False
        except LookupError:
            return False
    return True


def parse(argv: list[str], environ: dict[str, str] | os._Environ = os.environ) -> QuickRun | None:
    """The quick path's reading of argv (without the program name), or None to leave it to Typer."""
    if not argv or argv[0] != "run" or any(k.startswith("_") and k.endswith("_COMPLETE") for k in environ):
        return None
    words, out, force = [], None, False
    args = iter(argv[1:])
    for a in args:
        try:
            a.encode("utf-8")  # no surrogate escapes (bytes that are not UTF-8): Typer's coercion decides those
        except UnicodeEncodeError:
            return None
        if a == "--force":
            force = True
        elif a in ("-o", "--out"):
            value = next(args, None)
            if out is not None or value is None or value.startswith("-") or not value.strip():
                return None  # repeated, missing, option-like or empty (Typer's one-line error)
            out = value
        elif a.startswith("-") or not a:
            return None
        else:
            words.append(a)
    if not words or not _plain_streams():
        return None
    return QuickRun(words[0], words[1:], Path(out) if out is not None else RUNS_DIR, force)


def quick_run(argv: list[str]) -> None:
    """Fly the run and exit when argv is a quick one (Typer's handling of an interrupt, EOF and a closed pipe);
    return otherwise."""
    q = parse(argv)
    if q is None:
        return
    from icelab.cli.single import echo, fly_one

    gc.disable()  # until the run flies (_fly): the imports' objects live until the process ends
    try:
        code = fly_one(q.experiment, q.overrides, q.out, q.force, task=_fly)
    except EOFError:
        echo("", err=True)
        echo("Aborted!", err=True)
        code = EXIT_RUNS_FAILED
    except KeyboardInterrupt:  # Typer: exit 130, nothing printed
        code = EXIT_INTERRUPTED
    except OSError as exc:
        if exc.errno != errno.EPIPE:
            raise
        sys.stdout, sys.stderr = _Pacified(sys.stdout), _Pacified(sys.stderr)
        code = EXIT_RUNS_FAILED
    sys.exit(code)


def _fly(config: dict, progress=None):
    """The run's task (icelab.batch.runner.default_task's) with the cyclic garbage collector off until the
    simulator is imported and numba's target initialised (the first compiled call), then those objects frozen
    out of its scans: its full collections over numba's objects cost ~0.1 s of this process. Only then does the
    run fly, or compile on a cold cache, with the collector on."""
    from icelab.batch.runner import default_task

    try:
        import icelab.sim.loop  # noqa: F401 - the simulator, numpy, numba
        from icelab.fast.timing import reading

        reading()  # a compiled call: numba's target initialisation (the fast engine reads the counter too)
    finally:
        gc.freeze()
        gc.enable()
    return default_task()(config, progress)


class _Pacified:
    """Click's PacifyFlushWrapper: a stream whose flush ignores a closed pipe (no second error at exit)."""

    def __init__(self, wrapped):
        self.wrapped = wrapped

    def flush(self) -> None:
        try:
            self.wrapped.flush()
        except OSError as exc:
            if exc.errno != errno.EPIPE:
                raise

    def __getattr__(self, attr):
        return getattr(self.wrapped, attr)
