"""Controllers: one interface (icelab.control.base), one module each."""

from icelab.kernel_cache import ensure_fresh

ensure_fresh()  # the compiled laws here read layout offsets: a stale numba cache is dropped before one loads
