"""Human-readable run names: ``<experiment>-<controller>[-<settings>]-<hash10>``.

The settings are the config values that differ from the experiment's preset composed with the same
controller option (``icelab show-config EXP controller=CTRL``), in config order, each as an abbreviated key
followed by its value: ``sim2-adp-db5.6-seed1-3f2a9c01d4``. At most ``MAX_SETTINGS`` are spelled out; more
add ``+N``. The hash (``config_hash``) alone identifies the run; the name only helps a reader.

Short names (``resolve_run``): an exact run id, else an exact name (the id without its hash), else a unique
id prefix; anything else is an error listing the candidates.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from icelab.cfgutil import flatten

MAX_SETTINGS = 3
HASH_LEN = 10
# Keys readers ask for most, with short names; any other key is its last part without its unit suffix.
ABBREV = {
    "controller.adp.delta_bar": "db",
    "sim.seed": "seed",
    "sim.duration_s": "T",
    "sim.dt_s": "dt",
    "controller.adp.W0_bandwidth_rps": "W0bw",
    "controller.adp.K_scale_with_W0": "KW0",
    "controller.indipi.K_rate_per_s": "Krate",
    "controller.ndi.K1_per_s": "K1",
    "interpolation.plant": "plant",
    "interpolation.controller": "ctrlinterp",
    "aircraft.aero_db": "aero",
    "sensors.kind": "sensors",  # a scenario group's kind names its group (sensors_imu, not kind_imu)
    "faults.kind": "fault",
    "command.kind": "cmd",
    "disturbance.kind": "dist",
}
NOT_SHOWN = ("experiment", "controller.name", "hydra", "out", "output_dir")  # in the name already, or paths
# A unit suffix: one or more unit words at the end, so compound units go too (gyro_noise_dps_rthz -> gyronoise,
# autothrottle_gain_lbf_per_fps -> autothrottlegain).
_UNIT = re.compile(r"(?:_(?:per_s|per_fps|rthz|slugft2|deg2s|rps2|rps|dps|fps|ft2|ft|lbf|deg|s))+$")
_HASH = re.compile(rf"-[0-9a-f]{{{HASH_LEN}}}$")


def abbreviate(key: str) -> str:
    """``controller.adp.delta_bar`` -> ``db``; other keys: their last part without the unit suffix."""
    return ABBREV.get(key) or _UNIT.sub("", key.rsplit(".", 1)[-1]).replace("_", "")


def format_value(value: Any) -> str:
    """A value as file-name text: 17.8, on/off, 3 for [3, 3, 3], 1_2_3 for [1, 2, 3], a path's stem."""
    if isinstance(value, bool):
        return "on" if value else "off"
    if isinstance(value, list | tuple):
        parts = [format_value(v) for v in value]
        return parts[0] if parts and len(set(parts)) == 1 else "_".join(parts)
    if isinstance(value, int | float):
        return f"{value:g}".replace("-", "m")  # '-' separates the parts of a name
    text = str(value)
    if "/" in text or text.endswith(".npz"):
        text = Path(text).stem
    return re.sub(r"[^A-Za-z0-9.]+", "_", text).strip("_")[:12] or "x"


def settings_tag(config: Mapping[str, Any], base: Mapping[str, Any] | None) -> str:
    """The settings part of a run name: what ``config`` changes from ``base`` (empty without a base)."""
    if not base:
        return ""
    ref = flatten(base)
    changed = [
        (key, value)
        for key, value in flatten(config).items()
        if not any(key == n or key.startswith(n + ".") for n in NOT_SHOWN) and (key not in ref or ref[key] != value)
    ]
    tokens = []
    for key, value in changed[:MAX_SETTINGS]:
        sep = "" if _numeric(value) or isinstance(value, bool) else "_"
        tokens.append(abbreviate(key) + sep + format_value(value))
    if len(changed) > MAX_SETTINGS:
        tokens.append(f"+{len(changed) - MAX_SETTINGS}")
    return "-".join(tokens)


def _numeric(value: Any) -> bool:
    if isinstance(value, list | tuple):
        return bool(value) and all(_numeric(v) for v in value)
    return isinstance(value, int | float) and not isinstance(value, bool)


def run_name(run_id: str) -> str:
    """A run id without its hash: ``sim2-adp-db5.6-3f2a9c01d4`` -> ``sim2-adp-db5.6``."""
    return _HASH.sub("", run_id)
