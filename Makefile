# make all  : set up the environment, then regenerate the paper (snakemake --cores 2 all)
# make test : set up the environment, then run the test suite
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: all test setup lint bench clean

all: $(STAMP)
	$(BIN)/snakemake --cores 2 all

test: $(STAMP)
	$(BIN)/pytest -q

setup: $(STAMP)

# Re-install when the pinned dependencies change.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check src tests workflow benchmarks
	$(BIN)/ruff format --check src tests workflow benchmarks

bench: $(STAMP)
	$(BIN)/swarmcore bench

clean:
	rm -rf results .snakemake
