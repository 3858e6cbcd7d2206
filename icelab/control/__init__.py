"""Controllers: one interface (icelab.control.base), one module each."""

from icelab.kernel_cache import ensure_fresh_once

ensure_fresh_once()  # the compiled laws here read layout offsets: a stale numba cache is dropped before one loads
