"""Text from outside (overrides, stored run files) made safe for a terminal or a page: control characters (C0,
DEL, C1) and bytes that were not UTF-8 (surrogate escapes of argv) shown as visible escapes, never emitted raw.
An OSC 52 sequence in a stored override would otherwise write the clipboard of whoever lists the store."""

from __future__ import annotations

import re

_UNSAFE = re.compile("[\x00-\x1f\x7f-\x9f\ud800-\udfff]")


def _escape(match: re.Match[str]) -> str:
    code = ord(match.group())
    if 0xDC80 <= code <= 0xDCFF:  # a byte of argv that was not UTF-8 (os.fsdecode's surrogateescape)
        return f"\\x{code - 0xDC00:02x}"
    return f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}"


def escape_controls(text: str, keep: str = "") -> str:
    """text with every control character and undecodable byte written as a backslash escape (\\x1b, \\xff),
    but those in ``keep`` (a page keeps its newlines and tabs)."""
    return _UNSAFE.sub(lambda m: m.group() if m.group() in keep else _escape(m), text)


def text_problem(text: str) -> str:
    """Why text is not printable text ('' if it is): the first control character or non-UTF-8 byte."""
    m = _UNSAFE.search(text)
    if m is None:
        return ""
    what = "a byte that is not UTF-8" if 0xD800 <= ord(m.group()) <= 0xDFFF else "a control character"
    return f"{what} ({_escape(m)}) at character {m.start() + 1}"


def json_output(text: str) -> str:
    """JSON text with any control character left raw by its encoder (DEL; C1 without ensure_ascii) written as
    a \\u escape, which JSON reads back as the same string; the layout's newlines are kept."""
    return _UNSAFE.sub(lambda m: m.group() if m.group() == "\n" else f"\\u{ord(m.group()):04x}", text)
