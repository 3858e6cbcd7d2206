"""Run the paper's six experiments and print the claims check (no run store; see `icelab paper`)."""

from __future__ import annotations

import argparse
import json

from icelab.claims import check_claims, format_claims
from icelab.config import Config
from icelab.sim.loop import simulate


def paper_configs(duration_s: float = 50.0) -> dict[str, Config]:
    out = {}
    for ctrl in ("adp", "indipi", "proportional"):
        c = Config(experiment="sim1")
        c.controller.name = ctrl
        c.controller.adp.delta_bar = 5.6
        c.sim.duration_s = duration_s
        out[f"sim1_{ctrl}"] = c
    for db in (5.6, 17.8, 56.4):
        c = Config(experiment="sim2")
        c.controller.adp.delta_bar = db
        c.disturbance.kind = "sinusoidal"
        c.sim.duration_s = duration_s
        out[f"sim2_db{db:g}"] = c
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=50.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    metrics = {name: simulate(cfg).metrics for name, cfg in paper_configs(args.duration).items()}
    claims = check_claims(metrics)
    print(json.dumps(claims, indent=1, default=str) if args.json else format_claims(claims))
