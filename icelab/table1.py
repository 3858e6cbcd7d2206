"""Paper Table 1: the ICE aircraft's mass, inertia and reference geometry (lbf, slug ft^2, ft, ft^2), the one
source of these numbers. icelab.aircraft.params.MassGeometry and icelab.config.AircraftConfig (so the composed
config too) take their defaults from here; a data-layer leaf, so both may read it.

Table 1 also gives x_cg = 38.84 % and x_ac = 38.00 % of the MAC. They are built into the aero tables (moments
about that c.g., docs/aero_surrogate.md), so they are not parameters: moving the c.g. means regenerating the tables.
"""

from __future__ import annotations

from types import MappingProxyType

TABLE1 = MappingProxyType(
    {
        "weight_lbf": 32750.0,
        "Ixx_slugft2": 35479.0,
        "Iyy_slugft2": 78451.0,
        "Izz_slugft2": 110627.0,
        "Ixz_slugft2": -525.0,
        "span_ft": 37.50,
        "mac_ft": 28.75,
        "S_ft2": 808.60,
    }
)
