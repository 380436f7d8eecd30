"""What the planner, tables, figures, report and learning stages share: the strategies' order
and labels, which ones are learned, a cell's setting and its obstacle-free twin, one cell's
summary, and the paper's values.

Kept small and free of the simulator, so that the plotting and report code need nothing
heavier than pandas.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import fields
from typing import TYPE_CHECKING, Any

import numpy as np

# pandas is imported inside the functions: the sweep jobs (swarmcore.cells) do without it.
if TYPE_CHECKING:
    import pandas as pd

#: The paper's strategies, in the order of its tables, and how it writes their names.
PAPER_ORDER = ("rpso", "arpso", "iges", "tfs", "pfsms", "rns", "rnse")
LABELS = {
    "rpso": "RPSO",
    "arpso": "A-RPSO",
    "iges": "IGES",
    "tfs": "TFS",
    "pfsms": "PFSMS",
    "rns": "RNS",
    "rnse": "RNSE",
    "rnsd": "RNSD",
}
#: Strategies that run a network, and the stage that makes it; RNSD (DAgger on RNS's own
#: states, docs/dagger.md) is beyond the paper.
LEARNED = {"rns": "select", "rnse": "evolve", "rnsd": "dagger"}


#: The strategies the paper tests against every other one (§5: two-sided rank-sum tests),
#: and RNSD, beyond the paper, where it is configured.
TESTED = ("rns", "rnse", "rnsd")


def order(strategies: Sequence[str]) -> list[str]:
    rank = {s: i for i, s in enumerate(PAPER_ORDER)}
    return sorted(strategies, key=lambda s: (rank.get(s, len(rank)), s))


def cell_summary(episodes: pd.DataFrame) -> dict[str, Any]:
    """mI, dI (sample standard deviation, as the engine), episodes and censored of one cell."""
    it = episodes["iterations"].to_numpy(dtype=float)
    return {
        "episodes": int(len(it)),
        "censored": int(episodes["censored"].astype(bool).sum()),
        "mI": float(np.mean(it)),
        "dI": float(np.std(it, ddof=1)) if len(it) > 1 else 0.0,
    }


def read_paper(path: str | os.PathLike | None) -> pd.DataFrame:
    """The paper's values as a tidy frame (strategy, setting, value, mI, dI); empty for None."""
    import pandas as pd

    if path is None:
        return pd.DataFrame(columns=["strategy", "setting", "value", "mI", "dI"])
    return pd.read_csv(path)


def simulated_as(strategy: str) -> str:
    """The registry strategy a config strategy runs as: the learned ones are ``mlp``."""
    return "mlp" if strategy in LEARNED else strategy


#: World fields that matter only where there are obstacles: a cell without obstacles leaves
#: them out, so the twin of a cell with any push is the one obstacle-free cell.
OBSTACLE_ONLY = ("obstacle_push", "obstacle_lookahead")


def setting_value(world: Mapping[str, Any], key: str) -> int | float:
    """A cell's value of the world field ``key``; a field its world leaves out has
    :class:`swarmcore.world.World`'s default (the default push's cell is Fig. 9's)."""
    from .world import World

    if key in world:
        v = world[key]
    else:
        v = next(f.default for f in fields(World) if f.name == key)
    return int(v) if isinstance(v, (int, np.integer)) else float(v)


def without_obstacles(world: Mapping[str, Any]) -> dict[str, Any]:
    """``world`` with no obstacles, and without the fields that only obstacles use."""
    return {**{k: v for k, v in world.items() if k not in OBSTACLE_ONLY}, "obstacles": 0}
