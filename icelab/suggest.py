"""'Did you mean' for keys, options and names typed by a user (difflib over what exists)."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

CUTOFF, LEAF_CUTOFF = 0.6, 0.75


def close_matches(word: str, options: Iterable[str], n: int = 3, groups: Iterable[str] = ()) -> list[str]:
    """The options closest to word; a dotted key also matches on its last part (delta_bbar -> ...delta_bar).

    ``groups``: config group names (controller, sensors, ...). A bare word closer to a group than to any option
    names the group form first (controler -> ``controller=``), before the keys inside it."""
    options = list(dict.fromkeys(str(o) for o in options))
    by_leaf: dict[str, list[str]] = {}
    for opt in options:
        by_leaf.setdefault(opt.rsplit(".", 1)[-1], []).append(opt)
    found = difflib.get_close_matches(word, options, n=n, cutoff=CUTOFF)
    leaf = word.rsplit(".", 1)[-1]
    for near in difflib.get_close_matches(leaf, list(by_leaf), n=n, cutoff=LEAF_CUTOFF):
        found += [o for o in by_leaf[near] if o not in found]
    group = _closest_group(word, list(groups), [*options, *by_leaf])
    if group:
        found.insert(0, f"{group}=")
    return found[:n]


def _closest_group(word: str, groups: list[str], names: list[str]) -> str | None:
    """The group a bare word is a typo of: close, and at least as close as every other name."""
    if not groups or "." in word:
        return None
    near = difflib.get_close_matches(word, groups, n=1, cutoff=LEAF_CUTOFF)
    if not near:
        return None
    score = difflib.SequenceMatcher(None, word, near[0]).ratio()
    others = (difflib.SequenceMatcher(None, word, name).ratio() for name in names if name != near[0])
    return near[0] if score >= max(others, default=0.0) else None


def did_you_mean(word: str, options: Iterable[str], groups: Iterable[str] = ()) -> str:
    """' (did you mean a, b?)', or '' when nothing is close. ``groups``: as for close_matches."""
    close = close_matches(word, options, groups=groups)
    return f" (did you mean {', '.join(close)}?)" if close else ""
