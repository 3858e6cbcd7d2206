"""One run of `icelab run EXPERIMENT [OVERRIDES]`, without Typer: compose (from the cache), check, fly, store,
summarise. The Typer command (icelab.cli.main.run) and the console script's quick path (icelab.cli.quick) both
call `fly_one`, each with its own echo (Typer's, or `echo` below), so the two print the same lines."""

from __future__ import annotations

import re
import sys
from collections.abc import Callable
from pathlib import Path

EXIT_OK, EXIT_RUNS_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
RUNS_DIR = Path("runs")  # default run store, relative to the current directory

Echo = Callable[..., None]  # echo(message, err=False)

_ANSI = re.compile(r"\033\[[;?0-9]*[a-zA-Z]")  # Click's: its echo drops these when the stream is no terminal


def echo(message: str, err: bool = False) -> None:
    """Click's echo for a text line on a Linux stream whose encoding is not ASCII (icelab.cli.quick checks it):
    the line and a newline, ANSI codes dropped when the stream is no terminal, flushed."""
    stream = sys.stderr if err else sys.stdout
    out = f"{message}\n"
    try:
        tty = stream.isatty()
    except Exception:
        tty = False
    if not tty:
        out = _ANSI.sub("", out)
    stream.write(out)
    stream.flush()


def fly_one(
    experiment: str, overrides: list[str], out: Path, force: bool, echo: Echo = echo, task: Callable | None = None
) -> int:
    """Compose, check, fly and store one run; its summary on stdout, notices and errors on stderr; the exit code.
    ``task``: what flies it (icelab.batch.runner's default when None)."""
    from icelab.composition import compose
    from icelab.composition.cache import composed
    from icelab.composition.compose import ConfigError
    from icelab.store import StoreError, ensure_writable

    try:
        cfg = composed(experiment, overrides)
        compose.check_aero(cfg)
        plain = compose.to_plain(cfg)
        compose.check_memory(plain)
        ensure_writable(out)
    except (ConfigError, StoreError) as exc:
        echo(f"error: {exc}", err=True)
        return EXIT_BAD_INPUT
    from icelab.batch.experiment import compile_notice

    for notice in (compile_notice([plain]), compose.memory_notice([plain], 1)):
        if notice:
            echo(notice, err=True)
    return _single(experiment, overrides, plain, out, force, echo, task)


def _single(experiment, overrides, config, out, force, echo: Echo, task) -> int:
    from icelab.batch.experiment import run_single, single_summary
    from icelab.store import StoreWriteError

    try:
        rec = run_single(experiment, overrides, config, out, force=force, task=task)
    except KeyboardInterrupt:
        echo("error: interrupted: nothing stored", err=True)
        return EXIT_INTERRUPTED
    except StoreWriteError as exc:  # the store refused the run's lock before it flew (store.runs.recover)
        echo(f"error: {exc}", err=True)
        return EXIT_RUNS_FAILED
    echo(single_summary(rec))
    return EXIT_OK if rec.status == "completed" else EXIT_RUNS_FAILED
