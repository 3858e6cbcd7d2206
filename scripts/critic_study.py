"""Issue 10's evidence: sim1 and sim2 (50 s, fast engine) for every controller.adp.regressor_input and K_scaling.

    .venv/bin/python scripts/critic_study.py --json /tmp/critic-runs/study.json   # runs (~20 runs), then the table
    .venv/bin/python scripts/critic_study.py --json /tmp/critic-runs/study.json --no-run   # table from the file

Prints the markdown table of docs/interpretation.md ("The critic on the trajectory that happens"); scripts/findings.py
--critic FILE keeps it in docs/study/study.json and writes it into that section's generated block.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from icelab.study.critic_table import CASES, key, table

FINGERPRINT = "_code_fingerprint"  # the code the kept results came from


def run_all(path: Path) -> dict:
    import numpy as np

    from icelab.composition.compose import compose_config, to_plain
    from icelab.fingerprint import code_fingerprint
    from icelab.sim.loop import simulate

    out = json.loads(path.read_text()) if path.exists() else {}
    if out.get(FINGERPRINT) != code_fingerprint():  # results of other code: fly everything again
        out = {FINGERPRINT: code_fingerprint()}
    for exp, ri, ks, extra in CASES:
        k = key(exp, ri, ks, extra)
        if k in out:
            continue
        ov = [f"controller.adp.regressor_input={ri}", f"controller.adp.K_scaling={ks}", *extra]
        r = simulate(to_plain(compose_config(exp, ov)))
        m = dict(r.metrics)
        m["W_first"] = [float(r[f"W{i}"][0]) for i in range(1, 8)]
        m["W1_max"] = float(np.max(r["W1"]))
        out[k] = m
        path.write_text(json.dumps(out, default=str))
        print(k, r.status, flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, default=Path("critic_study.json"))
    ap.add_argument("--no-run", action="store_true", help="only print the table of an existing file")
    args = ap.parse_args()
    res = json.loads(args.json.read_text()) if args.no_run else run_all(args.json)
    print(table({k: v for k, v in res.items() if k != FINGERPRINT}))


if __name__ == "__main__":
    main()
