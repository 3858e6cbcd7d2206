"""The import layers of icelab, stated once: a module imports only from its own layer or the layers below it,
function-local and TYPE_CHECKING imports included, and no two modules import each other (directly or round a
cycle). An ast walk over icelab/, no import executed (docs/architecture.md, "Layers")."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "icelab"

# Lowest first. A module belongs to the first entry whose name is it or a package above it.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("data", ("icelab.schema", "icelab.fingerprint", "icelab.layout", "icelab.config", "icelab.choices",
              "icelab.cfgutil", "icelab.suggest", "icelab.text_table", "icelab.result", "icelab.diskcache",
              "icelab.safe_text")),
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
    ("api", ("icelab",)),  # icelab/__init__.py: the notebook API over everything
)  # fmt: skip
# What any layer may read from the package itself (its __init__ imports nothing of icelab at module level).
ROOT_NAMES = {"__version__", "__file__"}
# Cycles known and owned elsewhere (each a whole strongly connected set). The test fails when one is gone, so
# the entry goes too.
KNOWN_CYCLES: set[frozenset[str]] = set()  # none left; an entry here needs its reason


def module_name(path: Path) -> str:
    parts = ["icelab", *path.relative_to(ROOT).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in ROOT.rglob("*.py")}


def layer_of(module: str) -> int:
    for i, (_, prefixes) in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes if p != "icelab"):
            return i
    if module == "icelab":
        return len(LAYERS) - 1
    raise AssertionError(f"{module} is in no layer of tests/test_layers.py: add it to LAYERS")


def imports(module: str) -> list[tuple[str, int, str]]:
    """(imported icelab module, line, names) of every import statement in a module, anywhere in it."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    out = []
    tree = ast.parse(path.read_text(), str(path))
    # `import icelab` then `icelab.__version__`: the names taken from the package itself
    root_attrs = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute) and _is_name(n.value, "icelab")}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "icelab" and a.asname is None and root_attrs <= ROOT_NAMES:
                    out += [("icelab", node.lineno, name) for name in sorted(root_attrs)]
                elif a.name.split(".")[0] == "icelab":
                    out.append((a.name, node.lineno, ""))
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*up, base] if base else up)
            if base.split(".")[0] != "icelab":
                continue
            for a in node.names:
                sub = f"{base}.{a.name}"
                out.append((sub, node.lineno, "") if sub in MODULES else (base, node.lineno, a.name))
    return out


def _is_name(node: ast.AST, name: str) -> bool:
    return isinstance(node, ast.Name) and node.id == name


def edges() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for m in MODULES:
        for target, _, name in imports(m):
            if target == "icelab" and name in ROOT_NAMES:
                continue
            graph[m].add(target)
    return graph


def back_references() -> list[str]:
    bad = []
    for m in sorted(MODULES):
        for target, line, name in imports(m):
            if target == "icelab" and name in ROOT_NAMES:
                continue
            if target not in MODULES:
                bad.append(f"{m}:{line} imports {target}, which does not exist")
            elif layer_of(target) > layer_of(m):
                lo, hi = LAYERS[layer_of(m)][0], LAYERS[layer_of(target)][0]
                bad.append(f"{m}:{line} ({lo}) imports {target} ({hi}), a higher layer")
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


def test_every_module_has_a_layer():
    for m in MODULES:
        layer_of(m)


def test_no_module_imports_from_a_higher_layer():
    bad = back_references()
    assert not bad, "imports against the layers (tests/test_layers.py LAYERS):\n" + "\n".join(bad)


def test_no_import_cycle_between_modules():
    found = [c for c in cycles(edges()) if frozenset(c) not in KNOWN_CYCLES]
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


@pytest.mark.parametrize("pair", sorted(sorted(c) for c in KNOWN_CYCLES))
def test_known_cycles_still_exist(pair):
    """An allowed cycle that is gone must leave KNOWN_CYCLES."""
    assert pair in cycles(edges()), f"{pair} is no longer a cycle: remove it from KNOWN_CYCLES"


def test_the_checker_sees_a_back_reference_and_a_cycle(tmp_path, monkeypatch):
    """The walk itself: a function-local import upward and a two-module cycle, in a synthetic tree."""
    pkg = tmp_path / "icelab"
    for sub, text in {
        "__init__.py": "",
        "schema.py": "def f():\n    from icelab.sim import loop\n",
        "sim/__init__.py": "",
        "sim/loop.py": "from icelab.sim import setup\n",
        "sim/setup.py": "from . import loop\nfrom icelab import __version__\n",
    }.items():
        (pkg / sub).parent.mkdir(parents=True, exist_ok=True)
        (pkg / sub).write_text(text)
    me = sys.modules[__name__]
    monkeypatch.setattr(me, "ROOT", pkg)
    monkeypatch.setattr(me, "MODULES", {module_name(p): p for p in pkg.rglob("*.py")})
    assert back_references() == ["icelab.schema:2 (data) imports icelab.sim.loop (sim), a higher layer"]
    assert cycles(edges()) == [["icelab.sim.loop", "icelab.sim.setup"]]
