"""Plain-text tables that fit the terminal without cutting words (icelab list, icelab reports)."""

from __future__ import annotations

import os
import shutil
import sys
import textwrap
from collections.abc import Sequence

from icelab.safe_text import escape_controls


def terminal_width() -> int | None:
    """Columns to fit: $COLUMNS, else the terminal's width; None when stdout is not a terminal (no limit)."""
    cols = os.environ.get("COLUMNS", "")
    if cols.isdigit() and int(cols) > 0:
        return int(cols)
    return shutil.get_terminal_size().columns if sys.stdout.isatty() else None


SOFT_WRAP = 24  # a wrapped column first narrows to this (or its longest word), before columns are left out


def table(
    header: list[str],
    rows: list[list[str]],
    width: int | None = None,
    wrap: Sequence[str] = (),
    optional: Sequence[str] = (),
    hint: str = "",
) -> str:
    """Left-aligned columns. With ``width``: the ``wrap`` columns wrap at spaces (down to SOFT_WRAP), then the
    ``optional`` columns are left out from the right, then the wrapped ones narrow to their longest word, until
    the table fits. A word is never cut; a last line names what was left out (and ``hint``). Control
    characters in a cell are shown escaped (icelab.safe_text): a stored override cannot drive the terminal."""
    header = [escape_controls(h) for h in header]
    rows = [[escape_controls(c) for c in r] for r in rows]
    cols = list(range(len(header)))
    widths = {i: max([len(header[i]), *(len(r[i]) for r in rows)]) for i in cols}
    wrapped = [i for i in cols if header[i] in wrap]
    longest = {i: max([len(header[i]), *(len(w) for r in rows for w in r[i].split())]) for i in wrapped}

    def total() -> int:
        return sum(widths.values()) + 2 * (len(widths) - 1)

    def narrow(floor: dict[int, int]) -> None:
        for i in wrapped:
            widths[i] -= max(0, min(total() - width, widths[i] - floor[i]))

    dropped: list[str] = []
    if width is not None:
        narrow({i: max(longest[i], SOFT_WRAP) for i in wrapped})
        for i in reversed([i for i in cols if header[i] in optional]):
            if total() <= width:
                break
            del widths[i]
            dropped.insert(0, header[i])
        narrow(longest)
    shown = list(widths)
    lines = ["  ".join(header[i].ljust(widths[i]) for i in shown).rstrip(), "  ".join("-" * widths[i] for i in shown)]
    for r in rows:
        cells = {i: textwrap.wrap(r[i], widths[i], break_long_words=False, break_on_hyphens=False) for i in shown}
        for k in range(max(1, *(len(c) for c in cells.values()))):
            parts = [(cells[i][k] if k < len(cells[i]) else "").ljust(widths[i]) for i in shown]
            lines.append("  ".join(parts).rstrip())
    if dropped:
        note = f"{len(dropped)} columns left out to fit {width} columns: {', '.join(dropped)}"
        lines += textwrap.wrap(f"({note}{'; ' + hint if hint else ''})", width or 10**6)
    return "\n".join(lines)
