"""The critic's basin on an LQ plant shaped like the surrogate (issue 24): which starts reach the Riccati solution.

    .venv/bin/python scripts/critic_basin.py          # prints the block and rewrites it in docs/interpretation.md
    .venv/bin/python scripts/critic_basin.py --check  # exit 1 when the block differs from what this computes now

Plant, learner and excitation are tests/critic_lq.py's (as in tests/test_critic_lq_options.py). The block sits
between `<!-- script:critic_basin -->` and `<!-- /script:critic_basin -->`: a marker of its own, because
icelab.study.findings renders every `generated:` block from the study's data and rejects names it does not know.
tests/test_critic_basin.py holds the block to this script.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from critic_lq import (  # noqa: E402
    DT,
    PRINTED_W0,
    axis_probe,
    learn_steps,
    riccati_weights,
    surrogate_rate_plant,
    weight_error,
    with_bias,
)

from icelab.choices import K_SCALINGS  # noqa: E402
from icelab.control import critic as C  # noqa: E402
from icelab.control.adp import bandwidth_weights, gain_scale  # noqa: E402

DOC = ROOT / "docs" / "interpretation.md"
BLOCK = re.compile(r"(<!-- script:critic_basin -->\n)(.*?)(<!-- /script:critic_basin -->)", re.S)
K_PAPER, BANDWIDTH_RPS, T_S, T_BIAS_S = 500.0, 10.0, 15.0, 3.0
PROBES_RPS2 = ((10.0, 10.0, 3.0), (1.0, 1.0, 0.3))
NEAR = 1e-2  # "reached": every weight within 1 % on its own scale (critic_lq.weight_error)
X_LOST_RPS = 1e3  # "diverged": a body rate beyond this (the closed loop is unstable), or a weight not finite


def _fly(steps, W_star: np.ndarray, T: float) -> dict:
    """Run to T or divergence: when the weights first came within NEAR, the end error, the lowest W_i / W*_i."""
    out = {"reached_s": None, "diverged_s": None, "lowest": np.full(3, np.inf), "error": np.nan, "W": None}
    for s in steps:
        W = s.critic.W
        if not np.all(np.isfinite(W)) or np.abs(s.x).max() > X_LOST_RPS:
            out["diverged_s"] = s.t_s
            break
        out["lowest"] = np.minimum(out["lowest"], W[:3] / W_star[:3])
        out["error"], out["W"] = float(weight_error(W, W_star, 3).max()), W
        if out["reached_s"] is None and out["error"] < NEAR:
            out["reached_s"] = s.t_s
    return out


def _outcome(r: dict, T: float) -> str:
    if r["diverged_s"] is not None:
        return f"diverged at {r['diverged_s']:.2f} s"
    if r["reached_s"] is None:
        return f"not within 1 % by {T:g} s (error {r['error']:.2g})"
    return f"within 1 % at {r['reached_s']:.2f} s; error {r['error']:.1g} at {T:g} s"


def _ratios(v) -> str:
    return ", ".join(f"{x:.3g}" for x in v)


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows]) + "\n"


def _start_rows(pl, W_star: np.ndarray, W0: np.ndarray) -> list[list[str]]:
    basis = C.quadratic_basis(3)
    rows = []
    for probe in PROBES_RPS2:
        for mode in K_SCALINGS:
            K = K_PAPER * gain_scale(mode, W0, np.append(PRINTED_W0, np.zeros(3)), basis.exponents)
            args = (pl.A, pl.B, pl.Qz, pl.R, pl.v_per_s, W0, K, pl.k_per_s, T_S, np.zeros(3), axis_probe(probe))
            r = _fly(learn_steps(*args), W_star, T_S)
            rows.append([_ratios(probe), mode, _ratios(K[:3]), _outcome(r, T_S), _ratios(r["lowest"][:2])])
    return rows


def _bias_rows(pl, W_star: np.ndarray) -> list[list[str]]:
    rows, basis, m = [], with_bias(C.quadratic_basis(3)), pl.B.shape[1]
    for delta_bar in (2.0, 5.6):
        db = np.full(m, delta_bar)
        c_over_v = float(db @ pl.R @ db) / pl.v_per_s
        for start_q, start_b in ((1.1, 1.1), (1.1, 1.0)):
            W0 = np.append(start_q * W_star, start_b * c_over_v)
            args = (pl.A, pl.B, pl.Qz, pl.R, pl.v_per_s, W0, K_PAPER, pl.k_per_s, T_BIAS_S, np.zeros(3))
            r = _fly(learn_steps(*args, axis_probe(PROBES_RPS2[0]), basis=basis, delta_bar=db), W_star, T_BIAS_S)
            bias = "-" if r["diverged_s"] is not None else f"{r['W'][-1] / c_over_v:.6f}"
            row = [f"{delta_bar:g}", f"{c_over_v:.4g}", f"{start_q:g}, {start_b:g}", _outcome(r, T_BIAS_S), bias]
            rows.append(row)
    return rows


def render() -> str:
    pl = surrogate_rate_plant()
    W_star = riccati_weights(pl.A, pl.B, pl.Qz, pl.R, pl.v_per_s)
    W_anti = -riccati_weights(-pl.A + pl.v_per_s * np.eye(3), pl.B, pl.Qz, pl.R, pl.v_per_s)  # the other root
    W0 = np.append(bandwidth_weights(BANDWIDTH_RPS, pl.B, np.diag(pl.R)), np.zeros(3))
    head = ["probe on p, q, r (rad/s^2)", "K_scaling", "K_eff on W1, W2, W3", "outcome", "lowest W/W* (roll, pitch)"]
    bias_head = ["delta_bar (deg)", "c/v", "start (W, W_bias)", "outcome", f"W_bias / (c/v) at {T_BIAS_S:g} s"]
    return (
        f"Riccati W* (W1, W2, W3) = {_ratios(W_star[:3])}; the bandwidth rule ({BANDWIDTH_RPS:g} rad/s) starts at "
        f"W0 / W* = {_ratios(W0[:3] / W_star[:3])}; the anti-stabilising solution of the same Riccati equation "
        f"has W / W* = {_ratios(W_anti[:3] / W_star[:3])}. From the bandwidth-rule W0, step {DT:g} s, "
        f"{T_S:g} s:\n\n"
        + _table(head, _start_rows(pl, W_star, W0))
        + f"\nWith a bias neuron and delta_bar on every effector (c = delta_bar^T R delta_bar, v = {pl.v_per_s:g}, "
        f"K = {K_PAPER:g}, probe {_ratios(PROBES_RPS2[0])}), from near the solution:\n\n"
        + _table(bias_head, _bias_rows(pl, W_star))
    )


def refresh(text: str, body: str) -> str:
    if not BLOCK.search(text):
        raise ValueError(f"{DOC.name} has no <!-- script:critic_basin --> block")
    return BLOCK.sub(lambda m: m.group(1) + body + m.group(3), text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="exit 1 when the block is stale; write nothing")
    a = ap.parse_args(argv)
    text, body = DOC.read_text(), render()
    try:
        new = refresh(text, body)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(body, end="")
    if a.check:
        return 0 if new == text else 1
    if new != text:
        DOC.write_text(new)
        print(f"refreshed {DOC}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
