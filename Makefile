# make all  : set up the environment, then regenerate the paper (snakemake --cores 2 all)
# make test : set up the environment, then run the test suite
# make test-cluster : the smoke build through SLURM on a local one-node cluster (root, Debian)
# make verify : this build's tables against the reference build's (builds what is missing)
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: all test test-cluster verify setup lint bench clean

all: $(STAMP)
	$(BIN)/snakemake --cores 2 all

test: $(STAMP)
	$(BIN)/pytest -q

setup: $(STAMP)

# This build's tables against the reference build's (reference/default/), cell by cell.
verify: $(STAMP)
	$(BIN)/snakemake --cores 2 verify

# Starts cluster/local-slurm.sh's cluster (installing slurm-wlm and munge if need be), builds
# the smoke config locally and through profiles/slurm, compares them, stops the cluster.
test-cluster: $(STAMP)
	$(BIN)/python -m pip install -q -e '.[dev,slurm]'
	cluster/test-cluster.sh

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
