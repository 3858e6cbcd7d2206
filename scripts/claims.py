"""The claims check alone: fly the paper's runs in this process (no run store, no report) and print each claim
with its evidence. `icelab paper` does the same through the store and writes the report."""

from __future__ import annotations

import argparse
import json

from icelab.claims import as_dict, evaluate, format_claims, headline
from icelab.paper import paper_specs
from icelab.sim.loop import simulate

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides applied to every run, e.g. sim.duration_s=10")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    metrics = {key: simulate(spec.config).metrics for key, spec in paper_specs(args.overrides).items()}
    verdicts = evaluate(metrics)
    if args.json:
        print(json.dumps([as_dict(v) for v in verdicts], indent=1, default=str))
    else:
        print(format_claims(verdicts) + "\n\n" + headline(verdicts))
