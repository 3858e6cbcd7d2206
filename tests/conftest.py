"""The fast tier (`make test-fast`): every test not marked slow or browser. A module that flies long closed
loops, starts processes or renders whole sites is slow as a whole (SLOW_MODULES, measured with
`pytest --durations`); a single slow test elsewhere carries @pytest.mark.slow itself."""

import os

import pytest

# pytest-xdist's workers inherit COLUMNS=80 and LINES=24 from execnet; without a terminal the CLI picks its own
# width, and the tests read that (a test of a narrow terminal sets COLUMNS itself).
for _name in ("COLUMNS", "LINES"):
    os.environ.pop(_name, None)

SLOW_MODULES = {
    "test_readme", "test_cli_docs", "test_engines_paper_runs", "test_cli", "test_cli_habits", "test_input_faults",
    "test_report_pages", "test_reliability_doc", "test_study_run", "test_determinism", "test_store_faults",
    "test_config", "test_method_figs", "test_startup", "test_sweep", "test_sweep_repro", "test_scale_out",
    "test_signal_faults", "test_serve_faults", "test_fast_path", "test_fast_kernels", "test_help_examples",
    "test_list", "test_scenarios_report", "test_compose_cache", "test_diskcache", "test_packaging",
    "test_horizons", "test_golden", "test_naming", "test_stability", "test_store_damage", "test_findings",
    "test_sweep_overhead", "test_closed_loop", "test_jsbsim_check",
}  # fmt: skip


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.module.__name__.rpartition(".")[2] in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)
