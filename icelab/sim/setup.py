"""From a resolved config to frozen simulation objects: aircraft, plant, controller model, trim, x0."""

from __future__ import annotations

import functools
import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from icelab import schema
from icelab.aircraft.params import Actuators, Aircraft, MassGeometry
from icelab.cfgutil import to_config
from icelab.choices import INITIAL_MODES, INTERPOLATIONS
from icelab.config import AircraftConfig, Config
from icelab.dynamics.plant import Plant
from icelab.dynamics.trim import TrimPoint, make_state, trim
from icelab.units import DEG


def aircraft_from_config(a: AircraftConfig) -> Aircraft:
    if a.jsbsim:
        return _imported(a)[0]
    mg = MassGeometry(
        weight_lbf=a.weight_lbf,
        Ixx_slugft2=a.Ixx_slugft2,
        Iyy_slugft2=a.Iyy_slugft2,
        Izz_slugft2=a.Izz_slugft2,
        Ixz_slugft2=a.Ixz_slugft2,
        span_ft=a.span_ft,
        mac_ft=a.mac_ft,
        S_ft2=a.S_ft2,
    )
    gain = tuple(a.actuator_le_gain if le else a.actuator_fast_gain for le in schema.LEADING_EDGE)
    return Aircraft(mg=mg, act=replace(Actuators(), gain=gain))


@functools.lru_cache(maxsize=8)
def _aero_models(source: str, mtime: float, kinds: tuple[str, ...]) -> dict[str, Any]:
    from icelab.aero import load_tables, make_aero_model
    from icelab.aero.tables import surrogate_path
    from icelab.sim.model_cache import cached_models

    path = surrogate_path() if source == "surrogate" else Path(source)
    return cached_models(functools.partial(load_tables, source), path, kinds, make_aero_model)


def aero_models(source: str) -> dict[str, Any]:
    """Linear and cubic models over one table file, cached per process (keyed on path and mtime)."""
    mtime = os.path.getmtime(source) if source != "surrogate" and os.path.exists(source) else 0.0
    return _aero_models(source, mtime, INTERPOLATIONS)


def build_plant(cfg: Config) -> tuple[Plant, Any]:
    """(plant with the plant's interpolation, the controller's aero model)."""
    for role in ("plant", "controller"):
        kind = getattr(cfg.interpolation, role)
        if kind not in INTERPOLATIONS:
            raise ValueError(f"interpolation.{role} must be one of {INTERPOLATIONS}, not {kind!r}")
    if cfg.aircraft.jsbsim:  # one model: the function trees (interpolation.* do not apply)
        ac, aero = _imported(cfg.aircraft)
        return _plant(ac, aero), aero
    models = aero_models(cfg.aircraft.aero_db)
    plant = _plant(aircraft_from_config(cfg.aircraft), models[cfg.interpolation.plant])
    return plant, models[cfg.interpolation.controller]


def _imported(a: AircraftConfig) -> tuple[Aircraft, Any]:
    """The JSBSim aircraft of ``aircraft.jsbsim`` (icelab.dynamics.jsbsim_aero), cached per process."""
    from icelab.dynamics.jsbsim_aero import imported

    poles = tuple(float(p) for p in a.actuator_poles_per_s)
    if len(poles) != 2 or not all(np.isfinite(p) and p > 0 for p in poles):
        raise ValueError(f"aircraft.actuator_poles_per_s must be two positive poles (1/s), not {list(poles)}")
    return imported(str(a.jsbsim), tuple(str(e) for e in a.effectors), poles)


@functools.lru_cache(maxsize=16)
def _plant(ac: Aircraft, aero: Any) -> Plant:
    return Plant.build(ac, aero)


def flown_plant(cfg: Config, nominal: Plant) -> Plant:
    """The airframe the run flies: ``nominal`` (build_plant's, the controllers' model), or under
    ``plant_uncertainty.seed`` its perturbed copy (icelab.aircraft.uncertainty). Cached per draw, so one
    process flies one plant object per airframe (the trim and the fast engine's packing are cached on it)."""
    from icelab.aircraft.uncertainty import draw

    d = draw(cfg.plant_uncertainty)
    return nominal if d is None else _perturbed(nominal, d)


@functools.lru_cache(maxsize=8)
def _perturbed(nominal: Plant, d: Any) -> Plant:
    from icelab.aero.perturb import scaled_model
    from icelab.aircraft.uncertainty import perturbed_aircraft

    return Plant.build(perturbed_aircraft(nominal.ac, d), scaled_model(nominal.aero, d.increment, d.damping))


@functools.lru_cache(maxsize=32)
def _cached_trim(plant: Plant, V_fps: float, h_ft: float, gamma_deg: float) -> TrimPoint:
    return trim(plant, V_fps, h_ft, gamma_deg)


def trim_plant(plant: Plant, cfg: Config) -> TrimPoint:
    return _cached_trim(plant, float(cfg.trim.V_fps), float(cfg.trim.h_ft), float(cfg.trim.gamma_deg))


def trim_from_config(cfg: Any) -> TrimPoint:
    cfg = to_config(cfg)
    plant, _ = build_plant(cfg)
    return trim_plant(plant, cfg)


def initial_state(cfg: Config, tp: TrimPoint) -> np.ndarray:
    """The trimmed state, or the explicit initial condition with the trim deflections (initial.mode)."""
    if cfg.initial.mode == "trim":
        return tp.state()
    if cfg.initial.mode != "explicit":
        raise ValueError(f"initial.mode must be one of {INITIAL_MODES}, not {cfg.initial.mode!r}")
    i = cfg.initial
    pqr = np.array([i.p_dps, i.q_dps, i.r_dps]) * DEG
    return make_state(
        i.V_fps,
        i.alpha_deg * DEG,
        i.beta_deg * DEG,
        i.mu_deg * DEG,
        i.gamma_deg * DEG,
        i.chi_deg * DEG,
        pqr,
        i.h_ft,
        tp.delta,
    )
