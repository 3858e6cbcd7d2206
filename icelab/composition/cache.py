"""A disk cache of composed configs: the same experiment and overrides on the same config tree and code give
the same resolved dict, so a fresh `icelab run` need not compose it with Hydra again (~0.1-0.3 s a compose).

The key hashes the config tree (every file's path and bytes), the code (icelab.fingerprint.
code_fingerprint: every icelab source and the numeric packages' versions), the hydra-core and omegaconf
versions, the experiment and the overrides. A hit is validated again (compose.validate, what compose_config
runs last), so a check that depends on the file system (the aero file) still runs. Overrides with an
interpolation, and config trees that read the environment (``oc.env``), are never cached.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from icelab.cfgutil import plain_copy
from icelab.diskcache import bound, mark_used

PKG = Path(__file__).resolve().parents[1]  # icelab/
CACHE_DIR = PKG / "__pycache__" / "composed"
MAX_ENTRIES, KEEP = 1000, 900  # composed configs (~30 KB each): icelab.diskcache.bound
BATCH_MAX, BATCH_KEEP = 32, 24  # batch files (BatchCache), in their own directory: single composes never evict one


def _tree_digest(conf: Path) -> str | None:
    """SHA-256 of a config tree, or None when it reads the environment (its result may change without it)."""
    h = hashlib.sha256(str(conf).encode())
    for path in sorted(p for p in conf.rglob("*") if p.is_file()):
        body = path.read_bytes()
        if b"oc.env" in body or b"${env:" in body:
            return None
        h.update(str(path.relative_to(conf)).encode() + b"\0" + body)
    return h.hexdigest()


def _context() -> list[Any] | None:
    """What every composed config depends on besides its overrides: the tree, the code, Hydra's versions."""
    from icelab.composition.compose import conf_dir
    from icelab.fingerprint import code_fingerprint

    tree = _tree_digest(conf_dir())
    if tree is None:
        return None
    return [tree, code_fingerprint(), _versions()]


@functools.lru_cache(maxsize=1)
def _versions() -> list[str]:
    from icelab.fingerprint import package_version

    return ["-" if (v := package_version(name)) is None else v for name in ("hydra-core", "omegaconf")]


def _interpolated(overrides: Sequence[str]) -> bool:
    """An override with an interpolation: its value depends on more than the override text (never cached)."""
    return any("${" in o for o in overrides)


def cache_key(experiment: str | None, overrides: Sequence[str]) -> str | None:
    if _interpolated(overrides):
        return None
    context = _context()
    if context is None:
        return None
    body = json.dumps([*context, experiment, list(overrides)])
    return hashlib.sha256(body.encode()).hexdigest()[:32]


def write_cache_json(path: Path, obj: Any, max_entries: int, keep: int) -> None:
    """Write a cache entry atomically (a temp file, then a rename), then bound its directory's ``*.json`` entries
    (icelab.diskcache.bound); nothing on a read-only install."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(obj))
        os.replace(tmp, path)
    except OSError:  # a read-only install: the entry is made again next time
        return
    bound(path.parent, ".json", max_entries, keep)


class BatchCache:
    """The composed configs of one named batch (the study's runs, say) in one file, keyed as cache_key is
    without the overrides: reading one file beats composing hundreds (Composer). ``save`` keeps
    the entries used since loading (a batch that changes drops the rest). Entries are validated on use."""

    def __init__(self, name: str) -> None:
        try:
            context = _context()
        except OSError:
            context = None
        key = hashlib.sha256(json.dumps(context).encode()).hexdigest()[:32] if context else None
        self.path = CACHE_DIR / "batches" / f"{name}-{key}.json" if key else None
        self.entries: dict[str, Any] = {}
        self.used: dict[str, Any] = {}
        if self.path is not None and self.path.is_file():
            try:
                loaded = json.loads(self.path.read_text())
            except (OSError, ValueError):
                loaded = None
            self.entries = loaded if isinstance(loaded, dict) else {}
            if self.entries:
                mark_used(self.path)

    @staticmethod
    def key(experiment: str | None, overrides: Sequence[str]) -> str | None:
        return None if _interpolated(overrides) else json.dumps([experiment, list(overrides)])

    def get(self, experiment: str | None, overrides: Sequence[str]) -> dict[str, Any] | None:
        k = self.key(experiment, overrides)
        plain = self.entries.get(k) if k is not None and self.path is not None else None
        if not isinstance(plain, dict):
            return None
        self.used[k] = plain
        return plain_copy(plain)  # a copy the caller may change

    def put(self, experiment: str | None, overrides: Sequence[str], plain: dict[str, Any]) -> None:
        k = self.key(experiment, overrides)
        if k is not None and self.path is not None:
            self.used[k] = plain_copy(plain)

    def save(self) -> None:
        if self.path is not None and self.used != self.entries:
            write_cache_json(self.path, self.used, BATCH_MAX, BATCH_KEEP)


def composed(experiment: str | None, overrides: Sequence[str] = ()) -> dict[str, Any]:
    """compose.to_plain(compose.compose_config(experiment, overrides)), from the cache when it holds it.
    Raises compose.ConfigError like compose_config (errors are never cached)."""
    from icelab.composition import compose

    overrides = list(overrides)
    try:
        key = cache_key(experiment, overrides)
    except OSError:
        key = None
    path = CACHE_DIR / f"{key}.json" if key else None
    if path is not None and path.is_file():
        try:
            plain = json.loads(path.read_text())
        except (OSError, ValueError):
            plain = None
        if isinstance(plain, dict):
            compose.validate(plain)
            mark_used(path)
            return plain
    plain = compose.to_plain(compose.compose_config(experiment, overrides))
    if path is not None:
        write_cache_json(path, plain, MAX_ENTRIES, KEEP)
    return plain


_PRESETS: dict[tuple[str, str | None, str], dict[str, Any] | None] = {}


def preset(experiment: str | None, controller: str) -> dict[str, Any] | None:
    """The resolved config of an experiment with a controller option and no other override (cached), or None
    when that does not compose (a controller without an option file). Run names are relative to it."""
    from icelab.composition import compose

    key = (str(compose.conf_dir()), experiment, controller)
    if key not in _PRESETS:
        try:
            _PRESETS[key] = composed(experiment, [f"controller={controller}"])
        except compose.ConfigError:
            _PRESETS[key] = None
    return _PRESETS[key]


_SECTIONS: dict[tuple[str, str], dict[str, Any]] = {}  # (conf dir, group) -> option -> section


def option_sections(group: str) -> dict[str, Any]:
    """Each option file of a group -> its composed section (the default config with ``group=option``; cached).
    Options that do not compose on their own are left out. Run names name a group by its option with them."""
    from icelab.composition import compose

    key = (str(compose.conf_dir()), group)
    if key not in _SECTIONS:
        out = {}
        for name in compose.group_options(group):
            try:
                section = composed(None, [f"{group}={name}"]).get(group)
            except compose.ConfigError:
                continue
            if isinstance(section, dict):
                out[name] = section
        _SECTIONS[key] = out
    return _SECTIONS[key]


def shared_option_names() -> frozenset[str]:
    """Option names that more than one config group has (``none``)."""
    from icelab.composition import compose

    return _shared(str(compose.conf_dir()))


@functools.lru_cache(maxsize=4)
def _shared(conf: str) -> frozenset[str]:
    from collections import Counter

    from icelab.composition import compose

    counts = Counter(n for g in compose.override_groups() for n in compose.group_options(g))
    return frozenset(n for n, c in counts.items() if c > 1)
