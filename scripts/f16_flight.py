"""`icelab run sim1 aircraft=f16` written out (issue 29 item 2): the F-16's effectors as its JSBSim definition
limits them, icelab's trim, and sim1 flown by each controller on the reference engine; the numbers are kept in
docs/jsbsim/f16_flight.json and rendered into docs/interpretation.md's block `script:f16_flight`.

    .venv/bin/python scripts/f16_flight.py                 # sim1's 50 s, three runs: ~1 min each on an idle core
    .venv/bin/python scripts/f16_flight.py --duration 10   # shorter runs (the block says which)
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from icelab.aircraft.atmosphere import speed_of_sound_fps  # noqa: E402
from icelab.composition.compose import compose_config  # noqa: E402
from icelab.config import TrimConfig  # noqa: E402
from icelab.sim.loop import fly, setup_run  # noqa: E402

DOC = ROOT / "docs" / "interpretation.md"
KEPT = ROOT / "docs" / "jsbsim" / "f16_flight.json"
BLOCK = re.compile(r"(<!-- script:(f16_flight) -->\n)(.*?)(<!-- /script:\2 -->)", re.S)
CONTROLLERS = ("adp", "indipi", "proportional")
ICE_V_FPS = TrimConfig().V_fps  # the ICE's trim speed, for its Mach number on the F-16's trim altitude
METRICS = ("rms_alpha_err_deg", "rms_mu_err_deg", "max_mu_err_deg", "rms_beta_err_deg", "effector_cost_integral")


def run_all(duration_s: float) -> dict:
    out: dict = {"duration_s": duration_s, "runs": {}}
    for name in CONTROLLERS:
        cfg = compose_config("sim1", ["aircraft=f16", f"controller={name}", f"sim.duration_s={duration_s}"])
        s = setup_run(cfg)
        t0 = time.perf_counter()
        r = fly(s)
        seconds = time.perf_counter() - t0
        if "trim" not in out:
            act, tp = s.plant.act, s.tp
            eff = s.plant.aero.effectors
            out["effectors"] = [
                {"name": e.name, "property": e.prop, "lo_deg": float(act.lo[i]), "hi_deg": float(act.hi[i]),
                 "rate_dps": float(act.rate[i]), "rate_from": e.rate_source}
                for i, e in enumerate(eff)
            ]  # fmt: skip
            out["actuator_poles_per_s"] = [float(act.a[0]), float(act.b[0])]
            out["trim"] = {"V_fps": tp.V_fps, "h_ft": tp.h_ft, "alpha_deg": tp.alpha_deg, "thrust_lbf": tp.thrust_lbf,
                           "delta_deg": tp.delta_deg, "residual": tp.residual_norm}  # fmt: skip
            out["alpha_range_deg"] = list(s.plant.aero.alpha_range_deg)
            a_fps = speed_of_sound_fps(tp.h_ft)
            out["mach"] = {"trim": tp.V_fps / a_fps, "ice_trim_V": ICE_V_FPS / a_fps}
        m = r.metrics
        row = {
            "status": r.status,
            "engine_used": m["engine_used"],
            "fly_s": seconds,
            "ms_per_step": 1e3 * seconds / s.n,
        }
        row.update({k: float(m[k]) for k in METRICS})
        trim = out["trim"]["delta_deg"]
        row["peak_dev_deg"] = {n: float(np.max(np.abs(r.data[f"delta_{n}_deg"] - trim[n]))) for n in trim}
        out["runs"][name] = row
    return out


def render(d: dict) -> str:
    tp = d["trim"]
    lines = ["| effector | property | limits, deg | rate limit, deg/s | rate read from |", "|---|---|---|---|---|"]
    for e in d["effectors"]:
        lines.append(f"| {e['name']} | `{e['property']}` | {e['lo_deg']:+.2f} .. {e['hi_deg']:+.2f} | "
                     f"{e['rate_dps']:.1f} | {e['rate_from']} kinematic |")  # fmt: skip
    defl = ", ".join(f"{k} {v:+.3f} deg" for k, v in tp["delta_deg"].items())
    lines += [
        "",
        f"Trim at {tp['h_ft']:.0f} ft, {tp['V_fps']:.0f} ft/s (Mach {d['mach']['trim']:.2f}; the ICE's "
        f"{ICE_V_FPS:.0f} ft/s would be Mach {d['mach']['ice_trim_V']:.2f}): alpha {tp['alpha_deg']:.3f} deg, {defl}, "
        f"thrust {tp['thrust_lbf']:.1f} lbf, residual {tp['residual']:.1e}. Actuators: poles "
        f"{d['actuator_poles_per_s'][0]:g} and {d['actuator_poles_per_s'][1]:g} 1/s with the rate limits above; "
        f"alpha envelope {d['alpha_range_deg'][0]:.1f} .. {d['alpha_range_deg'][1]:.1f} deg (the tables).",
        "",
    ]
    names = [e["name"] for e in d["effectors"]]
    head = "| controller | status | engine | rms alpha err, deg | rms mu err, deg | max mu err, deg | rms beta err, deg"
    head += " |"
    lines.append(head + "".join(f" peak {n} - trim, deg |" for n in names) + " ms per step |")
    lines.append("|---" * (8 + len(names)) + "|")
    for name, r in d["runs"].items():
        peaks = " | ".join(f"{r['peak_dev_deg'][n]:.3f}" for n in names)
        lines.append(f"| {name} | {r['status']} | {r['engine_used']} | {r['rms_alpha_err_deg']:.4f} | "
                     f"{r['rms_mu_err_deg']:.3f} | {r['max_mu_err_deg']:.3f} | {r['rms_beta_err_deg']:.4f} | {peaks} | "
                     f"{r['ms_per_step']:.1f} |")  # fmt: skip
    lines += ["", f"`icelab run sim1 aircraft=f16 controller=...`, {d['duration_s']:g} s (ms per step: this machine, "
              "under whatever load it had)."]  # fmt: skip
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=50.0, help="sim.duration_s of each run (default sim1's 50)")
    a = ap.parse_args(argv)
    kept = run_all(a.duration)
    KEPT.parent.mkdir(parents=True, exist_ok=True)
    KEPT.write_text(json.dumps(kept, indent=1) + "\n")
    DOC.write_text(BLOCK.sub(lambda m: m.group(1) + render(kept) + m.group(4), DOC.read_text()))
    print(render(kept))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
