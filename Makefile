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

# `make study` runs the study afresh into $(STUDY_OUT).new and, once it has finished, replaces
# $(STUDY_OUT) with it: a second `make study` replaces the first one's folder, a failed or
# interrupted run leaves the previous $(STUDY_OUT) as it was (and its partial results in
# $(STUDY_OUT).new). A folder a running study holds is never touched.
STUDY ?= paper_study
STUDY_OUT ?= study_out

study: $(BIN)/.installed
	@$(BIN)/python -c 'import sys; from rh_exudyn.study.results import lock_holder; \
	busy = [(d, lock_holder(d)) for d in sys.argv[1:] if lock_holder(d)]; \
	sys.exit(f"make study: {busy[0][0]} is in use by a running study ({busy[0][1]}); wait for it to finish" if busy else 0)' \
	$(STUDY_OUT) $(STUDY_OUT).new
	rm -rf $(STUDY_OUT).new
	$(BIN)/rh-exudyn study $(STUDY) --out $(STUDY_OUT).new
	rm -rf $(STUDY_OUT) && mv $(STUDY_OUT).new $(STUDY_OUT)
	@echo "make study: report in $(STUDY_OUT)/report.md"

demo: $(BIN)/.installed
	$(BIN)/rh-exudyn events compact_hatchback

test: $(BIN)/.installed
	$(BIN)/python -m pytest -q -rs -n 2  # -rs: why a test skipped (e.g. no Chromium for report.html); -n 2: both cores
	$(BIN)/lint-imports --no-cache

wheel-check:
	.ci/wheel_check

bench: $(BIN)/.installed
	$(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/python benchmarks/bench_ride.py

clean:
	rm -rf $(VENV) build *.egg-info src/*.egg-info .pytest_cache
