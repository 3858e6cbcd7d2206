"""make_controller: config data in, a controller with frozen parameters out."""

from __future__ import annotations

from typing import Any

import numpy as np

from icelab import schema
from icelab.cfgutil import coerce
from icelab.config import ControllerConfig
from icelab.control import critic as C
from icelab.control.adp import K_SCALINGS, REGRESSOR_INPUTS, W0_CONVENTIONS, ADPController, ADPParams
from icelab.control.allocation import AllocationCost, EffectorLimits, make_allocator
from icelab.control.indipi import INDIPIController, INDIPIParams
from icelab.control.ndi import NDIParams

CONTROLLERS = ("adp", "proportional", "indipi")
DEG = np.pi / 180.0


def _trim_delta(trim: Any) -> np.ndarray:
    d = trim.delta if hasattr(trim, "delta") else trim
    d = np.zeros(schema.N_EFF) if d is None else np.asarray(d, dtype=float)
    if d.shape != (schema.N_EFF,):
        raise ValueError(f"trim deflections must have shape ({schema.N_EFF},), not {d.shape}")
    return d


def make_controller(
    cfg: Any, plant: Any, ctrl_aero: Any, trim: Any, dt_s: float, indipi_uses_plant_model: bool | None = None
):
    """A Controller (icelab.control.base) from config.

    cfg: the whole Config (its `controller` and `interpolation` groups are read) or a ControllerConfig / dict.
    ctrl_aero: the controller's aero model (linear interpolation by default). trim: a TrimPoint or the 11 trim
    deflections, deg. INDIPI uses plant.aero instead when `interpolation.indipi_uses_plant_model` (read from
    the whole Config, or passed explicitly); given only a ControllerConfig, it uses ctrl_aero as handed in.
    """
    if hasattr(cfg, "controller") or (isinstance(cfg, dict) and "controller" in cfg):
        get = (lambda k: getattr(cfg, k, None)) if hasattr(cfg, "controller") else cfg.get
        ccfg = coerce(ControllerConfig, get("controller"))
        interp = get("interpolation")
        if indipi_uses_plant_model is None and interp is not None:
            interp_get = interp.get if isinstance(interp, dict) else lambda k, d=None: getattr(interp, k, d)
            indipi_uses_plant_model = bool(interp_get("indipi_uses_plant_model", True))
    else:
        ccfg = coerce(ControllerConfig, cfg)
    if indipi_uses_plant_model is None:  # no interpolation group given: use the aero model handed in
        indipi_uses_plant_model = False
    ndi = NDIParams(K1_per_s=np.asarray(ccfg.ndi.K1_per_s, dtype=float))
    limits = EffectorLimits.from_schema()
    if ccfg.name in ("adp", "proportional"):
        return ADPController(_adp_params(ccfg, ndi, plant, ctrl_aero, trim, dt_s, limits), name=ccfg.name)
    if ccfg.name == "indipi":
        c = ccfg.indipi
        prm = INDIPIParams(
            ndi=ndi,
            K_rate_per_s=np.asarray(c.K_rate_per_s, dtype=float),
            feedforward=bool(c.feedforward),
            allocate=make_allocator(c.allocator, _allocation_cost(ccfg, trim)),
            limits=limits,
            dt_s=float(dt_s),
            aero=plant.aero if indipi_uses_plant_model else ctrl_aero,
            plant=plant,
        )
        return INDIPIController(prm)
    raise ValueError(f"controller.name must be one of {CONTROLLERS}, not {ccfg.name!r}")


def _allocation_cost(ccfg: ControllerConfig, trim: Any) -> AllocationCost:
    """The ADP's R (per deg^2) and cost origin, and the WLS weights, for INDIPI's allocator."""
    a, c = ccfg.adp, ccfg.indipi
    unit = _cost_unit(a)
    origin = _trim_delta(trim) if a.delta_origin == "trim" else np.zeros(schema.N_EFF)
    return AllocationCost(
        R_deg=np.full(schema.N_EFF, float(a.R) * unit**2),
        delta_p_deg=origin,
        gamma=float(c.wls_gamma),
        axis_weight=str(c.wls_axis_weight),
    )


def _cost_unit(a) -> float:
    """Units of delta in the ADP's cost per deg (1 for deg, pi/180 for rad); checks the origin choice too."""
    if a.delta_units not in ("deg", "rad"):
        raise ValueError(f"controller.adp.delta_units must be 'deg' or 'rad', not {a.delta_units!r}")
    if a.delta_origin not in ("trim", "zero"):
        raise ValueError(f"controller.adp.delta_origin must be 'trim' or 'zero', not {a.delta_origin!r}")
    return 1.0 if a.delta_units == "deg" else DEG


def _adp_params(ccfg: ControllerConfig, ndi, plant, ctrl_aero, trim, dt_s, limits) -> ADPParams:
    a = ccfg.adp
    unit = _cost_unit(a)
    if a.K_scaling not in K_SCALINGS:
        raise ValueError(f"controller.adp.K_scaling must be one of {', '.join(K_SCALINGS)}, not {a.K_scaling!r}")
    if a.regressor_input not in REGRESSOR_INPUTS:
        allowed = ", ".join(REGRESSOR_INPUTS)
        raise ValueError(f"controller.adp.regressor_input must be one of {allowed}, not {a.regressor_input!r}")
    if a.W0_convention not in W0_CONVENTIONS:
        allowed = ", ".join(W0_CONVENTIONS)
        raise ValueError(f"controller.adp.W0_convention must be one of {allowed}, not {a.W0_convention!r}")
    n = schema.N_EFF
    origin = _trim_delta(trim) if a.delta_origin == "trim" else np.zeros(n)
    basis = C.PAPER_BASIS
    W0 = float(a.W0_scale) * np.asarray(a.W0, dtype=float)
    if a.bias_neuron:  # Psi_8 = 1 carries the constant part of the value (it has no gradient: no policy term)
        basis = C.PolynomialBasis(np.vstack([basis.exponents, np.zeros((1, 3), dtype=int)]))
        W0 = np.append(W0, 0.0)
    return ADPParams(
        ndi=ndi,
        basis=basis,
        lam_per_s=float(a.lam_per_s),
        R_diag=np.full(n, float(a.R)),
        Q_diag=np.full(3, float(a.Q)),
        v_per_s=float(a.v_per_s),
        W0=W0,
        delta_bar=np.full(n, float(a.delta_bar)),
        unit_per_deg=unit,
        delta_origin_deg=origin,
        critic=C.CriticParams(
            k_per_s=float(a.k_filter_per_s), K_diag=np.full(basis.n_features, float(a.K)), h_s=float(dt_s)
        ),
        learn=bool(a.learn) and ccfg.name == "adp",
        W0_bandwidth_rps=float(a.W0_bandwidth_rps),
        W0_convention=a.W0_convention,
        K_scaling=a.K_scaling,
        regressor_input=a.regressor_input,
        lo_deg=limits.lo_deg,
        hi_deg=limits.hi_deg,
        aero=ctrl_aero,
        plant=plant,
    )
