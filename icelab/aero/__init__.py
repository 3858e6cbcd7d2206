"""Aerodynamic database: tables as data (`tables`), and linear / cubic-spline models over them (`model`)."""

from icelab.aero.model import AeroModel, make_aero_model
from icelab.aero.tables import AeroFileError, AeroTables, load_tables

__all__ = ["AeroFileError", "AeroModel", "AeroTables", "load_tables", "make_aero_model"]
