"""Where the time goes for the comparison strategies: the decide kernel against the whole step.

Runs one worker, times each strategy's ``decide`` call inside the engine loop and reports
nanoseconds per robot-step for decide and in total (sensing, action and Python included), in
process CPU time, which a shared machine's load disturbs less than wall time, beside the
mean number of neighbours per robot (the sensing kernel's cost grows with it).
A measurement, not a test: ``.venv/bin/python benchmarks/bench_baselines.py [episodes]``.
"""

from __future__ import annotations

import json
import os
import sys
import time

from swarmcore.engine import Episodes, run_batch, warm_up
from swarmcore.sensing import F_NB
from swarmcore.strategies import make
from swarmcore.world import World


def profile(name: str, episodes: int = 100, robots: int = 50) -> dict:
    strat = make(name)
    world = World(robots=robots)
    warm_up(strat, world)
    spent = [0.0]
    counting = [0.0]
    neighbours = [0.0]
    inner = strat.decide

    def timed(step):  # noqa: ANN001
        t0 = time.process_time()
        inner(step)
        t1 = time.process_time()
        neighbours[0] += float(step.feat[step.active][:, :, F_NB].sum())
        spent[0] += t1 - t0
        counting[0] += time.process_time() - t1

    strat.decide = timed  # type: ignore[method-assign]
    eps = Episodes.grid(0, max(1, episodes // 25), min(25, episodes))
    t0 = time.process_time()
    iters, _ = run_batch(strat, world, eps, 0)
    total = time.process_time() - t0 - counting[0]
    steps = int(iters.sum()) * robots
    return {
        "strategy": name,
        "robot_steps": steps,
        "decide_ns_per_robot_step": round(1e9 * spent[0] / steps, 1),
        "total_ns_per_robot_step": round(1e9 * total / steps, 1),
        "robot_steps_per_s_one_worker": round(steps / total),
        "mean_neighbours": round(neighbours[0] / steps, 2),
    }


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    out = [profile(s, n) for s in ("pfsms", "rpso", "arpso", "iges", "tfs")]
    print(json.dumps({"loadavg": os.getloadavg(), "results": out}, indent=1))
