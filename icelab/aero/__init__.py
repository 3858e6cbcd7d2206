"""Aerodynamic database: tables as data (`tables`), and linear / cubic-spline models over them (`model`).

The names are imported on first use (PEP 562): `from icelab.aero.tables import ...` alone must not import the
models' numba kernels (a sweep's parent process only hashes the table file)."""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {
    "AeroModel": "icelab.aero.model",
    "make_aero_model": "icelab.aero.model",
    "AeroFileError": "icelab.aero.tables",
    "AeroTables": "icelab.aero.tables",
    "load_tables": "icelab.aero.tables",
}
__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(_WHERE[name]), name)
