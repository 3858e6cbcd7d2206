"""Filter and sort the runs table (icelab.store.table.runs_frame): `icelab list --where/--status/--sort`.

A condition is ``KEY OP VALUE`` with OP one of ``= != < <= > >=`` (``==`` is ``=``). A number equals a cell
that shows as it in the table (TABLE_DIGITS significant digits), so a value copied from `icelab list`
matches; more digits than that compare to 1e-9. KEY is a config key (dotted, or an override's short name:
delta_bar, seed), a metric, or a column header of the table (``id``, ``date``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from icelab.result import STATUSES
from icelab.store.runs import DAMAGED, StoreError
from icelab.suggest import did_you_mean

TABLE_DIGITS = 4  # significant digits of a number in `icelab list` (icelab.cli.format)
HEADERS = {"id": "run_id", "date": "started_at"}  # the table's headers that name another column
KNOWN_STATUSES = (*STATUSES, DAMAGED)
_COND = re.compile(r"^\s*([^<>=!\s]+)\s*(<=|>=|!=|==|=|<|>)\s*(.*?)\s*$")


def parse_condition(cond: str) -> tuple[str, str, str]:
    """``'delta_bar>=10'`` -> ``('delta_bar', '>=', '10')``; StoreError when it is not KEY OP VALUE."""
    m = _COND.match(cond)
    if not m or not m.group(3):
        raise StoreError(f"--where needs KEY=VALUE, or KEY<VALUE, <=, >, >=, != (got {cond!r})")
    return m.group(1), "=" if m.group(2) == "==" else m.group(2), m.group(3)


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _digits(text: str) -> int:
    """Significant digits written in a number: '0.0123' -> 3, '17.80' -> 4, '1e-05' -> 1."""
    mantissa = re.split(r"[eE]", text.strip().lstrip("+-"))[0].replace(".", "").lstrip("0")
    return max(1, len(mantissa))


def _as_float(cell: Any) -> float | None:
    if isinstance(cell, bool) or cell is None:
        return None
    try:
        value = float(cell)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(value) else value


def number_equals(cell: float, want: float, text: str) -> bool:
    """cell shows as ``text`` in the table, or equals want to 1e-9 when text has more digits than the table."""
    if _digits(text) <= TABLE_DIGITS:
        return float(f"{cell:.{TABLE_DIGITS}g}") == float(f"{want:.{TABLE_DIGITS}g}")
    return math.isclose(cell, want, rel_tol=1e-9, abs_tol=0.0)


def _equals(cell: Any, text: str) -> bool:
    want = _number(text)
    if text.lower() in ("true", "false") or isinstance(cell, bool):
        return str(cell).lower() == text.lower()
    if want is not None and (value := _as_float(cell)) is not None:
        return number_equals(value, want, text)
    return cell is not None and str(cell) == text


def matches(cell: Any, op: str, text: str) -> bool:
    """One cell against one condition (a missing cell only matches ``!=``)."""
    if op == "=":
        return _equals(cell, text)
    if op == "!=":
        return not _equals(cell, text)
    want, value = _number(text), _as_float(cell)
    if value is None or want is None:
        return False
    same = number_equals(value, want, text)
    if op == "<":
        return value < want and not same
    if op == ">":
        return value > want and not same
    return same or (value < want if op == "<=" else value > want)


def _column(frame: pd.DataFrame, root: str | Path, key: str, flag: str) -> pd.Series:
    """A column by config key, short name, metric or header; the full config is read only when needed."""
    from icelab.config import ALIASES
    from icelab.store.table import runs_frame

    key = HEADERS.get(key, ALIASES.get(key, key))
    if key in frame.columns:
        return frame[key]
    full = runs_frame(root, config="all")
    if key not in full.columns:
        hint = did_you_mean(key, [*full.columns, *ALIASES, *HEADERS])
        raise StoreError(f"{flag} {key}: no such column, config key or metric{hint}")
    return full[key].reindex(frame.index)  # the same runs in the same order: frame's rows by their labels


def check_statuses(status: Sequence[str]) -> None:
    for s in status:
        if s not in KNOWN_STATUSES:
            hint = did_you_mean(s, KNOWN_STATUSES)
            raise StoreError(f"--status {s}: no such status{hint}; one of {', '.join(KNOWN_STATUSES)}")


def filter_runs(
    frame: pd.DataFrame, root: str | Path, where: Sequence[str] = (), status: Sequence[str] = ()
) -> pd.DataFrame:
    """Rows that meet every condition of ``where`` and whose status is one of ``status``. Raises StoreError on
    an unknown key or status, or a comparison with something that is not a number."""
    check_statuses(status)
    keep = pd.Series(True, index=frame.index)
    for cond in where:
        key, op, text = parse_condition(cond)
        if op not in ("=", "!=") and _number(text) is None:
            raise StoreError(f"--where {cond}: {op} needs a number")
        column = _column(frame, root, key, "--where")
        keep &= column.map(lambda c, o=op, t=text: matches(c, o, t))
    if status:
        keep &= frame["status"].isin(list(status))
    return frame[keep]


def sort_runs(frame: pd.DataFrame, root: str | Path, by: str | None) -> pd.DataFrame:
    """Sorted by a column, a config key or a table header (``date``), ascending; ``-KEY`` descending; NaN last."""
    if not by:
        return frame
    column = _column(frame, root, by.lstrip("-"), "--sort")
    ascending = not by.startswith("-")
    try:
        order = column.sort_values(ascending=ascending, na_position="last", kind="stable").index
    except TypeError:  # numbers and words in one column: sorted as text
        order = column.map(lambda c: None if c is None else str(c)).sort_values(ascending=ascending).index
    return frame.loc[order]


def limit_runs(frame: pd.DataFrame, limit: int | None = None, last: int | None = None) -> pd.DataFrame:
    """The first ``limit`` rows, or the last ``last`` (the newest, unless sorted otherwise)."""
    if limit is not None and last is not None:
        raise StoreError("--limit and --last: give one of them")
    for n, flag in ((limit, "--limit"), (last, "--last")):
        if n is not None and n < 1:
            raise StoreError(f"{flag} {n}: must be >= 1")
    if limit is not None:
        return frame.head(limit)
    return frame.tail(last) if last is not None else frame
