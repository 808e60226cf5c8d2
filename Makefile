# Two commands on a fresh clone: `make demo` and `make test`. `make venv` is the shared, idempotent set-up.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: venv demo test test-fast bench checks clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,experiments]'
	touch $(STAMP)

demo: venv
	MPLBACKEND=Agg $(BIN)/regretlab demo --out demo-output

# the full default suite (what CI runs), on TEST_WORKERS processes (pytest-xdist)
TEST_WORKERS ?= 2
test: venv
	MPLBACKEND=Agg $(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadgroup

# the edit loop: the unit tests only (no examples, docs, CLI subprocesses or experiments)
test-fast: venv
	MPLBACKEND=Agg $(BIN)/python -m pytest -n $(TEST_WORKERS) -m "not slow and not integration"

bench: venv
	MPLBACKEND=Agg $(BIN)/python -m benchmarks

checks: venv
	MPLBACKEND=Agg $(BIN)/python -m theory_checks

clean:
	rm -rf $(VENV) demo-output .pytest_cache .hypothesis
