"""ISA atmosphere (troposphere and lower stratosphere), imperial units."""

from __future__ import annotations

import math

RHO0_SLUGFT3 = 0.0023769  # sea-level density
T0_R = 518.67  # sea-level temperature, Rankine
LAPSE_R_PER_FT = 0.00356616
H_TROPOPAUSE_FT = 36089.24


def density_slugft3(h_ft: float) -> float:
    """ISA density at geometric altitude h (ft), slug/ft^3."""
    if h_ft <= H_TROPOPAUSE_FT:
        return RHO0_SLUGFT3 * ((T0_R - LAPSE_R_PER_FT * h_ft) / T0_R) ** 4.2559
    rho_tp = RHO0_SLUGFT3 * ((T0_R - LAPSE_R_PER_FT * H_TROPOPAUSE_FT) / T0_R) ** 4.2559
    return rho_tp * math.exp(-(h_ft - H_TROPOPAUSE_FT) / 20806.0)
