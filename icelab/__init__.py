"""icelab: a workbench for flight-control research on the ICE tailless aircraft."""

__version__ = "0.1.0"
