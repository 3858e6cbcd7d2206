"""Typer's and Click's usage errors (an unknown option, a bad --jobs, a missing argument) in the project's one
line: ``error: ...`` on stderr, exit code 2. Help pages are untouched."""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterator
from contextlib import contextmanager

import typer
from typer.core import TyperGroup

try:  # typer >= 0.2x vendors Click as typer._click; older typer uses Click itself
    from typer._click import exceptions as _click_errors
except ImportError:  # pragma: no cover
    from click import exceptions as _click_errors


class OneLineUsage(TyperGroup):
    """Usage errors from Typer/Click (an unknown option, a bad --jobs, a missing argument) as one line,
    ``error: ...`` on stderr with exit code 2, like every other bad input; help pages are untouched."""

    def make_context(self, *args, **kwargs):
        with _usage_in_one_line():
            return super().make_context(*args, **kwargs)

    def invoke(self, ctx):
        with _usage_in_one_line():
            return super().invoke(ctx)


class _UsageLine(_click_errors.UsageError):
    """A usage error shown as its one line (still a UsageError to Click's own handlers)."""

    def show(self, file=None) -> None:
        typer.echo(f"error: {self.message}", err=True)


@contextmanager
def _usage_in_one_line() -> Iterator[None]:
    try:
        yield
    except (_UsageLine, *_NO_ARGS_IS_HELP):  # already one line; `icelab` alone prints its help
        raise
    except _click_errors.UsageError as exc:
        raise _UsageLine(usage_line(exc), exc.ctx) from None


_NO_ARGS_IS_HELP = tuple(getattr(_click_errors, n) for n in ("NoArgsIsHelpError",) if hasattr(_click_errors, n))
_BOUNDS = {"greater than or equal to": ">=", "less than or equal to": "<=", "greater than": ">", "less than": "<"}


def usage_line(exc: Exception) -> str:
    """Click's message for a usage error in the project's words: ``--jobs: must be >= 1``,
    ``no such option --job (did you mean --jobs?)``, ``no such command 'rn' (did you mean run?)``."""
    if isinstance(exc, _click_errors.NoSuchOption):
        options = list(exc.possibilities or [])
        near = difflib.get_close_matches(exc.option_name, options, n=3, cutoff=0.75) or options[:1]
        return f"no such option {exc.option_name}" + (f" (did you mean {', '.join(near)}?)" if near else "")
    bad_value = isinstance(exc, _click_errors.BadParameter) and not isinstance(exc, _click_errors.MissingParameter)
    if bad_value and exc.param is not None:
        opts = [o for o in getattr(exc.param, "opts", []) if o.startswith("--")] or [exc.param.human_readable_name]
        text = exc.message
        for words, sign in _BOUNDS.items():  # pydantic's range messages (typer >= 0.2x), shortened
            text = text.replace(f"Input should be {words} ", f"must be {sign} ")
        text = re.sub(r"^Input should be (a valid \w+)\b.*$", r"must be \1", text)
        return f"{opts[0]}: {text[:1].lower()}{text[1:]}"
    text = exc.format_message() if hasattr(exc, "format_message") else str(exc)
    text = re.sub(r"\. Did you mean (.*)\?$", lambda m: " (did you mean " + m[1].replace("'", "") + "?)", text)
    return (text[:1].lower() + text[1:]).rstrip(".")
