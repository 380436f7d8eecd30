"""The least wall time this machine needs for what a config's build computes (docs/design.md §6).

The default scale's build has a 60-minute budget on the 2-core machine. This script asks
whether any implementation could meet it here: it counts the work the build's artefacts
actually did (read from the store of a finished build: every cell's episodes, every
training's steps, every evolution's evaluations) and divides it by the fastest rate this
machine reaches for that kind of work, measured in the same run with both cores busy:

* a network row (one robot, one iteration of a learned strategy): a bare float32 forward
  pass of Fig. 4's network through :class:`swarmcore.nets.Policy` in two forked processes,
  one thread each (the simulation around it is not counted, so a learned cell's figure is
  a floor);
* a training step (batch 500): counted as three forward rows per sample (the forward pass
  and a backward pass of twice its multiply-adds) at the forward rate above, so Adam,
  dropout and the small batch's inefficiency are left out; only the supervised steps are
  counted (the SAE phases train one layer at a time). The rate of this project's own
  training step (two processes at once) is printed beside it, not added;
* a robot-step of a hand-written strategy: ``swarmcore bench``'s rate with 2 workers, the
  highest of a 25-robot / 1-target world and the 50-robot / 10-target one (a robot-step is
  cheapest with few neighbours and few targets), so again a floor for every cell.

The data set (PFSMS episodes) and the tables, figures and report are not counted; they
only add to the total. Rows of an evolution are counted at each generation's recorded best
mean (every candidate's mean is at least the best so far), its re-measurements at their
recorded means. The figure is a lower bound of the wall time on this machine, not a
prediction: real jobs pay sensing, Python and idle cores on top.

    .venv/bin/python benchmarks/budget_floor.py [--config config/config.yaml] [--repeats 2]

Run it after ``snakemake --cores 2 all`` (it reads results/store) on an otherwise idle
machine. A measurement, not a test.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np
import yaml

from swarmcore.bench import bare_forward, bench_strategy
from swarmcore.nets import LAYERS, load_weights
from swarmcore.plan import plan
from swarmcore.plan.stages import code_stage
from swarmcore.recipe import TrainConfig, parse_net_type

BATCH = TrainConfig().batch  # §4.2.3's batch


def _rows_of(csv_path: Path, robots: int) -> int:
    with open(csv_path, newline="") as fh:
        return sum(int(r["iterations"]) for r in csv.DictReader(fh)) * robots


def count_work(config: dict, repo: Path) -> dict:
    """Network rows, training steps and hand-written robot-steps of a finished build."""
    p = plan(config, repo=repo)
    hand: Counter[str] = Counter()
    work = {"cell_rows": 0, "evolve_rows": 0, "eval_rows": 0, "train_steps": 0, "missing": 0}
    for a in p.store:
        out = repo / a.path()
        if a.rule in {"cell", "evolve", "train"} and not out.exists():
            work["missing"] += 1
            continue
        if a.rule == "cell":
            rows = _rows_of(out, a.params["world"]["robots"])
            if code_stage("cell", a.params) == "cell/mlp":  # RNS, RNSE, Table 3
                work["cell_rows"] += rows
            else:
                hand[a.params["strategy"]] += rows
        elif a.rule == "train":
            t = json.loads(out.with_name("training.json").read_text())
            cfg = a.params
            _, sae = parse_net_type(t["net_type"])
            supervised = t["steps"] - (len(LAYERS) - 2) * cfg["sae_steps"] * sae
            work["train_steps"] += supervised
            # the validation error every eval_every steps, and the three splits at the end
            summary = json.loads((repo / a.inputs["dataset"].path("summary")).read_text())
            n_val = summary["samples_per_split"][1]
            work["eval_rows"] += supervised // cfg["eval_every"] * n_val + summary["samples"]
        elif a.rule == "evolve":
            robots = a.params["world"]["robots"]
            fit = a.params["fitness"]
            rem = a.params["remeasure"]
            with open(out.with_name("history.csv"), newline="") as fh:
                hist = list(csv.DictReader(fh))
            done = 0
            eps = rem["maps"] * rem["runs_per_map"]
            for r in hist:
                new = int(r["evaluations"]) - done
                done = int(r["evaluations"])
                work["evolve_rows"] += (
                    new * fit["maps"] * fit["runs_per_map"] * robots * float(r["best"])
                )
                if r["fresh_mI"]:
                    work["evolve_rows"] += eps * robots * float(r["fresh_mI"])
    work["hand_robot_steps"] = dict(hand)
    work["select_weights"] = str(repo / p.store.get("select", p.store.keys("select")[0]).path())
    return work


def _train_steps(args: tuple) -> float:
    """Seconds for ``steps`` training steps of a ReLU network, batch 500, one thread."""
    steps, seed = args
    import torch

    from swarmcore.nets import FNN

    torch.set_num_threads(1)
    torch.manual_seed(seed)
    net = FNN("relu")
    net.dropout.rng = np.random.Generator(np.random.PCG64(seed))
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, fused=True)
    x = torch.randn(100_000, LAYERS[0])
    y = torch.randn(100_000, LAYERS[-1])
    gen = torch.Generator().manual_seed(seed)
    net.train()

    def step() -> None:
        idx = torch.randint(x.shape[0], (BATCH,), generator=gen)
        loss = ((net(x[idx]) - y[idx]) ** 2).mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    for _ in range(20):
        step()
    t0 = time.perf_counter()
    for _ in range(steps):
        step()
    return time.perf_counter() - t0


def _pair(fn, args: list[tuple], repeats: int) -> float:  # noqa: ANN001
    """Best wall time of running ``fn`` on each of ``args`` in forked processes at once."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        with ProcessPoolExecutor(len(args), mp_context=get_context("fork")) as pool:
            list(pool.map(fn, args))
        best = min(best, time.perf_counter() - t0)
    return best


def measure_rates(weights_path: str, strategies: list[str], repeats: int) -> dict:
    w = load_weights(weights_path)
    rows = 1_000_000  # per process
    fwd = _pair(bare_forward, [(w, rows, 25_000, 2048)] * 2, repeats)
    steps = 400  # per process
    trn = _pair(_train_steps, [(steps, 0), (steps, 1)], repeats)
    sim = {}
    for name in strategies:
        runs = [
            bench_strategy(name, robots=r, targets=t, maps=8, repeats=repeats)
            for r, t in ((25, 1), (50, 10))
        ]
        sim[name] = max(b["robot_steps_per_s"] for b in runs)
    return {
        "forward_rows_per_s": round(2 * rows / fwd),
        "train_steps_per_s": round(2 * steps / trn, 2),
        "robot_steps_per_s": sim,
    }


def floors(work: dict, rates: dict) -> dict[str, float]:
    """Seconds per stage at the measured rates."""
    fwd = rates["forward_rows_per_s"]
    hand = work["hand_robot_steps"]
    return {
        "cells, learned strategies (forward only)": work["cell_rows"] / fwd,
        "cells, hand-written strategies": sum(
            n / rates["robot_steps_per_s"][s] for s, n in hand.items()
        ),
        "trainings (3 forward rows per sample + validation)": (
            3 * BATCH * work["train_steps"] + work["eval_rows"]
        )
        / fwd,
        "evolutions (forward only)": work["evolve_rows"] / fwd,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--budget-min", type=float, default=60.0)
    args = ap.parse_args(argv)
    repo = Path.cwd()
    config = yaml.safe_load(Path(args.config).read_text())
    work = count_work(config, repo)
    if work["missing"]:
        print(f"{work['missing']} cell/train/evolve artefacts not built: run the build first")
        return 2
    before = [round(v, 2) for v in os.getloadavg()]
    rates = measure_rates(
        work.pop("select_weights"), sorted(work["hand_robot_steps"]), args.repeats
    )
    fl = floors(work, rates)
    total = sum(fl.values())
    cells = sum(v for k, v in fl.items() if k.startswith("cells"))
    print(json.dumps({"loadavg_before": before, "work": work, "rates": rates}, indent=1))
    for k, v in fl.items():
        print(f"{k:52s} {v / 60:7.1f} min")
    print(f"{'total floor':52s} {total / 60:7.1f} min (budget {args.budget_min:g})")
    print(f"{'of which the sweep cells (1000 episodes each)':52s} {cells / 60:7.1f} min")
    own = work["train_steps"] / rates["train_steps_per_s"] / 60
    print(f"{'(trainings at our own training step rate':52s} {own:7.1f} min, not added)")
    return 0 if total <= 60 * args.budget_min else 1


if __name__ == "__main__":
    sys.exit(main())
