"""Numbers in the docs come from the study, never from typing: generated blocks in Markdown files.

A block is ``<!-- generated:NAME -->`` ... ``<!-- /generated:NAME -->``; its body is ``render(NAME, data)`` of the
study's data (``study.json``). ``scripts/findings.py`` rewrites the blocks of README.md and
docs/interpretation.md from a fresh study and keeps a copy of its data in docs/study/study.json;
tests/test_findings.py fails when a block no longer matches that copy.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Any

from icelab.report import study as S
from icelab.report.tables import format_value
from icelab.schema import EFFECTORS

BLOCK = re.compile(r"(<!-- generated:([\w-]+) -->\n)(.*?)(<!-- /generated:\2 -->)", re.S)
PAPER_RUN_LABELS = {
    "sim1_adp": "sim1, ADP",
    "sim1_indipi": "sim1, INDIPI",
    "sim1_proportional": "sim1, proportional",
    "sim2_db5.6": "sim2, delta_bar 5.6",
    "sim2_db17.8": "sim2, delta_bar 17.8",
    "sim2_db56.4": "sim2, delta_bar 56.4",
}


def _table(header: list[str], rows: list[list[str]]) -> str:
    esc = [[str(c).replace("|", "\\|") for c in r] for r in rows]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in esc]) + "\n"


def headline(data: Mapping[str, Any]) -> str:
    seeds = data["seeds"]
    return (
        f"On the surrogate, with the pre-registered criteria on seed {seeds[0]}: {data['headline']}. "
        f"Over {len(seeds)} seeds and {len(data['readings'])} readings the paper leaves open, the study made "
        f"{data['n_runs']} runs.\n"
    )


def seeds(data: Mapping[str, Any]) -> str:
    rows = [[str(r["id"]), r["preregistered"], r["fraction"], r["margin"]] for r in S.seed_rows(data)]
    header = ["claim", f"pre-registered (seed {data['seeds'][0]})", "reproduced over seeds", "margin median [min, max]"]
    return _table(header, rows)


def matrix(data: Mapping[str, Any]) -> str:
    t = S.matrix_table(data)
    rows = [[f"{g['label']}: {r['label']}"] + [c["text"] for c in r["cells"]] for g in t["groups"] for r in g["rows"]]
    return _table(["reading: value (* default)"] + [f"claim {c}" for c in t["claims"]], rows)


def flips(data: Mapping[str, Any]) -> str:
    items = S.flip_rows(data)
    return "".join(f"- {f}\n" for f in items) if items else "- No reading moves a majority verdict.\n"


def frontier(data: Mapping[str, Any]) -> str:
    return "".join(f"- {s}\n" for s in S.frontier_verdict(data))


def frontier_table(data: Mapping[str, Any]) -> str:
    return _table(S.FRONTIER_HEADER, S.frontier_rows(data))


def paper_runs(data: Mapping[str, Any]) -> str:
    header = ["run", "status", "alpha RMS (deg)", "beta RMS", "mu RMS", "cost (deg^2 s)", "W settles (s)"]
    rows = []
    for key, m in data["runs"].items():
        if m is None:
            rows.append([PAPER_RUN_LABELS.get(key, key), "failed", "", "", "", "", ""])
            continue
        status = m["status"] + (f" at {format_value(m['t_fail_s'], 3)} s" if m.get("t_fail_s") is not None else "")
        rows.append(
            [
                PAPER_RUN_LABELS.get(key, key),
                status,
                *(format_value(m[f"rms_{a}_err_deg"], 3) for a in ("alpha", "beta", "mu")),
                format_value(m["effector_cost_integral"], 3),
                format_value(m.get("W_settle_time_s"), 3),
            ]
        )
    return _table(header, rows)


def _pct(v: float) -> str:
    return f"{100 * v:.0f} %"


def participation(data: Mapping[str, Any]) -> str:
    """Who does the work in sim1 (claim 3): effective number of effectors, the largest shares, time on a stop."""
    header = ["sim1 run", "effective number of effectors", "largest shares of delta^T R delta", "on a stop > 50 %"]
    rows = []
    for key in ("sim1_adp", "sim1_indipi"):
        m = data["runs"].get(key)
        if m is None:
            continue
        shares = sorted(((m[f"share_{e}"], e) for e in EFFECTORS), reverse=True)[:3]
        stops = [(m[f"frac_on_stop_{e}"], e) for e in EFFECTORS if m[f"frac_on_stop_{e}"] > 0.5]
        rows.append(
            [
                PAPER_RUN_LABELS[key],
                format_value(m["n_effectors_effective"], 2),
                ", ".join(f"{e} {_pct(v)}" for v, e in shares),
                ", ".join(f"{e} {100 * v:.1f} %" for v, e in stops) or "none",
            ]
        )
    return _table(header, rows)


def _run_cell(m: Mapping[str, Any] | None) -> str:
    if m is None:
        return "failed"
    if m["status"] != "completed":
        return f"{m['status']} at {format_value(m['t_fail_s'], 3)} s"
    conv = "converged" if m.get("W_converged") else "not converged"
    return f"alpha {format_value(m['rms_alpha_err_deg'], 2)} deg, {conv}"


def ablation_bias(data: Mapping[str, Any]) -> str:
    """The bias-neuron ablation on the first seed: tracking and convergence with and without Psi_8 = 1."""
    off, on = data["cells"]["bias_neuron=paper basis"], data["cells"]["bias_neuron=with bias neuron"]
    keys = ("sim1_adp", "sim2_db5.6", "sim2_db17.8", "sim2_db56.4")
    rows = [[PAPER_RUN_LABELS[k], _run_cell(off[k]), _run_cell(on[k])] for k in keys]
    return _table([f"run (seed {data['seeds'][0]})", "paper basis", "with a bias neuron"], rows)


def critic_table(data: Mapping[str, Any]) -> str:
    """Issue 10's evidence table (scripts/critic_study.py's runs, kept in the data as critic_study)."""
    from icelab.study.critic_table import table

    return table(data["critic_study"]) + "\n"


RENDER: dict[str, Callable[[Mapping[str, Any]], str]] = {
    "headline": headline,
    "seeds": seeds,
    "matrix": matrix,
    "flips": flips,
    "frontier": frontier,
    "frontier-table": frontier_table,
    "paper-runs": paper_runs,
    "participation": participation,
    "ablation-bias": ablation_bias,
    "critic-table": critic_table,
}


def render(name: str, data: Mapping[str, Any]) -> str:
    try:
        return RENDER[name](data)
    except KeyError:
        raise ValueError(f"unknown generated block {name!r}; known: {', '.join(RENDER)}") from None


def refresh(text: str, data: Mapping[str, Any]) -> str:
    """The text with every generated block's body rendered anew."""
    return BLOCK.sub(lambda m: m.group(1) + render(m.group(2), data) + m.group(4), text)


def stale(text: str, data: Mapping[str, Any]) -> list[str]:
    """Names of the blocks whose body differs from what the data renders."""
    return [m.group(2) for m in BLOCK.finditer(text) if m.group(3) != render(m.group(2), data)]
