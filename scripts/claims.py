"""The claims check alone: fly the paper's runs in this process (no run store, no report) and print each claim
with its evidence. `icelab paper` does the same through the store and writes the report."""

from __future__ import annotations

import argparse
import json

from icelab.claims import check_claims, format_claims
from icelab.paper import paper_specs
from icelab.sim.loop import simulate

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides applied to every run, e.g. sim.duration_s=10")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    metrics = {key: simulate(spec.config).metrics for key, spec in paper_specs(args.overrides).items()}
    claims = check_claims(metrics)
    print(json.dumps(claims, indent=1, default=str) if args.json else format_claims(claims))
