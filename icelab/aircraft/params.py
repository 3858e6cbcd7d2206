"""Frozen aircraft parameters (paper Table 1 and section 5)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from icelab import schema

G0_FPS2 = 32.174  # standard gravity, ft/s^2


@dataclass(frozen=True)
class MassGeometry:
    """Mass, inertia and reference geometry; paper Table 1 (ft, slug, slug ft^2, lbf)."""

    weight_lbf: float = 32750.0
    Ixx_slugft2: float = 35479.0
    Iyy_slugft2: float = 78451.0
    Izz_slugft2: float = 110627.0
    Ixz_slugft2: float = -525.0
    span_ft: float = 37.50
    mac_ft: float = 28.75
    S_ft2: float = 808.60
    # Table 1 also gives x_cg = 38.84 % and x_ac = 38.00 % of the MAC. They are built into the aero tables
    # (moments about that c.g., docs/aero_surrogate.md), so they are not parameters here: moving the c.g.
    # means regenerating the tables.

    @property
    def mass_slug(self) -> float:
        return self.weight_lbf / G0_FPS2

    @property
    def inertia(self) -> np.ndarray:
        """Inertia tensor J, eq. (6), slug ft^2 (Ixz enters with the sign Table 1 gives)."""
        return np.array(
            [
                [self.Ixx_slugft2, 0.0, self.Ixz_slugft2],
                [0.0, self.Iyy_slugft2, 0.0],
                [self.Ixz_slugft2, 0.0, self.Izz_slugft2],
            ]
        )


@dataclass(frozen=True)
class Actuators:
    """Second-order actuators a*b/((s+a)(s+b)) with position and rate limits.

    ``gain`` is the numerator: a*b gives unit DC gain. The paper prints 10*100 for the
    non-leading-edge surfaces (DC gain 0.25); the default is the unit-gain 40*100, see
    docs/interpretation.md.
    """

    pole_a: tuple[float, ...] = tuple(18.0 if le else 40.0 for le in schema.LEADING_EDGE)
    pole_b: tuple[float, ...] = (100.0,) * schema.N_EFF
    gain: tuple[float, ...] = tuple(1800.0 if le else 4000.0 for le in schema.LEADING_EDGE)
    min_deg: tuple[float, ...] = schema.EFFECTOR_MIN_DEG
    max_deg: tuple[float, ...] = schema.EFFECTOR_MAX_DEG
    rate_dps: tuple[float, ...] = schema.EFFECTOR_RATE_DPS


@dataclass(frozen=True)
class Aircraft:
    """Everything the plant needs except the aerodynamic tables."""

    mg: MassGeometry = field(default_factory=MassGeometry)
    act: Actuators = field(default_factory=Actuators)
    name: str = "ICE (surrogate aero)"
