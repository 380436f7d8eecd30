"""One cell of a sweep: a strategy in one world, ``maps x runs_per_map`` episodes, one CSV
row per episode (:func:`run_cell`).

A cell is a function of its world, strategy, episodes and seed only, not of the sweep that
asks for it (docs/store.md).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .errors import ConfigError
from .io import atomic_write
from .kernel_cache import compile_lock
from .metrics import simulated_as


def run_cell(
    spec: Mapping[str, Any],
    out: str | os.PathLike,
    workers: int = 1,
    weights: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """Run one sweep cell and write ``map, run, iterations, censored`` per episode to ``out``.

    ``spec`` is the cell's parameters as :func:`swarmcore.plan.plan` builds them: ``strategy``,
    ``strategy_params``, ``world`` (robots, targets, collect, obstacles, max_iters,
    grid_spacing), ``maps``, ``runs_per_map``, ``first_map`` and ``seed``. The learned
    strategies (``rns``, ``rnse`` and the networks of Table 3, ``mlp``) are the ``mlp``
    strategy on the ``weights`` file. Returns the run's summary.
    """
    from .engine import simulate, warm_up
    from .strategies import make
    from .world import World

    name = spec["strategy"]
    if simulated_as(name) == "mlp":
        if weights is None:
            raise ConfigError(f"cell: strategy {name!r} needs a weights file")
        strategy = make("mlp", weights=weights, **spec["strategy_params"])
    else:
        strategy = make(name, **spec["strategy_params"])
    world = World(**spec["world"])
    with compile_lock():
        warm_up(strategy, world)
    res = simulate(
        strategy,
        world=world,
        maps=int(spec["maps"]),
        runs_per_map=int(spec["runs_per_map"]),
        first_map=int(spec["first_map"]),
        seed=int(spec["seed"]),
        workers=int(workers),
    )
    atomic_write(out, lambda p: write_episodes(p, res.maps, res.runs, res.iterations, res.censored))
    return res.summary()


def write_episodes(
    path: str | os.PathLike,
    maps: np.ndarray,
    runs: np.ndarray,
    iterations: np.ndarray,
    censored: np.ndarray,
) -> None:
    """A cell's episodes as CSV (``map,run,iterations,censored``, ``True``/``False``), the bytes
    pandas' ``to_csv(index=False)`` writes; by hand, because importing pandas cost a sweep job
    0.16 s of its 1-2 s."""
    rows = zip(maps.tolist(), runs.tolist(), iterations.tolist(), censored.tolist(), strict=True)
    with open(path, "w", newline="") as f:
        f.write("map,run,iterations,censored\n")
        f.writelines(f"{m},{r},{i},{bool(c)}\n" for m, r, i, c in rows)
