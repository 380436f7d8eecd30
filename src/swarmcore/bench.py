"""Throughput benchmarks (docs/design.md §9): robot-steps per second, best of several repeats.

A robot-step is one robot for one iteration of one episode. The machine is shared and
noisy, so each figure is the best of ``repeats`` runs, and the load average is reported
beside it.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import TYPE_CHECKING, Any

import numpy as np

from .engine import Episodes, Progress, run_episodes, run_episodes_reporting, warm_up
from .strategies import REGISTRY, make
from .world import World

if TYPE_CHECKING:
    from .nets import Weights


def bench_strategy(
    name: str, *, robots: int = 50, targets: int = 10, maps: int = 40, runs_per_map: int = 25,
    workers: int = 2, repeats: int = 3, seed: int = 0,
    report: Callable[[str], Progress] | None = None,
) -> dict:  # fmt: skip
    """Best-of-``repeats`` robot-steps per second of one strategy, workers included.

    ``report(label)``, if given, makes the progress report of each run (the label names the
    strategy and the run).
    """
    strategy = make(name)
    world = World(robots=robots, targets=targets)
    warm_up(strategy, world)
    eps = Episodes.grid(seed, maps, runs_per_map)
    times = []
    steps = 0
    for k in range(repeats):
        progress = None if report is None else report(f"{name} run {k + 1}/{repeats}: episodes")
        t0 = time.perf_counter()
        if progress is None:
            iters, _ = run_episodes(strategy, world, eps, seed, workers)
        else:
            iters, _ = run_episodes_reporting(strategy, world, eps, seed, workers, progress)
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


def run(
    strategies: list[str] | None = None,
    report: Callable[[str], Progress] | None = None,
    **kw: Any,
) -> dict:
    """:func:`bench_strategy` of each of ``strategies`` (default: the hand-written ones)."""
    names = strategies or sorted(n for n in REGISTRY if n != "mlp")
    before = [round(x, 2) for x in os.getloadavg()]
    results = [bench_strategy(n, report=report, **kw) for n in names]
    return {
        "cpu_count": os.cpu_count(),
        "loadavg_before": before,
        "results": results,
        "loadavg_after": [round(x, 2) for x in os.getloadavg()],
    }


def bare_forward(args: tuple) -> float:
    """Seconds for ``rows`` rows through the network, ``batch`` rows per call, in this process."""
    weights, rows, batch, chunk = args
    import torch

    from .nets import Policy

    torch.set_num_threads(1)
    policy = Policy(weights, chunk=chunk)
    g = np.random.default_rng(0)
    x = torch.from_numpy(g.standard_normal((batch, weights.mean.size)).astype(np.float32))
    x = x * torch.from_numpy(weights.std) + torch.from_numpy(weights.mean)  # data-like scale
    policy.forward(x[:chunk])  # warm
    t0 = time.perf_counter()
    done = 0
    while done < rows:
        n = min(batch, rows - done)
        policy.forward(x[:n])
        done += n
    return time.perf_counter() - t0


def bench_mlp(
    weights: str | os.PathLike | Weights,
    *,
    robots: int = 50,
    targets: int = 10,
    maps: int = 40,
    runs_per_map: int = 25,
    seed: int = 0,
    workers: int = 2,
    chunk: int = 2048,
    repeats: int = 1,
) -> dict[str, Any]:
    """One evaluation of the ``mlp`` strategy against a bare forward pass, in the same run.

    The evaluation is :func:`swarmcore.simulate` (``maps x runs_per_map`` episodes, workers
    forked after the warm-up); its robot rows are the robot-steps, one network row each. The
    bare pass pushes the same number of rows through the same :class:`~swarmcore.nets.Policy`
    in ``workers`` forked processes, in batches of the evaluation's first-iteration size per
    worker, timed the same way (fork included). ``ratio`` = evaluation rows/s over bare rows/s
    (docs/design.md §9 asks >= 0.6, and <= 12 s for 1000 episodes at 50 robots / 10 targets).
    Best of ``repeats`` for both.
    """
    from .engine import simulate
    from .nets import load_weights

    w = weights if not isinstance(weights, str | os.PathLike) else load_weights(weights)
    evals = []
    for _ in range(repeats):
        res = simulate(
            "mlp", robots=robots, targets=targets, maps=maps, runs_per_map=runs_per_map,
            seed=seed, workers=workers, weights=w, chunk=chunk,
        )  # fmt: skip
        evals.append(res)
    best = min(evals, key=lambda r: r.seconds)
    rows = best.robot_steps
    n_proc = max(1, min(workers, best.episodes))
    batch = -(-best.episodes // n_proc) * robots
    per = [rows // n_proc + (1 if k < rows % n_proc else 0) for k in range(n_proc)]
    bare = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        if n_proc == 1:
            bare_forward((w, per[0], batch, chunk))
        else:
            with ProcessPoolExecutor(n_proc, mp_context=get_context("fork")) as pool:
                list(pool.map(bare_forward, [(w, r, batch, chunk) for r in per]))
        bare.append(time.perf_counter() - t0)
    bare_s = min(bare)
    return {
        "robots": robots,
        "targets": targets,
        "episodes": best.episodes,
        "workers": workers,
        "chunk": chunk,
        "mI": round(best.mI, 3),
        "censored": int(best.censored.sum()),
        "rows": rows,
        "evaluation_seconds": round(best.seconds, 3),
        "evaluation_rows_per_s": round(rows / best.seconds),
        "bare_forward_seconds": round(bare_s, 3),
        "bare_forward_rows_per_s": round(rows / bare_s),
        "ratio": round(bare_s / best.seconds, 3),
        "seconds_per_7_75M_rows": round(best.seconds * 7.75e6 / rows, 3),
        "torch_threads_per_process": 1,
        "loadavg": [round(x, 2) for x in os.getloadavg()],
    }
