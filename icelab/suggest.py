"""'Did you mean' for keys, options and names typed by a user (difflib over what exists)."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def close_matches(word: str, options: Iterable[str], n: int = 3) -> list[str]:
    """The options closest to word; a dotted key also matches on its last part (delta_bbar -> ...delta_bar)."""
    options = list(dict.fromkeys(str(o) for o in options))
    by_leaf: dict[str, list[str]] = {}
    for opt in options:
        by_leaf.setdefault(opt.rsplit(".", 1)[-1], []).append(opt)
    found = difflib.get_close_matches(word, options, n=n, cutoff=0.6)
    leaf = word.rsplit(".", 1)[-1]
    for near in difflib.get_close_matches(leaf, list(by_leaf), n=n, cutoff=0.75):
        found += [o for o in by_leaf[near] if o not in found]
    return found[:n]


def did_you_mean(word: str, options: Iterable[str]) -> str:
    """' (did you mean a, b?)', or '' when nothing is close."""
    close = close_matches(word, options)
    return f" (did you mean {', '.join(close)}?)" if close else ""
