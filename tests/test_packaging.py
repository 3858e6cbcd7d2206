"""What `pip install icelab` gives: every imported package declared, numba in the core, Hydra pinned to the minor
whose private sweeper we import; the fast engine falls back to the reference engine, never to plain Python."""

import ast
import logging
import re
import sys
from pathlib import Path

import hydra
import numpy as np
import pytest
import tomllib
from cfg_helpers import make_cfg

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
DISTRIBUTION = {"yaml": "pyyaml", "hydra": "hydra-core", "llvmlite": "numba"}  # import -> distribution
OPTIONAL = {"distributed", "dask", "jsbsim", "selenium", "pytest"}  # imported inside try/except or by tests only


def _requirement_names(reqs):
    return {re.split(r"[<>=!~ \[;]", r, maxsplit=1)[0].lower() for r in reqs}


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


def test_every_imported_package_is_a_core_dependency():
    core = _requirement_names(PYPROJECT["project"]["dependencies"])
    imported = set().union(*(_imports(p) for p in (ROOT / "icelab").rglob("*.py")))
    third_party = {n for n in imported if n not in sys.stdlib_module_names and n not in ("icelab", "__future__")}
    missing = {n for n in third_party - OPTIONAL if DISTRIBUTION.get(n, n).lower() not in core}
    assert not missing, f"imported by icelab but not in [project] dependencies: {sorted(missing)}"
    assert {"numba", "markupsafe"} <= core


def test_hydra_is_pinned_to_one_minor_and_only_its_public_modules_are_imported():
    (req,) = [r for r in PYPROJECT["project"]["dependencies"] if r.startswith("hydra-core")]
    m = re.fullmatch(r"hydra-core>=(\d+)\.(\d+),<(\d+)\.(\d+)", req.strip())
    assert m, f"hydra-core must be pinned to one minor version: {req!r}"
    major, minor, up_major, up_minor = map(int, m.groups())
    assert (up_major, up_minor) == (major, minor + 1), req
    installed = tuple(int(x) for x in hydra.__version__.split(".")[:2])
    assert installed == (major, minor), f"hydra {hydra.__version__} installed, pyproject pins {req}"
    private = [p for p in (ROOT / "icelab").rglob("*.py") if "hydra._internal" in p.read_text()]
    assert not private, f"private Hydra modules imported in {private}"


def test_the_console_script_imports_the_app_only_when_called():
    """multiprocessing's spawn starts each pool worker of `icelab run -m` by importing the `icelab` script, which
    imports its entry point's module: that module must not import Typer and the app (~0.13 s a worker)."""
    import subprocess
    import sys

    assert PYPROJECT["project"]["scripts"]["icelab"] == "icelab.cli:run"
    code = "import sys, icelab.cli; print(sorted(m for m in ('typer', 'icelab.cli.main') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stderr


def test_a_fast_kernel_that_does_not_compile_falls_back_to_the_reference_engine(monkeypatch, caplog):
    from numba.core.errors import TypingError

    from icelab.fast import loop_nb
    from icelab.sim.loop import simulate

    def broken(_setup):
        raise TypingError("no implementation for this platform")

    monkeypatch.setattr(loop_nb, "fast_run", broken)
    cfg = make_cfg("adp", 0.3, **{"sim.engine": "fast"})
    with caplog.at_level(logging.WARNING):
        res = simulate(cfg)
    ref = simulate(make_cfg("adp", 0.3, **{"sim.engine": "reference"}))
    assert "did not compile" in caplog.text and "reference engine" in caplog.text
    assert np.array_equal(res["alpha_deg"], ref["alpha_deg"]) and res.status == "completed"


def test_the_kernels_are_compiled_never_plain_python():
    from numba.core.registry import CPUDispatcher

    from icelab.aero import kernels
    from icelab.scenario import shaping

    assert isinstance(kernels.evaluate, CPUDispatcher) and isinstance(shaping._zoh_recursion, CPUDispatcher)


def test_compile_time_is_kept_apart_from_wall_time():
    from numba import njit

    from icelab.batch.worker import execute

    def task(config):
        @njit
        def fresh(x):  # a new function: numba compiles it inside the task
            return x * 2.0 + 1.0

        fresh(1.0)
        return pytest.importorskip("sweep_fakes").fake_result(config)

    from icelab.composition.compose import compose_config, to_plain

    out = execute(task, to_plain(compose_config("sim1", ["sim.duration_s=0.2"])))
    assert out.status == "completed", out.log
    assert out.compile_s > 0.0 and out.wall_s >= 0.0


def test_compile_pending_is_false_once_the_loop_kernel_is_loaded():
    from icelab.batch.experiment import COMPILE_NOTICE, compile_notice
    from icelab.fast import loop_nb
    from icelab.sim.loop import simulate

    simulate(make_cfg("adp", 0.05, **{"sim.engine": "fast"}))
    assert loop_nb.run_loop_nb.signatures and not loop_nb.compile_pending()
    assert compile_notice([{"sim": {"engine": "fast"}}]) == ""
    assert compile_notice([{"sim": {"engine": "reference"}}]) == ""
    assert "once" in COMPILE_NOTICE


def test_the_file_check_of_the_loop_kernel_cache_follows_the_sources(tmp_path, monkeypatch):
    """icelab.kernel_cache.loop_kernel_cached (what a sweep client asks, without numba): True with the kernel in
    numba's cache for these sources; False when the sources changed since, or when the cache has no index."""
    from icelab import kernel_cache as cache
    from icelab.sim.loop import simulate

    simulate(make_cfg("adp", 0.05, **{"sim.engine": "fast"}))  # compiles or loads: the index is there
    assert cache.loop_kernel_cached()
    with monkeypatch.context() as m:
        m.setattr(cache, "sources_digest", lambda: "another source tree")
        assert not cache.loop_kernel_cached()
    (tmp_path / cache.STAMP).write_text(cache.sources_digest() + "\n")
    monkeypatch.setattr(cache, "cache_dirs", lambda: [tmp_path])  # the stamp, no kernel
    assert not cache.loop_kernel_cached()
