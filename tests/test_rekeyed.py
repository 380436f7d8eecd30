"""Which artefacts a change re-keys (swarmcore.plan.rekeyed)."""

from __future__ import annotations

from pathlib import Path

import yaml

from swarmcore.plan.planner import plan
from swarmcore.plan.rekeyed import compare, planned_keys

ROOT = Path(__file__).resolve().parents[1]


def test_compare_counts_kept_and_rebuilt_keys_per_rule():
    old = {"cell": ["a", "b", "c"], "train": ["t"], "gone": ["g"]}
    new = {"cell": ["a", "b", "d", "e"], "train": ["t"], "added": ["x"]}
    rows = {r["rule"]: r for r in compare(old, new)}
    assert list(rows) == ["added", "cell", "gone", "train"]
    assert rows["cell"] == {"rule": "cell", "before": 3, "now": 4, "kept": 2, "rebuilt": 2}
    assert rows["train"]["rebuilt"] == 0 and rows["gone"]["now"] == 0
    assert rows["added"]["rebuilt"] == 1


def test_a_checkouts_keys_are_its_planners_by_its_own_config():
    """The subprocess that plans another commit's tree gives, on this tree, this planner's
    keys of config/config.yaml with an overlay."""
    keys = planned_keys(ROOT, ["config/dagger.yaml"])
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    config["strategies"] = yaml.safe_load((ROOT / "config/dagger.yaml").read_text())["strategies"]
    p = plan(config, ROOT)
    assert keys == {rule: p.store.keys(rule) for rule in keys}
    assert sum(map(len, keys.values())) == len(p.store) and "dagger_run" in keys
