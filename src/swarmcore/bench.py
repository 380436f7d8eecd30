"""Throughput benchmarks (DESIGN.md §9): robot-steps per second, best of several repeats.

A robot-step is one robot for one iteration of one episode. The machine is shared and
noisy, so each figure is the best of ``repeats`` runs, and the load average is reported
beside it.
"""

from __future__ import annotations

import os
import time

from .engine import Episodes, run_episodes, warm_up
from .strategies import REGISTRY, make
from .world import World


def bench_strategy(
    name: str, *, robots: int = 50, targets: int = 10, maps: int = 40, runs_per_map: int = 25,
    workers: int = 2, repeats: int = 3, seed: int = 0,
) -> dict:  # fmt: skip
    """Best-of-``repeats`` robot-steps per second of one strategy, workers included."""
    strategy = make(name)
    world = World(robots=robots, targets=targets)
    warm_up(strategy, world)
    eps = Episodes.grid(seed, maps, runs_per_map)
    times = []
    steps = 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        iters, _ = run_episodes(strategy, world, eps, seed, workers)
        times.append(time.perf_counter() - t0)
        steps = int(iters.sum()) * robots
    best = min(times)
    return {
        "strategy": name,
        "robots": robots,
        "targets": targets,
        "episodes": len(eps),
        "workers": workers,
        "robot_steps": steps,
        "best_seconds": round(best, 4),
        "median_seconds": round(sorted(times)[len(times) // 2], 4),
        "robot_steps_per_s": round(steps / best),
    }


def run(strategies: list[str] | None = None, **kw) -> dict:
    names = strategies or sorted(n for n in REGISTRY if n != "mlp")
    before = [round(x, 2) for x in os.getloadavg()]
    results = [bench_strategy(n, **kw) for n in names]
    return {
        "cpu_count": os.cpu_count(),
        "loadavg_before": before,
        "results": results,
        "loadavg_after": [round(x, 2) for x in os.getloadavg()],
    }
