"""Make this checkout's build the reference build (``reference/default/``) that ``verify``
compares with: ``python -m swarmcore.plan.reference [--configfile F ...]`` from the
repository's root, after ``snakemake all`` (:func:`swarmcore.compare.write_reference`)."""

from __future__ import annotations

import argparse
import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from ..compare import comparable_config, write_reference
from .planner import BEYOND_SWEEPS, plan


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--configfile", nargs="*", default=[], help="overlays, as given to snakemake")
    args = ap.parse_args(argv)
    config: dict[str, Any] = yaml.safe_load(Path("config/config.yaml").read_text())
    for f in args.configfile:
        merge_overlay(config, yaml.safe_load(Path(f).read_text()))
    names = plan(config).verify.params["names"]
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
    ).stdout.strip()
    print(write_reference("results", comparable_config(config, BEYOND_SWEEPS), names, commit))


def merge_overlay(into: dict[str, Any], over: Mapping[str, Any]) -> None:
    """Snakemake's merge of a --configfile overlay into ``into``: nested mappings key by key."""
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(into.get(k), dict):
            merge_overlay(into[k], v)
        else:
            into[k] = v


if __name__ == "__main__":
    main()
