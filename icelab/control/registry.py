"""The registry of controller builders by ``controller.name``: the one list of controller kinds (config
validation and the CLI read it). Its own small module, so that composing a config imports no control law (and
so no compiled code): the built-in kinds are listed here by name, and icelab.control.factory registers their
builders when it is imported (make_controller lives there, so every build sees them)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

Builder = Callable[..., Any]  # (cfg, plant, ctrl_aero, trim_delta_deg, dt_s) -> Controller (icelab.control.base)
BUILT_IN = ("adp", "indipi", "proportional")
CONTROLLERS: dict[str, Builder | None] = dict.fromkeys(BUILT_IN)  # None until icelab.control.factory is imported


def register_controller(name: str, build: Builder) -> None:
    """Make ``controller.name=<name>`` build its controller with ``build`` (README, Extending)."""
    CONTROLLERS[name] = build
