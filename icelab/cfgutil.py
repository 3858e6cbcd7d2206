"""Turn a config given as a dataclass, a plain dict or an OmegaConf node into the schema dataclass; flatten one."""

from __future__ import annotations

import dataclasses
import functools
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

from icelab.config import Config

T = TypeVar("T")


def coerce(cls: type[T], obj: Any) -> T:
    """cls instance from obj (an instance, a mapping with a subset of the fields, or None for the defaults).

    The same OmegaConf structured merge as the whole config (icelab.sim.setup.to_config): nested fields,
    types and unknown keys are checked; a bad key or value raises ValueError.
    """
    if obj is None:
        return cls()
    if isinstance(obj, cls):
        return obj
    fast = build_plain(cls, obj)
    if fast is not None:
        return fast
    from omegaconf import OmegaConf  # here: a plain dict (the usual case) needs no OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    try:
        return OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(cls), obj))
    except OmegaConfBaseException as exc:
        raise ValueError(f"{cls.__name__}: {str(exc).splitlines()[0]}") from None


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}``."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        if isinstance(value, Mapping):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


@functools.lru_cache(maxsize=64)
def _fields(cls: type) -> dict[str, Any]:
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls) if f.init}


def _value(kind: Any, value: Any) -> tuple[bool, Any]:
    """(ok, value as OmegaConf's merge would store it) for the plain value types; ok False: let OmegaConf judge."""
    vt = type(value)
    args = typing.get_args(kind)
    if type(None) in args and len(args) == 2:  # Optional[X] (``X | None``)
        if value is None:
            return True, None
        (kind,) = (a for a in args if a is not type(None))
    if kind is float:
        return (True, float(value)) if vt is float or vt is int else (False, None)
    if kind is int or kind is str or kind is bool:
        return (vt is kind), value
    if dataclasses.is_dataclass(kind):
        built = build_plain(kind, value) if vt is dict else None
        return built is not None, built
    if typing.get_origin(kind) is list and vt is list:
        (item,) = typing.get_args(kind) or (None,)
        out = []
        for v in value:
            ok, v = _value(item, v)
            if not ok:
                return False, None
            out.append(v)
        return True, out
    return False, None


def build_plain(cls: type[T], obj: Any) -> T | None:
    """cls from a plain dict of exactly-typed values (what compose.to_plain gives), as the OmegaConf merge builds
    it (ints in float fields become floats, missing keys take their defaults), in well under a millisecond; None
    when anything is unusual (an unknown key, another type, an OmegaConf node): coerce then lets OmegaConf
    validate and word the error."""
    if type(obj) is not dict:
        return None
    fields = _fields(cls)
    kwargs = {}
    for key, value in obj.items():
        if key not in fields:
            return None
        ok, v = _value(fields[key], value)
        if not ok:
            return None
        kwargs[key] = v
    return cls(**kwargs)


def to_config(cfg: Any) -> Config:
    """Accept a Config, a DictConfig or a plain dict; validate it against the schema."""
    if isinstance(cfg, Config):
        return cfg
    fast = build_plain(Config, cfg)  # a plain, exactly typed dict (a sweep's job): no OmegaConf merge
    if fast is not None:
        return fast
    from omegaconf import DictConfig, OmegaConf  # here: a plain dict (a run's usual input) needs no OmegaConf

    merged = OmegaConf.merge(OmegaConf.structured(Config), cfg if isinstance(cfg, DictConfig) else dict(cfg))
    return OmegaConf.to_object(merged)


def yaml_load(text: str) -> Any:
    """yaml.safe_load, with libyaml's C parser when PyYAML has it (about 10x faster; the same safe subset)."""
    import yaml

    return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def plain_copy(obj: Any) -> Any:
    """A deep copy of plain config data (dicts, lists, scalars)."""
    if isinstance(obj, dict):
        return {k: plain_copy(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [plain_copy(v) for v in obj]
    return obj
