"""Which artefacts a change re-keys: the keys the planner gives this checkout's config against
those another commit's planner gives its own, rule by rule.

    python -m swarmcore.plan.rekeyed [--against REV] [--configfile F ...]

A re-keyed artefact is built again by the next build (docs/store.md §7), so a change that is
meant to move nothing should re-key nothing it does not touch: run this before committing a
change to shared code. The other commit is checked out into a temporary git worktree and
planned by its own code and its own config files (the overlays by the same paths).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from .reference import merge_overlay

# Runs in a checkout, its own src/ first on the path: the config on stdin (YAML, as the
# overlays were merged), planned by that checkout's planner; every artefact's rule and key.
_PLAN_KEYS = """
import json, sys, yaml
from swarmcore.plan.planner import plan
keys = {}
for a in plan(yaml.safe_load(sys.stdin)).store:
    keys.setdefault(a.rule, []).append(a.key)
print(json.dumps(keys))
"""


def planned_keys(
    checkout: str | os.PathLike, configfiles: Sequence[str] = ()
) -> dict[str, list[str]]:
    """Every planned artefact's key, by rule, of the checkout at ``checkout``: its own code,
    its own ``config/config.yaml`` with its own copies of the overlays ``configfiles``."""
    root = Path(checkout)
    config = yaml.safe_load((root / "config/config.yaml").read_text())
    for f in configfiles:
        merge_overlay(config, yaml.safe_load((root / f).read_text()))
    env = {**os.environ, "PYTHONPATH": str(root / "src")}
    out = subprocess.run(
        [sys.executable, "-c", _PLAN_KEYS], cwd=root, env=env, input=yaml.safe_dump(config),
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise RuntimeError(f"planning {checkout} failed: {last}")
    return json.loads(out.stdout)


def compare(
    old: Mapping[str, Sequence[str]], new: Mapping[str, Sequence[str]]
) -> list[dict[str, Any]]:
    """Per rule of either side: how many artefacts each plans, how many keys both share, and
    how many of this side's are new (built again by the next build)."""
    rows = []
    for rule in sorted(set(old) | set(new)):
        a, b = set(old.get(rule, ())), set(new.get(rule, ()))
        rows.append({"rule": rule, "before": len(a), "now": len(b), "kept": len(a & b),
                     "rebuilt": len(b - a)})  # fmt: skip
    return rows


def _worktree_keys(rev: str, configfiles: Sequence[str]) -> dict[str, list[str]]:
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), rev], check=True)
        try:
            return planned_keys(tree, configfiles)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], check=False)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", default="HEAD", help="the commit to compare with (HEAD)")
    ap.add_argument("--configfile", nargs="*", default=[], help="overlays, as given to snakemake")
    args = ap.parse_args(argv)
    rows = compare(
        _worktree_keys(args.against, args.configfile), planned_keys(".", args.configfile)
    )
    print(f"| rule | at {args.against} | now | kept | rebuilt |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['rule']} | {r['before']} | {r['now']} | {r['kept']} | {r['rebuilt']} |")
    rebuilt = sum(r["rebuilt"] for r in rows)
    print(f"\n{rebuilt} of {sum(r['now'] for r in rows)} artefacts would be built again.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
