"""Which package of icelab may import which, stated once as allowed edges: a module imports only from its own
package, the data layer, and the packages its package's row of ALLOWED names, function-local and TYPE_CHECKING
imports included; no module imports the notebook API (icelab/__init__.py); no two modules import each other
(directly or round a cycle). An ast walk over icelab/, no import executed (docs/architecture.md, "Layers")."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "icelab"

# A module belongs to the first package whose entry is it or a package above it.
PACKAGES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("data", ("icelab.schema", "icelab.fingerprint", "icelab.layout", "icelab.config", "icelab.choices",
              "icelab.cfgutil", "icelab.suggest", "icelab.text_table", "icelab.result", "icelab.diskcache",
              "icelab.units", "icelab.table1", "icelab._version", "icelab.safe_text", "icelab.kernel_cache")),
    ("registry", ("icelab.control.registry",)),  # names of controllers and allocators; a leaf config checks read
    ("scenario_checks", ("icelab.scenario.checks",)),  # the fault and sensor value checks, without their laws
    ("aero", ("icelab.aero",)),
    ("aircraft", ("icelab.aircraft",)),
    ("dynamics", ("icelab.dynamics",)),
    ("control", ("icelab.control",)),
    ("scenario", ("icelab.scenario",)),
    ("fast", ("icelab.fast",)),
    ("sim", ("icelab.sim",)),
    ("composition", ("icelab.composition",)),
    ("claims", ("icelab.claims",)),
    ("store", ("icelab.store",)),
    ("batch", ("icelab.batch",)),
    ("report", ("icelab.report",)),
    ("study", ("icelab.study",)),
    ("paper", ("icelab.paper", "icelab.golden", "icelab.scenarios")),
    ("cli", ("icelab.cli",)),
    ("api", ("icelab",)),  # icelab/__init__.py: the notebook API over everything; no module imports it
)  # fmt: skip
# Every package may import data (it imports nothing else of icelab). Beyond that, the edges below and no other:
# today's imports (an ast walk), with composition -> sim/control cut to the registry, store -> sim and every
# read of the API module (icelab.__version__, icelab.__file__) gone. A new edge is a decision: add it here.
ALLOWED: dict[str, set[str]] = {
    "data": set(),
    "registry": set(),
    "scenario_checks": set(),
    "aero": set(),
    "aircraft": set(),
    "dynamics": {"aero", "aircraft"},
    "control": {"registry", "aero", "dynamics"},
    "scenario": {"aero", "control", "scenario_checks"},
    "fast": {"aero", "aircraft", "control", "dynamics", "scenario"},  # dynamics: the plant's laws
    "sim": {"aero", "aircraft", "control", "dynamics", "fast", "scenario"},
    "composition": {"registry", "aero", "aircraft", "scenario_checks"},  # aircraft: plant_uncertainty's check
    "claims": {"sim"},
    "store": {"aero"},
    "batch": {"composition", "fast", "sim", "store"},
    "report": {"aero", "claims", "scenario", "sim", "store"},
    "study": {"batch", "claims", "composition", "control", "dynamics", "report", "sim", "store"},
    "paper": {"batch", "claims", "composition", "report", "sim", "study"},
    "cli": {"batch", "claims", "composition", "fast", "paper", "report", "scenario", "sim", "store"},
    "api": {"batch", "composition", "sim", "store"},
}
# Cycles known and owned elsewhere (each a whole strongly connected set). The test fails when one is gone, so
# the entry goes too.
KNOWN_CYCLES: set[frozenset[str]] = set()  # none left; an entry here needs its reason


def module_name(path: Path) -> str:
    parts = ["icelab", *path.relative_to(ROOT).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in ROOT.rglob("*.py")}


def package_of(module: str) -> str:
    for name, prefixes in PACKAGES:
        if any(module == p or module.startswith(p + ".") for p in prefixes if p != "icelab"):
            return name
    if module == "icelab":
        return "api"
    raise AssertionError(f"{module} is in no package of tests/test_layers.py: add it to PACKAGES")


def imports(module: str) -> list[tuple[str, int]]:
    """(imported icelab module, line) of every import statement in a module, anywhere in it. A name taken from
    a package (`from icelab import __version__`, `from icelab.aero import load_tables`) counts as the package."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names if a.name.split(".")[0] == "icelab"]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*up, base] if base else up)
            if base.split(".")[0] == "icelab":
                out += [
                    (f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base, node.lineno) for a in node.names
                ]
    return out


def edges() -> dict[str, set[str]]:
    return {m: {target for target, _ in imports(m)} for m in MODULES}


def package_edges() -> dict[tuple[str, str], list[str]]:
    """(importer's package, imported package) -> 'module:line imports module', across packages."""
    out: dict[tuple[str, str], list[str]] = {}
    for m in sorted(MODULES):
        for target, line in imports(m):
            if target in MODULES and package_of(target) != package_of(m):
                out.setdefault((package_of(m), package_of(target)), []).append(f"{m}:{line} imports {target}")
    return out


def disallowed() -> list[str]:
    missing = [f"{m}:{line} imports {t}, which does not exist" for m in MODULES for t, line in imports(m)]
    bad = sorted(b for b in missing if b.split(" imports ")[1].split(",")[0] not in MODULES)
    for (src, dst), where in package_edges().items():
        if dst != "data" and dst not in ALLOWED[src]:
            bad += [f"{w} ({src} -> {dst}, not in ALLOWED)" for w in where]
    return bad


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_every_module_has_a_package():
    for m in MODULES:
        package_of(m)


def test_no_module_imports_along_an_edge_not_allowed():
    bad = disallowed()
    assert not bad, "imports against tests/test_layers.py ALLOWED:\n" + "\n".join(bad)


def test_every_allowed_edge_is_used():
    """The table states today's imports, no more: an edge nothing uses any longer leaves ALLOWED."""
    used = set(package_edges())
    stale = [f"{src} -> {dst}" for src, dsts in ALLOWED.items() for dst in sorted(dsts) if (src, dst) not in used]
    assert not stale, "allowed edges no import uses (remove them from ALLOWED): " + ", ".join(stale)


def test_the_allowed_edges_have_no_cycle():
    """Packages still form layers: no package reaches itself through ALLOWED (data and api stay the ends)."""
    graph = {src: set(dsts) | ({"data"} if src != "data" else set()) for src, dsts in ALLOWED.items()}
    assert set(ALLOWED) == {name for name, _ in PACKAGES}
    assert cycles(graph) == [] and not any("api" in d for d in graph.values())


def test_no_import_cycle_between_modules():
    found = [c for c in cycles(edges()) if frozenset(c) not in KNOWN_CYCLES]
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


@pytest.mark.parametrize("pair", sorted(sorted(c) for c in KNOWN_CYCLES))
def test_known_cycles_still_exist(pair):
    """An allowed cycle that is gone must leave KNOWN_CYCLES."""
    assert pair in cycles(edges()), f"{pair} is no longer a cycle: remove it from KNOWN_CYCLES"


def test_the_checker_sees_a_disallowed_edge_the_api_and_a_cycle(tmp_path, monkeypatch):
    """The walk itself, in a synthetic tree: a function-local import upward, a read of icelab.__version__, a
    relative import of the data layer (allowed), a two-module cycle."""
    pkg = tmp_path / "icelab"
    for sub, text in {
        "__init__.py": "",
        "schema.py": "def f():\n    from icelab.sim import loop\n",
        "sim/__init__.py": "",
        "layout.py": "",
        "sim/loop.py": "from icelab.sim import setup\nfrom .. import layout\n",
        "sim/setup.py": "from . import loop\nfrom icelab import __version__\n",
    }.items():
        (pkg / sub).parent.mkdir(parents=True, exist_ok=True)
        (pkg / sub).write_text(text)
    me = sys.modules[__name__]
    monkeypatch.setattr(me, "ROOT", pkg)
    monkeypatch.setattr(me, "MODULES", {module_name(p): p for p in pkg.rglob("*.py")})
    assert disallowed() == [
        "icelab.schema:2 imports icelab.sim.loop (data -> sim, not in ALLOWED)",
        "icelab.sim.setup:2 imports icelab (sim -> api, not in ALLOWED)",
    ]
    assert cycles(edges()) == [["icelab.sim.loop", "icelab.sim.setup"]]
