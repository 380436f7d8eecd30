"""The learned strategy's evaluation speed against a bare forward pass (docs/design.md §9).

Issue acceptance: one 1000-episode evaluation at 50 robots / 10 targets in at most 12 s on the
2 cores in float32, and its robot rows per second at least 60% of a bare batched forward pass
of the same network on the same number of rows, measured in the same run.

    .venv/bin/python benchmarks/bench_mlp.py --weights net.pt [--repeats 2] [--profile]

Without ``--weights`` a network is first trained briefly on a fresh PFSMS data set (its mI is
then higher than a fully trained one's, so the evaluation has more rows; the rows per second
and the ratio are what compare). ``--profile`` adds a one-worker breakdown of where an
iteration's time goes (the network's ``decide`` against sensing, action and Python).
A measurement, not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from swarmcore.bench import bench_mlp
from swarmcore.engine import Episodes, run_batch, warm_up
from swarmcore.strategies import make
from swarmcore.world import World


def quick_network(path: Path, samples: int, steps: int) -> dict:
    from swarmcore.dataset import build_dataset
    from swarmcore.nets import TrainConfig
    from swarmcore.training import train

    t0 = time.perf_counter()
    data = build_dataset(samples, seed=12345, workers=2)
    t1 = time.perf_counter()
    res = train(data, TrainConfig(max_steps=steps, eval_every=max(steps // 5, 1)), out=path)
    return {
        "samples": samples,
        "dataset_seconds": round(t1 - t0, 1),
        "train_steps": steps,
        "train_seconds": round(time.perf_counter() - t1, 1),
        "ms_per_step": res.ms_per_step,
        "validation_error": round(res.validation_error, 4),
    }


def profile(weights: Path, episodes: int = 200, robots: int = 50) -> dict:
    """One worker: time in the network's decide against everything else in the loop."""
    strat = make("mlp", weights=weights)
    world = World(robots=robots)
    warm_up(strat, world)
    spent = [0.0]
    inner = strat.decide

    def timed(step):  # noqa: ANN001
        t0 = time.perf_counter()
        inner(step)
        spent[0] += time.perf_counter() - t0

    strat.decide = timed  # type: ignore[method-assign]
    eps = Episodes.grid(0, max(1, episodes // 25), min(25, episodes))
    t0 = time.perf_counter()
    iters, _ = run_batch(strat, world, eps, 0)
    total = time.perf_counter() - t0
    rows = int(iters.sum()) * robots
    return {
        "episodes": len(eps),
        "rows": rows,
        "decide_us_per_row": round(1e6 * spent[0] / rows, 3),
        "other_us_per_row": round(1e6 * (total - spent[0]) / rows, 3),
        "decide_share": round(spent[0] / total, 3),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--weights", type=Path, default=None)
    p.add_argument("--maps", type=int, default=40)
    p.add_argument("--runs-per-map", type=int, default=25)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--chunk", type=int, default=2048)
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--profile", action="store_true")
    p.add_argument("--train-samples", type=int, default=100_000)
    p.add_argument("--train-steps", type=int, default=5000)
    a = p.parse_args(argv)
    out: dict = {"loadavg_before": [round(x, 2) for x in os.getloadavg()]}
    with tempfile.TemporaryDirectory() as tmp:
        weights = a.weights
        if weights is None:
            weights = Path(tmp) / "quick.pt"
            out["quick_network"] = quick_network(weights, a.train_samples, a.train_steps)
        out["benchmark"] = bench_mlp(
            weights, maps=a.maps, runs_per_map=a.runs_per_map, workers=a.workers,
            chunk=a.chunk, repeats=a.repeats,
        )  # fmt: skip
        b = out["benchmark"]
        out["acceptance"] = {
            "evaluation_at_most_12_s": b["evaluation_seconds"] <= 12.0,
            "ratio_at_least_0.6": b["ratio"] >= 0.6,
        }
        if a.profile:
            out["profile_one_worker"] = profile(weights)
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
