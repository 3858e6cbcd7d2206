"""The pure dynamics, below the controllers: the plant (forces, moments, actuators), the rigid-body equations of
motion, trim, linearisation, and the calibration of an aero database through them."""

from icelab.kernel_cache import ensure_fresh_once

ensure_fresh_once()  # before a compiled law of this package is loaded from numba's cache (icelab.kernel_cache)
