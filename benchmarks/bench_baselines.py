"""Where the time goes for the comparison strategies: sensing, decide and action kernels.

Runs one worker, times each kernel call inside the engine loop (the sensing kernel, the
strategy's ``decide``, the action kernel; "rest" is the engine's Python around them) and
reports nanoseconds per robot-step, in process CPU time, which a shared machine's load
disturbs less than wall time, beside the mean number of neighbours per robot (the sensing
kernel's neighbour scan grows with it). Best of ``repeats`` runs per strategy.
A measurement, not a test: ``.venv/bin/python benchmarks/bench_baselines.py [episodes]``.
"""

from __future__ import annotations

import json
import os
import sys
import time

from swarmcore import engine
from swarmcore.engine import Episodes, run_batch, warm_up
from swarmcore.sensing import F_NB
from swarmcore.strategies import make
from swarmcore.world import World


def _timed(fn, spent, key):  # noqa: ANN001, ANN202
    def call(*args):  # noqa: ANN002, ANN202
        t0 = time.process_time()
        out = fn(*args)
        spent[key] += time.process_time() - t0
        return out

    return call


def profile(name: str, episodes: int = 100, robots: int = 50) -> dict:
    strat = make(name)
    world = World(robots=robots)
    warm_up(strat, world)
    spent = {"sense": 0.0, "decide": 0.0, "act": 0.0, "counting": 0.0}
    neighbours = [0.0]
    inner = strat.decide

    def decide(step):  # noqa: ANN001
        t0 = time.process_time()
        inner(step)
        t1 = time.process_time()
        neighbours[0] += float(step.feat[step.active][:, :, F_NB].sum())
        spent["decide"] += t1 - t0
        spent["counting"] += time.process_time() - t1

    strat.decide = decide  # type: ignore[method-assign]
    sense, act = engine.sense, engine.act
    engine.sense = _timed(sense, spent, "sense")
    engine.act = _timed(act, spent, "act")
    try:
        eps = Episodes.grid(0, max(1, episodes // 25), min(25, episodes))
        t0 = time.process_time()
        iters, _ = run_batch(strat, world, eps, 0)
        total = time.process_time() - t0 - spent["counting"]
    finally:
        engine.sense, engine.act = sense, act
    steps = int(iters.sum()) * robots
    kernels = spent["sense"] + spent["decide"] + spent["act"]
    return {
        "strategy": name,
        "robot_steps": steps,
        "sense_ns_per_robot_step": round(1e9 * spent["sense"] / steps, 1),
        "decide_ns_per_robot_step": round(1e9 * spent["decide"] / steps, 1),
        "act_ns_per_robot_step": round(1e9 * spent["act"] / steps, 1),
        "rest_ns_per_robot_step": round(1e9 * (total - kernels) / steps, 1),
        "total_ns_per_robot_step": round(1e9 * total / steps, 1),
        "robot_steps_per_s_one_worker": round(steps / total),
        "mean_neighbours": round(neighbours[0] / steps, 2),
    }


def best_of(name: str, episodes: int, repeats: int = 3) -> dict:
    runs = [profile(name, episodes) for _ in range(repeats)]
    return min(runs, key=lambda r: r["total_ns_per_robot_step"])


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    out = [best_of(s, n) for s in ("pfsms", "rpso", "arpso", "iges", "tfs")]
    print(json.dumps({"loadavg": os.getloadavg(), "results": out}, indent=1))
