"""The fast path: the closed loop compiled with numba, checked against the readable reference path."""

from icelab.fast.cache import ensure_fresh

ensure_fresh()  # before any kernel of this package is loaded from numba's cache (see icelab.fast.cache)
