"""The fast path: the closed loop compiled with numba, checked against the readable reference path."""

from icelab.kernel_cache import ensure_fresh_once

ensure_fresh_once()  # before any kernel of this package is loaded from numba's cache (see icelab.kernel_cache)
