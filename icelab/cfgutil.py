"""Turn a config given as a dataclass, a plain dict or an OmegaConf node into the schema dataclass."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, TypeVar, get_type_hints

T = TypeVar("T")


def coerce(cls: type[T], obj: Any) -> T:
    """cls instance from obj (an instance, a mapping with a subset of the fields, or None for the defaults).

    Nested dataclass fields are coerced recursively; unknown keys raise ValueError (typos fail loudly).
    """
    if obj is None:
        return cls()
    if isinstance(obj, cls):
        return obj
    if dataclasses.is_dataclass(obj):
        obj = dataclasses.asdict(obj)
    if not isinstance(obj, Mapping):
        try:  # OmegaConf DictConfig
            from omegaconf import OmegaConf

            obj = OmegaConf.to_container(obj, resolve=True)
        except Exception as exc:  # pragma: no cover - unexpected config type
            raise TypeError(f"cannot read a {cls.__name__} from {type(obj).__name__}") from exc
    hints = get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = set(obj) - names
    if unknown:
        raise ValueError(f"unknown {cls.__name__} keys: {sorted(unknown)}")
    kw = {}
    for key, val in obj.items():
        typ = hints.get(key)
        kw[key] = coerce(typ, val) if dataclasses.is_dataclass(typ) else val
    return cls(**kw)
