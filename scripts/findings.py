"""Refresh the generated blocks of README.md and docs/interpretation.md from a study's data.

    .venv/bin/icelab paper --study            # writes reports/study/study.json
    .venv/bin/python scripts/findings.py      # copies it to docs/study/study.json and rewrites the blocks
    .venv/bin/python scripts/findings.py --critic /tmp/critic-runs/study.json   # and issue 10's table
    .venv/bin/python scripts/findings.py --stability /tmp/stability.json   # and the stability detector's runs

tests/test_findings.py then holds the docs to docs/study/study.json.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from icelab.study.findings import refresh

ROOT = Path(__file__).resolve().parents[1]
DOCS = (ROOT / "README.md", ROOT / "docs" / "interpretation.md")
KEPT = ROOT / "docs" / "study" / "study.json"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--study", type=Path, default=ROOT / "reports" / "study" / "study.json")
    ap.add_argument("--critic", type=Path, help="scripts/critic_study.py's JSON (else the kept copy's is reused)")
    ap.add_argument("--stability", type=Path, help="scripts/stability_runs.py's JSON (else the kept copy's is reused)")
    args = ap.parse_args()
    if not args.study.is_file():
        print(f"error: {args.study}: no study data; run `icelab paper --study` first", file=sys.stderr)
        return 2
    data = json.loads(args.study.read_text())
    if args.critic is not None:
        data["critic_study"] = json.loads(args.critic.read_text())
    elif KEPT.is_file() and "critic_study" in (kept := json.loads(KEPT.read_text())):
        data["critic_study"] = kept["critic_study"]
    if args.stability is not None:
        data["stability_runs"] = json.loads(args.stability.read_text())
    elif KEPT.is_file() and "stability_runs" in (kept := json.loads(KEPT.read_text())):
        data["stability_runs"] = kept["stability_runs"]
    KEPT.parent.mkdir(parents=True, exist_ok=True)
    KEPT.write_text(json.dumps(data, indent=1) + "\n")  # key order is part of the data (table order)
    for path in DOCS:
        text = path.read_text()
        new = refresh(text, data)
        if new != text:
            path.write_text(new)
            print(f"refreshed {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
