# Quick start: `make study` (the paper's full study) and `make test`; both create .venv on first use.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: study demo test wheel-check install bench clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,dask]'
	touch $@

install: $(BIN)/.installed

study: $(BIN)/.installed
	$(BIN)/rh-exudyn study paper_study --out study_out

demo: $(BIN)/.installed
	$(BIN)/rh-exudyn events compact_hatchback

test: $(BIN)/.installed
	$(BIN)/python -m pytest -q -rs  # -rs: why a test skipped (e.g. no Chromium for report.html)
	$(BIN)/lint-imports --no-cache

wheel-check:
	.ci/wheel_check

bench: $(BIN)/.installed
	$(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/python benchmarks/bench_ride.py

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info .pytest_cache
