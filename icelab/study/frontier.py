"""The tracking-vs-effort frontier (claims 1 and 2): INDIPI over its rate gain and allocator, the ADP and
proportional control over lambda, all on sim1. Pure functions of run metrics.

Tracking is the RMS attitude error per axis and combined (the root mean square of the three axes' RMS, deg);
effort is the integral of delta^T R delta from the ADP's cost origin (the `effector_cost_integral` of claim 2).
"At equal tracking" compares a point with a baseline curve interpolated linearly in log(RMS)-log(cost) between
the baseline's points; outside the curve's tracking range there is no comparison (never an extrapolation).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

GAINS_PER_S = (2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)  # INDIPI K_rate and the ADP's / proportional's lambda
ALLOCATORS = ("pinv", "wls", "rpi")
AXES = ("alpha", "beta", "mu")


def families() -> dict[str, tuple[str, ...]]:
    """family -> the sim1 overrides common to its points (the gain is added per point)."""
    out = {f"indipi-{a}": ("controller=indipi", f"controller.indipi.allocator={a}") for a in ALLOCATORS}
    out["adp"] = ()
    out["proportional"] = ("controller=proportional",)
    return out


def point_overrides(family: str, gain: float) -> tuple[str, ...]:
    base = families()[family]
    if family.startswith("indipi"):
        return (*base, f"controller.indipi.K_rate_per_s=[{gain:g},{gain:g},{gain:g}]")
    return (*base, f"controller.adp.lam_per_s={gain:g}")


@dataclass(frozen=True)
class Point:
    family: str
    gain_per_s: float
    seed: int
    status: str
    rms_deg: dict[str, float]  # per axis and "combined"
    cost: float  # integral of delta^T R delta, deg^2 s

    @property
    def ok(self) -> bool:
        return self.status == "completed" and math.isfinite(self.cost) and self.cost > 0


def point(family: str, gain: float, seed: int, m: Mapping[str, Any] | None) -> Point:
    if not m:
        return Point(family, gain, seed, "missing", {}, float("nan"))
    rms = {a: float(m[f"rms_{a}_err_deg"]) for a in AXES}
    rms["combined"] = math.sqrt(sum(v * v for v in rms.values()) / len(AXES))
    return Point(family, gain, seed, str(m.get("status")), rms, float(m["effector_cost_integral"]))


def mean_points(points: Sequence[Point]) -> list[Point]:
    """One point per (family, gain): the mean over seeds of the completed runs (seed -1 marks a mean)."""
    groups: dict[tuple[str, float], list[Point]] = {}
    for p in points:
        groups.setdefault((p.family, p.gain_per_s), []).append(p)
    out = []
    for (fam, gain), ps in sorted(groups.items()):
        good = [p for p in ps if p.ok]
        if len(good) < len(ps):
            out.append(Point(fam, gain, -1, f"{len(ps) - len(good)} of {len(ps)} not completed", {}, float("nan")))
            continue
        rms = {k: sum(p.rms_deg[k] for p in good) / len(good) for k in good[0].rms_deg}
        out.append(Point(fam, gain, -1, "completed", rms, sum(p.cost for p in good) / len(good)))
    return out


def cost_at(curve: Sequence[Point], rms: float, axis: str = "combined") -> float | None:
    """The baseline curve's cost at this tracking RMS (log-log interpolation), None outside its range."""
    pts = sorted((p.rms_deg[axis], p.cost) for p in curve if p.ok)
    if len(pts) < 2 or not (pts[0][0] <= rms <= pts[-1][0]):
        return None
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= rms <= x1:
            if x1 == x0:
                return min(y0, y1)
            f = (math.log(rms) - math.log(x0)) / (math.log(x1) - math.log(x0))
            return math.exp(math.log(y0) + f * (math.log(y1) - math.log(y0)))
    return None


@dataclass(frozen=True)
class Comparison:
    gain_per_s: float
    rms_deg: float
    cost: float
    baseline_cost: float | None  # the baseline's cost at the same combined RMS
    ratio: float | None  # cost / baseline_cost


def compare(points: Sequence[Point], family: str, baseline: str) -> list[Comparison]:
    """Each point of `family` against `baseline`'s curve at equal combined tracking."""
    curve = [p for p in points if p.family == baseline]
    out = []
    for p in sorted((p for p in points if p.family == family and p.ok), key=lambda p: p.gain_per_s):
        ref = cost_at(curve, p.rms_deg["combined"])
        out.append(Comparison(p.gain_per_s, p.rms_deg["combined"], p.cost, ref, None if ref is None else p.cost / ref))
    return out


def learned_share(points: Sequence[Point]) -> list[dict[str, Any]]:
    """ADP against proportional control (the same law with frozen W0) at the same lambda."""
    prop = {p.gain_per_s: p for p in points if p.family == "proportional" and p.ok}
    out = []
    for a in sorted((p for p in points if p.family == "adp" and p.ok), key=lambda p: p.gain_per_s):
        q = prop.get(a.gain_per_s)
        if q is not None:
            out.append(
                {
                    "lam_per_s": a.gain_per_s,
                    "cost_ratio": a.cost / q.cost,
                    "rms_ratio": a.rms_deg["combined"] / q.rms_deg["combined"],
                }
            )
    return out


def verdict(points: Sequence[Point]) -> dict[str, Any]:
    """Is the ADP below each INDI curve, by how much, and how much of it is learned?"""
    out: dict[str, Any] = {}
    for fam in families():
        if not fam.startswith("indipi"):
            continue
        comps = [c for c in compare(points, "adp", fam) if c.ratio is not None]
        ratios = [c.ratio for c in comps]
        out[fam] = {
            "n_compared": len(comps),
            "n_adp_points": sum(1 for p in points if p.family == "adp" and p.ok),
            "below_everywhere": bool(ratios) and all(r < 1.0 for r in ratios),
            "above_everywhere": bool(ratios) and all(r > 1.0 for r in ratios),
            "ratio_min": min(ratios) if ratios else None,
            "ratio_max": max(ratios) if ratios else None,
        }
    shares = learned_share(points)
    out["learned"] = {
        "n": len(shares),
        "cost_ratio_min": min((s["cost_ratio"] for s in shares), default=None),
        "cost_ratio_max": max((s["cost_ratio"] for s in shares), default=None),
        "rms_ratio_min": min((s["rms_ratio"] for s in shares), default=None),
        "rms_ratio_max": max((s["rms_ratio"] for s in shares), default=None),
    }
    return out
