"""make_controller: a typed Config in, a controller with frozen parameters out.

CONTROLLERS (icelab.control.registry, re-exported here) is the registry of builders by ``controller.name``. A
builder takes (cfg, plant, ctrl_aero, trim_delta_deg, dt_s) and returns a Controller (icelab.control.base);
``register_controller`` adds one (README, "Extending"); build_adp and build_indipi are the built-in ones.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from icelab import schema
from icelab.choices import DELTA_ORIGINS, DELTA_UNITS, K_SCALINGS, REGRESSOR_INPUTS, W0_CONVENTIONS
from icelab.config import Config, ControllerConfig
from icelab.control import critic as C
from icelab.control.adp import ADPController, ADPParams
from icelab.control.allocation import AllocationCost, EffectorLimits, make_allocator
from icelab.control.base import Controller, EffortWeights
from icelab.control.indipi import INDIPIController, INDIPIParams
from icelab.control.ndi import NDIParams
from icelab.control.registry import CONTROLLERS, register_controller
from icelab.units import DEG

Builder = Callable[[Config, Any, Any, np.ndarray, float], Controller]


def make_controller(cfg: Config, plant: Any, ctrl_aero: Any, trim_delta_deg: np.ndarray, dt_s: float) -> Controller:
    """The Controller of ``cfg.controller.name``, built from the whole typed Config.

    ctrl_aero: the controller's aero model (``interpolation.controller``); trim_delta_deg: the trim
    deflections (one per plant effector), deg. Other config shapes (a dict, a DictConfig) are converted at the edge
    (icelab.sim.setup.to_config).
    """
    if not isinstance(cfg, Config):
        raise TypeError(f"make_controller takes an icelab.config.Config, not {type(cfg).__name__}")
    build = CONTROLLERS.get(cfg.controller.name)
    if build is None:
        raise ValueError(f"controller.name must be one of {tuple(CONTROLLERS)}, not {cfg.controller.name!r}")
    return build(cfg, plant, ctrl_aero, _trim_delta(trim_delta_deg, plant), float(dt_s))


def _trim_delta(trim_delta_deg: Any, plant: Any = None) -> np.ndarray:
    d = np.asarray(trim_delta_deg, dtype=float)
    n = schema.N_EFF if plant is None else len(plant.effectors)
    if d.shape != (n,):
        raise ValueError(f"trim deflections must have shape ({n},), not {d.shape}")
    return d


def effector_limits(plant: Any) -> EffectorLimits:
    """The position and rate limits the controllers know: the plant's aircraft's (the ICE's: schema's)."""
    a = plant.act
    return EffectorLimits(lo_deg=np.array(a.lo), hi_deg=np.array(a.hi), rate_dps=np.array(a.rate))


def _ndi(ccfg: ControllerConfig) -> NDIParams:
    return NDIParams(K1_per_s=np.asarray(ccfg.ndi.K1_per_s, dtype=float))


def build_adp(cfg: Config, plant: Any, ctrl_aero: Any, trim_delta: np.ndarray, dt_s: float) -> ADPController:
    """ADP (learning) or proportional (the same law with W frozen at W0), by controller.name."""
    ccfg = cfg.controller
    prm = _adp_params(ccfg, _ndi(ccfg), plant, ctrl_aero, trim_delta, dt_s, effector_limits(plant))
    return ADPController(prm, name=ccfg.name)


def build_indipi(cfg: Config, plant: Any, ctrl_aero: Any, trim_delta: np.ndarray, dt_s: float) -> INDIPIController:
    """INDIPI; its model is the plant's (``interpolation.indipi_uses_plant_model``, paper section 5.1) or the
    controllers' interpolation."""
    ccfg, c = cfg.controller, cfg.controller.indipi
    prm = INDIPIParams(
        ndi=_ndi(ccfg),
        K_rate_per_s=np.asarray(c.K_rate_per_s, dtype=float),
        feedforward=bool(c.feedforward),
        allocate=make_allocator(c.allocator, _allocation_cost(ccfg, trim_delta)),
        limits=effector_limits(plant),
        dt_s=dt_s,
        aero=plant.aero if cfg.interpolation.indipi_uses_plant_model else ctrl_aero,
        plant=plant,
        effort=effort_weights(ccfg, trim_delta),
    )
    return INDIPIController(prm)


def effort_weights(ccfg: ControllerConfig, trim_delta: np.ndarray) -> EffortWeights:
    """The effector cost every controller is measured by unless it declares its own: the ADP's R (per deg^2)
    and origin (controller.adp.R, delta_units, delta_origin), the paper's comparison of effort."""
    a = ccfg.adp
    origin = trim_delta if a.delta_origin == "trim" else np.zeros(trim_delta.size)
    return EffortWeights(float(a.R) * _cost_unit(a) ** 2, np.asarray(origin, dtype=float))


class Capabilities(NamedTuple):
    """What the loop reads of a controller (icelab.control.base.Controller)."""

    compiled: bool
    n_features: int
    effort: EffortWeights


def capabilities(ctrl: Any, cfg: Config, trim_delta: np.ndarray) -> Capabilities:
    """The declared fields of a controller, with the defaults of one that declares none (README, Extending):
    not compiled, no critic, the ADP's effort weights."""
    effort = getattr(ctrl, "effort", None) or effort_weights(cfg.controller, np.asarray(trim_delta, dtype=float))
    return Capabilities(bool(getattr(ctrl, "compiled", False)), int(getattr(ctrl, "n_features", 0)), effort)


def learned_gain(ctrl: Any, state: Any) -> np.ndarray | None:
    """The controller's learning gain per critic weight at its state, or None."""
    fn = getattr(ctrl, "learned_gain", None)
    return None if fn is None else fn(state)


def _allocation_cost(ccfg: ControllerConfig, trim_delta: np.ndarray) -> AllocationCost:
    """The ADP's R (per deg^2) and cost origin, and the WLS weights, for INDIPI's allocator."""
    a, c = ccfg.adp, ccfg.indipi
    unit = _cost_unit(a)
    origin = trim_delta if a.delta_origin == "trim" else np.zeros(trim_delta.size)
    return AllocationCost(
        R_deg=np.full(trim_delta.size, float(a.R) * unit**2),
        delta_p_deg=origin,
        gamma=float(c.wls_gamma),
        axis_weight=str(c.wls_axis_weight),
    )


def _cost_unit(a) -> float:
    """Units of delta in the ADP's cost per deg (1 for deg, pi/180 for rad); checks the origin choice too."""
    if a.delta_units not in DELTA_UNITS:
        raise ValueError(f"controller.adp.delta_units must be one of {', '.join(DELTA_UNITS)}, not {a.delta_units!r}")
    if a.delta_origin not in DELTA_ORIGINS:
        allowed = ", ".join(DELTA_ORIGINS)
        raise ValueError(f"controller.adp.delta_origin must be one of {allowed}, not {a.delta_origin!r}")
    return 1.0 if a.delta_units == "deg" else DEG


def _adp_params(ccfg: ControllerConfig, ndi, plant, ctrl_aero, trim_delta, dt_s, limits) -> ADPParams:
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
    every = a.lambda_min_every_steps
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ValueError(f"controller.adp.lambda_min_every_steps must be an integer >= 1, not {every!r}")
    n = trim_delta.size
    origin = trim_delta if a.delta_origin == "trim" else np.zeros(n)
    basis = C.paper_basis(a.bias_neuron)  # Psi_8 = 1 carries the value's constant part (no gradient: no policy term)
    W0 = float(a.W0_scale) * np.asarray(a.W0, dtype=float)
    if a.bias_neuron:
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
        lambda_min_every_steps=every,
        lo_deg=limits.lo_deg,
        hi_deg=limits.hi_deg,
        aero=ctrl_aero,
        plant=plant,
    )


register_controller("adp", build_adp)
register_controller("indipi", build_indipi)
register_controller("proportional", build_adp)
