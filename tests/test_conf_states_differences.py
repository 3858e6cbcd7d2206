"""Each option in conf/<group>/ states only what differs from its schema (icelab/config.py), issue 25 item 6:
one source for each default. Kept on purpose: the keys that say what the option is (name, kind, axis)."""

from pathlib import Path

import pytest
from omegaconf import OmegaConf

from icelab import config as schemas

CONF = Path(__file__).resolve().parents[1] / "conf"
IDENTITY_KEYS = {"name", "kind", "axis"}
OPTIONS = sorted(p for p in CONF.glob("*/*.yaml") if p.parent.name != "experiment")


def restated(option, schema, path=()):
    for key, value in option.items():
        if key == "defaults" or key not in schema:
            continue
        default = schema[key]
        if OmegaConf.is_dict(value) and OmegaConf.is_dict(default):
            yield from restated(value, default, (*path, key))
        elif not (not path and key in IDENTITY_KEYS) and _plain(value) == _plain(default):
            yield ".".join((*path, key))


def _plain(v):
    return OmegaConf.to_container(v) if OmegaConf.is_config(v) else v


def test_every_group_has_options():
    assert {p.parent.name for p in OPTIONS} >= {"aircraft", "controller", "command", "sensors", "sim", "store"}


@pytest.mark.parametrize("path", OPTIONS, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_option_states_only_what_differs_from_its_schema(path):
    schema = OmegaConf.structured(schemas.Config)
    if not path.read_text().startswith("# @package _global_"):  # an option of its group (most of them)
        schema = schema[path.parent.name]
    assert list(restated(OmegaConf.load(path), schema)) == [], f"{path.relative_to(CONF)} restates schema defaults"
