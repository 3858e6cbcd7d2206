# icelab: every target creates its own environment from nothing.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
PYTEST_ARGS ?=
# pytest-xdist workers (auto: one per core); a module's tests stay on one worker (--dist loadfile)
PYTEST_JOBS ?= auto

.PHONY: help install demo test test-fast lint format bench clean

help:
	@echo "make demo   - install, run the paper's experiments and write reports/ (see README)"
	@echo "make test   - install and run the test suite"
	@echo "make test-fast - the tests not marked slow (under a minute once installed; before a commit)"
	@echo "make lint   - ruff check + ruff format --check"
	@echo "make bench  - benchmarks, JSON to reports/bench.json, tables in docs/performance.md"
	@echo "make clean  - remove the environment, runs/ and generated reports"

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[test,distributed]"
	$(BIN)/icelab warmup  # compile the numba kernels into their cache now, not in the first run
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/icelab paper --study

test: $(STAMP)
	$(BIN)/python -m pytest -n $(PYTEST_JOBS) --dist loadfile $(PYTEST_ARGS)

test-fast: $(STAMP)
	$(BIN)/python -m pytest -n $(PYTEST_JOBS) --dist loadfile -m "not slow and not browser" $(PYTEST_ARGS)

lint: $(STAMP)
	$(BIN)/ruff check icelab tests scripts
	$(BIN)/ruff format --check icelab tests scripts

format: $(STAMP)
	$(BIN)/ruff format icelab tests scripts
	$(BIN)/ruff check --fix icelab tests scripts

bench: $(STAMP)
	$(BIN)/pip install -q -e ".[bench]"  # JSBSim, timed in the same run
	$(BIN)/python scripts/bench.py --out reports/bench.json
	$(BIN)/python scripts/perf_doc.py reports/bench.json  # docs/performance.md's tables, docs/perf/bench.json

clean:
	rm -rf $(VENV) runs .pytest_cache
	find reports -mindepth 1 ! -name .gitkeep -delete 2>/dev/null || true
