"""The registries of controller builders by ``controller.name`` and of allocator builders by
``controller.indipi.allocator``: the one list of each kind (config validation and the CLI read them). Its own
small module, so that composing a config imports no control law (and so no compiled code): the built-in kinds are
listed here by name, and icelab.control.factory and icelab.control.allocation register their builders when
imported (make_controller and make_allocator live there, so every build sees them)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

Builder = Callable[..., Any]  # (cfg, plant, ctrl_aero, trim_delta_deg, dt_s) -> Controller (icelab.control.base)
BUILT_IN = ("adp", "indipi", "proportional")
CONTROLLERS: dict[str, Builder | None] = dict.fromkeys(BUILT_IN)  # None until icelab.control.factory is imported
BUILT_IN_ALLOCATORS = ("pinv", "rpi", "wls")
# (AllocationCost) -> Allocator, icelab.control.allocation; None until that module is imported (it fills them).
ALLOCATORS: dict[str, Builder | None] = dict.fromkeys(BUILT_IN_ALLOCATORS)


def register_controller(name: str, build: Builder) -> None:
    """Make ``controller.name=<name>`` build its controller with ``build`` (README, Extending)."""
    CONTROLLERS[name] = build
