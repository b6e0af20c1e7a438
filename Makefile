# spherex_des — the two commands a new user needs:
#   make scenario NAME=lunar_pit   (creates .venv, installs, runs a bundled scenario)
#   make test                      (installs the dev extras, runs lint, types and the test suite)

SHELL := bash
.SHELLFLAGS := -o pipefail -c

PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
NAME   ?= lunar_pit
ARGS   ?=

# the lines of pip's output that say what is installed (its exit status is kept: pipefail)
PIP_SHOW := | sed -u -n -E '/^(Collecting|Installing collected|Successfully installed)/p'

RUN_STAMP := $(VENV)/.stamp-run
DEV_STAMP := $(VENV)/.stamp-dev

.PHONY: scenario test test-slow test-all lint typecheck docs bench clean help

help:
	@echo "make scenario NAME=lunar_pit [ARGS='--seed 3']   run a bundled scenario"
	@echo "make test                                        lint, type-check and fast tests"
	@echo "make test-slow                                   the slow tests only"
	@echo "make docs                                        regenerate docs/scenarios.md (schema) and docs/metrics.md (metrics, events)"
	@echo "make bench                                       benchmarks (docs/performance.md)"

$(BIN)/python:
	@echo "== creating the virtual environment $(VENV) (first run only)"
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# pip prints each package it collects and the list it installs (the first time about a minute)
$(RUN_STAMP): pyproject.toml | $(BIN)/python
	@echo "== installing spherex-des and its dependencies into $(VENV)"
	PYTHONUNBUFFERED=1 $(BIN)/python -m pip install --progress-bar off -e . $(PIP_SHOW)
	$(BIN)/python -m compileall -q spherex_des
	@touch $@

$(DEV_STAMP): pyproject.toml | $(BIN)/python
	@echo "== installing spherex-des with the dev extras (tests, lint, types, dask) into $(VENV)"
	PYTHONUNBUFFERED=1 $(BIN)/python -m pip install --progress-bar off -e '.[dev]' $(PIP_SHOW)
	$(BIN)/python -m compileall -q spherex_des
	@touch $@ $(RUN_STAMP)

scenario: $(RUN_STAMP)
	$(BIN)/spherex-des run $(NAME) $(ARGS)

lint: $(DEV_STAMP)
	$(BIN)/ruff check spherex_des tests benchmarks tools

typecheck: $(DEV_STAMP)
	$(BIN)/mypy spherex_des

# The tests run on every core (pytest-xdist, WORKERS=1 for one process); the tests of a module that share a
# module-scoped fixture stay on one worker (--dist loadgroup, tests/conftest.py). The speed guards (marker
# bench) measure ratios of wall times: they run afterwards, alone, so that no other test runs beside them.
WORKERS ?= auto
PARALLEL := -n $(WORKERS) --dist loadgroup

test: lint typecheck
	$(BIN)/python -m pytest -m "not slow and not bench" -q $(PARALLEL)
	$(BIN)/python -m pytest -m "bench and not slow" -q

test-slow: $(DEV_STAMP)
	$(BIN)/python -m pytest -m slow -q $(PARALLEL)

test-all: lint typecheck
	$(BIN)/python -m pytest -m "not bench" -q $(PARALLEL)
	$(BIN)/python -m pytest -m bench -q

docs: $(RUN_STAMP)
	$(BIN)/python -m spherex_des.scenario.docs > docs/scenarios.md
	$(BIN)/python -m spherex_des.metrics_docs > docs/metrics.md

BENCH_STAMP := $(VENV)/.stamp-bench

$(BENCH_STAMP): pyproject.toml $(DEV_STAMP)
	$(BIN)/python -m pip install --quiet -e '.[dev,bench]'
	@touch $@

bench: $(BENCH_STAMP)
	$(BIN)/python -m benchmarks

clean:
	rm -rf $(VENV) build dist .pytest_cache .mypy_cache .ruff_cache
