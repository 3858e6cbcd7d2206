"""ISA atmosphere (troposphere and lower stratosphere), imperial units.

density_slugft3 is compiled (numba): the one definition both engines call (icelab.fast flies it inside its
fused loop); `density_slugft3.py_func` steps through it in a debugger.
"""

from __future__ import annotations

import math

from numba import njit  # a core dependency: the compiled laws are never run as plain Python

RHO0_SLUGFT3 = 0.0023769  # sea-level density
T0_R = 518.67  # sea-level temperature, Rankine
LAPSE_R_PER_FT = 0.00356616
H_TROPOPAUSE_FT = 36089.24


@njit(cache=True)
def density_slugft3(h_ft: float) -> float:
    """ISA density at geometric altitude h (ft), slug/ft^3."""
    if h_ft <= H_TROPOPAUSE_FT:
        return RHO0_SLUGFT3 * ((T0_R - LAPSE_R_PER_FT * h_ft) / T0_R) ** 4.2559
    rho_tp = RHO0_SLUGFT3 * ((T0_R - LAPSE_R_PER_FT * H_TROPOPAUSE_FT) / T0_R) ** 4.2559
    return rho_tp * math.exp(-(h_ft - H_TROPOPAUSE_FT) / 20806.0)


T_TROPOPAUSE_R = T0_R - LAPSE_R_PER_FT * H_TROPOPAUSE_FT
GAMMA_AIR = 1.4
R_AIR_FTLBF_SLUGR = 1716.56  # specific gas constant of air, ft lbf / (slug R)


def temperature_R(h_ft: float) -> float:
    """ISA temperature at geometric altitude h (ft), Rankine (the density above's temperature)."""
    return T0_R - LAPSE_R_PER_FT * min(h_ft, H_TROPOPAUSE_FT)


def speed_of_sound_fps(h_ft: float) -> float:
    """ISA speed of sound at h (ft), ft/s: sqrt(gamma R T); for the Mach number of an imported aircraft."""
    return math.sqrt(GAMMA_AIR * R_AIR_FTLBF_SLUGR * temperature_R(h_ft))
