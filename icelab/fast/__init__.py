"""The fast path: the closed loop compiled with numba, checked against the readable reference path."""

from icelab.kernel_cache import ensure_fresh

ensure_fresh()  # before any kernel of this package is loaded from numba's cache (see icelab.kernel_cache)
