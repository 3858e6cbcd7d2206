"""The stability detector's evidence: fly icelab.study.stability_table.CASES (seed 0) and keep their stability
metrics and peak windowed amplitude in a JSON file (about 3 minutes: the sensor runs are slower).

    .venv/bin/python scripts/stability_runs.py --json /tmp/stability.json
    .venv/bin/python scripts/findings.py --study docs/study/study.json --stability /tmp/stability.json

The second line keeps them in docs/study/study.json (stability_runs) and rewrites the blocks of
docs/interpretation.md ("Stability and limit cycles").
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from icelab.study.stability_table import CASES, FIELDS, table


def run_all() -> dict:
    import icelab
    from icelab.sim.stability import peak_amplitude_dps

    out = {}
    for label, experiment, overrides in CASES:
        r = icelab.simulate(experiment, list(overrides))
        m = dict(r.metrics)
        m["peak_amp_dps"] = peak_amplitude_dps(r.data, float(r.config["sim"]["dt_s"]))
        out[label] = {k: m.get(k) for k in FIELDS}
        print(f"{label}: {m['stability']}, onset {m['stability_onset_s']}", file=sys.stderr, flush=True)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", type=Path, required=True, help="where the results go")
    args = ap.parse_args()
    runs = run_all()
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(runs, indent=1) + "\n")
    print(table(runs), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
