"""Frozen aircraft parameters (paper Table 1 and section 5)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from icelab import schema
from icelab.table1 import TABLE1

G0_FPS2 = 32.174  # standard gravity, ft/s^2


@dataclass(frozen=True)
class MassGeometry:
    """Mass, inertia and reference geometry; paper Table 1 (ft, slug, slug ft^2, lbf)."""

    weight_lbf: float = TABLE1["weight_lbf"]
    Ixx_slugft2: float = TABLE1["Ixx_slugft2"]
    Iyy_slugft2: float = TABLE1["Iyy_slugft2"]
    Izz_slugft2: float = TABLE1["Izz_slugft2"]
    Ixz_slugft2: float = TABLE1["Ixz_slugft2"]
    span_ft: float = TABLE1["span_ft"]
    mac_ft: float = TABLE1["mac_ft"]
    S_ft2: float = TABLE1["S_ft2"]
    # x_cg and x_ac of Table 1 are built into the aero tables (icelab/table1.py).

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
    names: tuple[str, ...] = schema.EFFECTORS  # another aircraft's effectors: every tuple above has their count


@dataclass(frozen=True)
class Aircraft:
    """Everything the plant needs except the aerodynamic tables."""

    mg: MassGeometry = field(default_factory=MassGeometry)
    act: Actuators = field(default_factory=Actuators)
    name: str = "ICE (surrogate aero)"
    # c.g. -> the thrust line, body axes, ft (the ICE's passes through the c.g.)
    thrust_arm_ft: tuple[float, float, float] = (0.0, 0.0, 0.0)
