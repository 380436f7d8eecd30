# make all  : set up the environment, then regenerate the paper (snakemake --cores 2 all)
# make test : set up the environment, then run the test suite
# make test-cluster : the smoke build through SLURM on a local one-node cluster (root, Debian)
# make verify : this build's tables against the reference build's (builds what is missing)
# make lock : regenerate requirements.lock and requirements-slurm.lock from pyproject.toml
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# Every package of the environment, pinned with hashes (make lock writes them; see README).
LOCK := requirements.lock
SLURM_LOCK := requirements-slurm.lock
PIP_VERSION := 26.3.1
# pip-compile runs in a venv of its own, so that pip-tools never enters .venv.
LOCK_VENV := .venv-lock
PIP_TOOLS := pip-tools==7.6.2
PIP_COMPILE = $(LOCK_VENV)/bin/pip-compile --quiet --generate-hashes --allow-unsafe \
	--strip-extras --no-emit-index-url --no-emit-find-links $(LOCK_ARGS)

.PHONY: all test test-cluster verify setup lock lint bench clean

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
	$(BIN)/python -m pip install -q --require-hashes -r $(SLURM_LOCK)
	$(BIN)/python -m pip install -q --no-deps -e .
	cluster/test-cluster.sh

# Re-install when the pinned dependencies change. pip check fails on a lock that no longer
# satisfies pyproject.toml's pins (run make lock).
$(STAMP): pyproject.toml $(LOCK)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q pip==$(PIP_VERSION)
	$(BIN)/python -m pip install -q --require-hashes -r $(LOCK)
	$(BIN)/python -m pip install -q --no-deps -e .
	$(BIN)/python -m pip check
	touch $(STAMP)

# Resolves pyproject.toml (runtime + dev; + slurm for the second file, held to the first's
# versions) through this machine's pip configuration, so torch is the CPU wheel of
# find-links. Pins already in a lock are kept where they still fit; LOCK_ARGS=--upgrade
# re-resolves every transitive package. Takes a few minutes (it fetches every file's hash).
lock:
	$(PYTHON) -m venv $(LOCK_VENV)
	$(LOCK_VENV)/bin/python -m pip install -q pip==$(PIP_VERSION) $(PIP_TOOLS)
	$(PIP_COMPILE) --extra dev --output-file $(LOCK) pyproject.toml
	$(PIP_COMPILE) --extra dev --extra slurm --constraint $(LOCK) \
		--output-file $(SLURM_LOCK) pyproject.toml

lint: $(STAMP)
	$(BIN)/ruff check src tests workflow benchmarks
	$(BIN)/ruff format --check src tests workflow benchmarks

bench: $(STAMP)
	$(BIN)/swarmcore bench

clean:
	rm -rf results .snakemake
