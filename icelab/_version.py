"""The package version, a leaf module: every layer may read it without importing the notebook API (icelab)."""

__version__ = "0.1.0"  # as pyproject.toml
