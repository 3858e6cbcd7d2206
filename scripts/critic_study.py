"""Issue 10's evidence: sim1 and sim2 (50 s, fast engine) for every controller.adp.regressor_input and K_scaling.

    .venv/bin/python scripts/critic_study.py --json /tmp/critic-runs/study.json   # runs (~20 runs), then the table
    .venv/bin/python scripts/critic_study.py --json /tmp/critic-runs/study.json --no-run   # table from the file

Prints the markdown table quoted in docs/interpretation.md ("The critic on the trajectory that happens").
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

CASES = [
    ("sim1", ri, ks, []) for ri in ("policy", "applied", "position") for ks in ("roll", "per_weight", "none")
] + [
    ("sim2", ri, ks, []) for ri in ("policy", "applied", "position") for ks in ("roll", "per_weight", "none")
] + [
    ("sim2", ri, "roll", ["delta_bar=5.6"]) for ri in ("policy", "applied", "position")
] + [
    ("sim2", ri, "roll", ["controller.adp.bias_neuron=true"]) for ri in ("policy", "applied")
]  # fmt: skip


def key(exp: str, ri: str, ks: str, extra: list[str]) -> str:
    return "|".join([exp, ri, ks, *extra])


def run_all(path: Path) -> dict:
    import numpy as np

    from icelab.cli.compose import compose_config, to_plain
    from icelab.sim.loop import simulate

    out = json.loads(path.read_text()) if path.exists() else {}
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


def _f(v, fmt=".3g") -> str:
    return "-" if v is None else format(float(v), fmt)


def table(res: dict) -> str:
    head = (
        "| run | regressor_input | K_scaling | status | alpha / mu RMS (deg) | effector cost (deg^2 s) | W1: first -> "
        "final | W3 final | settles (s) | e_dot model error RMS p / r (rad/s^2) | measured e_dot RMS p | "
        "corr(err, e) p / r | W1 change from the model-error Y |"
    )
    lines = [head, "|" + "---|" * 13]
    for exp, ri, ks, extra in CASES:
        m = res.get(key(exp, ri, ks, extra))
        if m is None:
            continue
        name = exp + ("" if not extra else " " + " ".join(e.split(".")[-1] for e in extra))
        if exp == "sim2" and "delta_bar=5.6" not in extra:
            name += " (delta_bar 17.8)"
        status = m["status"] if m["status"] == "completed" else f"diverged {m['t_fail_s']:.2f} s"
        sp = m.get("W_dot_split") or {}
        me = sum(v[0] or 0.0 for v in sp.get("model_error", {}).values()) if sp else None
        settle = m["W_settle_time_s"] if m["status"] == "completed" else None
        lines.append(
            f"| {name} | {ri} | {ks} | {status} | {_f(m['rms_alpha_err_deg'])} / {_f(m['rms_mu_err_deg'])} | "
            f"{_f(m['effector_cost_integral'])} | {_f(m['W_first'][0])} -> {_f(m['W_final'][0])} | "
            f"{_f(m['W_final'][2], '.4g')} | {_f(settle)} | {_f(m['edot_model_err_rms_p_rps2'])} / "
            f"{_f(m['edot_model_err_rms_r_rps2'])} | {_f(m['edot_rms_p_rps2'])} | "
            f"{_f(m['edot_model_err_corr_e_p'], '.2f')} / {_f(m['edot_model_err_corr_e_r'], '.2f')} | "
            f"{_f(me)} of {_f(sp.get('W_change', [None])[0])} |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, default=Path("critic_study.json"))
    ap.add_argument("--no-run", action="store_true", help="only print the table of an existing file")
    args = ap.parse_args()
    res = json.loads(args.json.read_text()) if args.no_run else run_all(args.json)
    print(table(res))


if __name__ == "__main__":
    main()
