"""Unit constants, defined once (the lowest layer: imports nothing of icelab). Module globals, so numba-compiled
functions read them as compile-time constants."""

from __future__ import annotations

import numpy as np

RAD2DEG = 180.0 / np.pi  # deg per rad, 57.29577951308232
DEG = np.pi / 180.0  # rad per deg
