"""An imported aircraft's effectors as its JSBSim definition limits them (issue 29 item 2), and the alpha and beta
its aero tables cover.

For an effector property P (say fcs/elevator-pos-rad) of <flight_control> (or <system>):
- position limits: the <range> of the <aerosurface_scale> whose <output> (or name) is P, else the <clipto> of
  the component that writes P;
- rate limit: the first <kinematic> upstream of P (following <input> through the components), its slowest
  <traverse> segment (position change / <time>) scaled by the aerosurface_scale's range over its domain; with
  none upstream, the one <kinematic> of P's <channel> (the F-16's aileron: docs/interpretation.md, "F-16").
Anything else is refused with a one-line reason naming the element.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from icelab.aircraft.jsbsim.errors import Context, JSBSimFormatError

FCS_SECTIONS = ("flight_control", "system")


@dataclass(frozen=True)
class Effector:
    """One commanded surface: its short name (the recorded columns), property, limits (deg, deg/s), and where
    the rate limit was read (``upstream`` or ``channel``)."""

    name: str
    prop: str
    min_deg: float
    max_deg: float
    rate_dps: float
    rate_source: str


def short_name(prop: str) -> str:
    """fcs/elevator-pos-rad -> elevator (the name in delta_<name>_deg)."""
    base = prop.split("/")[-1]
    for tail in ("-pos-rad", "-pos-deg", "-pos-norm", "-rad"):
        if base.endswith(tail):
            base = base[: -len(tail)]
            break
    return base.replace("-", "_")


class _Components:
    """Every named component of the FCS sections, by name and by output property, with its channel."""

    def __init__(self, root: ET.Element, ctx: Context):
        self.by_name: dict[str, ET.Element] = {}
        self.by_output: dict[str, ET.Element] = {}
        self.channel: dict[int, ET.Element] = {}
        sections = [s for tag in FCS_SECTIONS for s in root.findall(tag) if not s.get("file")]
        if not sections:  # systems kept in their own files are not read: an effector written there is refused
            raise ctx.error("flight_control", "missing (the effector limits are read from it)")
        for sec in sections:
            for ch in sec.findall("channel"):
                for comp in ch:
                    name = comp.get("name")
                    if not name:
                        continue
                    self.by_name[name] = comp
                    self.channel[id(comp)] = ch
                    out = comp.find("output")
                    if out is not None and out.text:
                        self.by_output[out.text.strip()] = comp  # the last writer wins, as in JSBSim's order

    def writer(self, prop: str) -> ET.Element | None:
        return self.by_output.get(prop) or self.by_name.get(prop)


def _minmax(el: ET.Element | None, ctx: Context, where: str) -> tuple[float, float] | None:
    if el is None:
        return None
    try:
        return float(el.findtext("min")), float(el.findtext("max"))
    except (TypeError, ValueError):
        raise ctx.error(where, "needs numeric <min> and <max>") from None


def _kinematic_rate(comp: ET.Element, ctx: Context) -> float:
    """Slowest traverse segment, output units per s."""
    where = f"kinematic[@name='{comp.get('name')}']/traverse"
    settings = comp.findall("traverse/setting")
    try:
        pos = [float(s.findtext("position")) for s in settings]
        time = [float(s.findtext("time")) for s in settings]
    except (TypeError, ValueError):
        raise ctx.error(where, "needs numeric <position> and <time> in every <setting>") from None
    rates = [abs(pos[i] - pos[i - 1]) / time[i] for i in range(1, len(pos)) if time[i] > 0]
    if not rates:
        raise ctx.error(where, "no segment with a positive <time>: no rate limit")
    return min(rates)


def _upstream_kinematic(comp: ET.Element, comps: _Components, depth: int = 12) -> ET.Element | None:
    seen: set[int] = set()
    todo = [comp]
    while todo and depth > 0:
        depth -= 1
        nxt = []
        for c in todo:
            if id(c) in seen:
                continue
            seen.add(id(c))
            if c.tag == "kinematic":
                return c
            for i in c.findall("input"):
                up = comps.writer((i.text or "").strip().lstrip("-"))
                if up is not None:
                    nxt.append(up)
        todo = nxt
    return None


def _channel_kinematic(comp: ET.Element, comps: _Components) -> ET.Element | None:
    ch = comps.channel.get(id(comp))
    kin = [] if ch is None else ch.findall("kinematic")
    return kin[0] if len(kin) == 1 else None


def _effector(prop: str, comps: _Components, ctx: Context) -> Effector:
    comp = comps.writer(prop)
    if comp is None:
        raise ctx.error("flight_control", f"no component writes {prop}")
    where = f"{comp.tag}[@name='{comp.get('name')}']"
    scale = 1.0  # output units per unit of the kinematic's position
    if comp.tag == "aerosurface_scale":
        lim = _minmax(comp.find("range"), ctx, f"{where}/range")
        dom = _minmax(comp.find("domain"), ctx, f"{where}/domain") or (-1.0, 1.0)
        scale = (lim[1] - lim[0]) / (dom[1] - dom[0]) if lim else 1.0
    else:
        lim = _minmax(comp.find("clipto"), ctx, f"{where}/clipto")
    if lim is None:
        raise ctx.error(where, f"no <range> or <clipto>: no position limits for {prop}")
    kin, source = _upstream_kinematic(comp, comps), "upstream"
    if kin is None:
        kin, source = _channel_kinematic(comp, comps), "channel"
    if kin is None:
        raise ctx.error(where, f"no <kinematic> upstream or in its channel: no rate limit for {prop}")
    unit = 1.0 if prop.endswith("-deg") else 180.0 / np.pi  # a -rad or -norm surface position is read in rad
    rate = _kinematic_rate(kin, ctx) * scale
    return Effector(short_name(prop), prop, lim[0] * unit, lim[1] * unit, rate * unit, source)


def read_effectors(path: Path, props: tuple[str, ...]) -> tuple[Effector, ...]:
    """The effectors ``props`` (fcs/... properties the aero reads) with limits from the definition at path."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise JSBSimFormatError(f"jsbsim {Path(path).name}: not well-formed XML ({e})") from None
    ctx = Context(Path(path).name)
    comps = _Components(root, ctx)
    return tuple(_effector(p, comps, ctx) for p in props)


def _breakpoints(table: ET.Element, var: str) -> list[np.ndarray]:
    """The breakpoints of ``var`` in each <tableData> of a table that reads it (row or column), else []."""
    looks = [(v.get("lookup", "row"), (v.text or "").strip()) for v in table.findall("independentVar")]
    if var not in [n for _, n in looks]:
        return []
    lookup = next(k for k, n in looks if n == var)
    two_d = any(k == "column" for k, _ in looks)
    out = []
    for data in table.findall("tableData"):
        lines = [ln.split() for ln in (data.text or "").strip().splitlines() if ln.strip()]
        if lookup == "column":
            out.append(np.array(lines[0], dtype=float))
        else:
            out.append(np.array([ln[0] for ln in lines[1 if two_d else 0 :]], dtype=float))
    return out


def table_range_deg(path: Path, var: str) -> tuple[float, float]:
    """(lo, hi) deg of ``var`` (aero/alpha-rad, aero/beta-rad) that every aero table reading it covers."""
    aero = ET.parse(path).getroot().find("aerodynamics")
    bps = [] if aero is None else [b for t in aero.iter("table") for b in _breakpoints(t, var)]
    if not bps:
        raise JSBSimFormatError(f"jsbsim {Path(path).name}: no aero table reads {var}")
    lo, hi = max(b.min() for b in bps), min(b.max() for b in bps)
    return float(np.degrees(lo)), float(np.degrees(hi))


@functools.lru_cache(maxsize=8)
def commanded_effectors(name: str, effectors: tuple[str, ...]) -> tuple[Effector, ...]:
    """The effectors ``effectors`` of the JSBSim aircraft ``name`` (aircraft.jsbsim, aircraft.effectors), checked
    against the properties its aero reads; a bad name raises a one-line ValueError."""
    from icelab.aircraft.jsbsim.load import aircraft_path, load_aircraft

    reads = load_aircraft(name).effector_inputs
    if not effectors:
        raise ValueError(f"aircraft.effectors: name the fcs/ properties to command, among {', '.join(reads)}")
    unknown = [e for e in effectors if e not in reads]
    if unknown:
        raise ValueError(f"aircraft.effectors: {', '.join(unknown)} not read by {name}'s aero ({', '.join(reads)})")
    return read_effectors(aircraft_path(name), effectors)


# What a run on an imported aircraft does not fly (their laws index the ICE's effectors): key -> the value it needs.
ICE_ONLY = {"faults.kind": "none", "sensors.kind": "ideal", "plant_uncertainty.seed": None}


# The ICE's fields of AircraftConfig: with aircraft.jsbsim the definition gives them, so a changed one is refused.
FROM_DEFINITION = ("weight_lbf", "Ixx_slugft2", "Iyy_slugft2", "Izz_slugft2", "Ixz_slugft2", "span_ft", "mac_ft",
                   "S_ft2", "actuator_le_gain", "actuator_fast_gain", "aero_db")  # fmt: skip


def check_imported(plain: dict) -> None:
    """A composed config's imported aircraft (aircraft.jsbsim): its effectors, and no ICE-only option."""
    from icelab.config import AircraftConfig

    a = plain["aircraft"]
    if not a.get("jsbsim"):
        return
    ice = AircraftConfig()
    changed = [k for k in FROM_DEFINITION if a[k] != getattr(ice, k)]
    if changed:
        raise ValueError(f"aircraft.{changed[0]} is read from the JSBSim definition with aircraft.jsbsim, not set")
    for key, needs in ICE_ONLY.items():
        group, leaf = key.split(".")
        if plain[group][leaf] != needs:
            raise ValueError(f"{key}={plain[group][leaf]!r} is not flown on aircraft.jsbsim (needs {needs!r})")
    commanded_effectors(str(plain["aircraft"]["jsbsim"]), tuple(str(e) for e in plain["aircraft"]["effectors"]))
