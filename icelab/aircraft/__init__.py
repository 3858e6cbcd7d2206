"""The ICE aircraft: mass properties, geometry, actuators, aero model, forces and moments."""

from icelab.kernel_cache import ensure_fresh_once

ensure_fresh_once()  # before a compiled law of this package is loaded from numba's cache (icelab.kernel_cache)
