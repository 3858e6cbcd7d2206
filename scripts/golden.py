"""Regenerate tests/golden/paper_runs.json: the paper's six runs (50 s, fast engine) flown in this process, their
key metrics and the claims' verdicts (icelab.golden). Run it when a change of the results is intended:

    .venv/bin/python scripts/golden.py

It prints what moved against the previous file, then overwrites it.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from icelab.golden import drift, format_drift, record

GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "golden" / "paper_runs.json"

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=GOLDEN, help=f"golden file (default {GOLDEN})")
    args = ap.parse_args()
    now = record()
    if args.out.exists():
        rows = drift(json.loads(args.out.read_text()), now)
        print(format_drift(rows).rsplit("\n", 1)[0] if rows else "no drift against the previous golden file")
    tmp = args.out.with_suffix(".tmp")
    tmp.parent.mkdir(parents=True, exist_ok=True)
    tmp.write_text(json.dumps(now, indent=1) + "\n")
    tmp.replace(args.out)
    print(f"wrote {args.out}")
