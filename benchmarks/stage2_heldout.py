"""Evolved networks against RNS on held-out maps: the comparison of docs/evolution.md §3.6.

An experiment beside the workflow, not a stage of it. Table 4's 50-robot cell (seed 0, maps
0-39) holds the episodes RNS was chosen on (Table 3's cells), so it flatters RNS against any
network evolved from it. This script simulates RNS and each named network on 40 maps x 25 runs
of the sweeps' seed from ``--first-map`` on (5000 in §3.6: maps no stage chose anything on), at
each population given, and prints the change, the two-sided rank-sum p and the paired
difference with its standard error clustered by map.

    .venv/bin/python benchmarks/stage2_heldout.py --rns results/store/select/<key>/weights.pt \
        --network raced=/tmp/raced/weights.pt --robots 50 --workers 2
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from scipy.stats import ranksums

from swarmcore.engine import Episodes, run_episodes
from swarmcore.nets import load_weights
from swarmcore.strategies import make
from swarmcore.world import World

#: The sweeps' world at each population (config/config.yaml's defaults, no obstacles).
WORLD = {"targets": 10, "collect": 10, "obstacles": 0, "max_iters": 3000, "grid_spacing": 5.0}
MAPS, RUNS = 40, 25


def _iterations(weights_path: str, robots: int, episodes: Episodes, seed: int, workers: int):
    strategy = make("mlp", weights=load_weights(weights_path))
    world = World(robots=robots, **WORLD)
    return run_episodes(strategy, world, episodes, seed, workers)[0].astype(np.float64)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rns", required=True, help="RNS's weights (the select stage's)")
    ap.add_argument("--network", action="append", required=True, metavar="NAME=WEIGHTS")
    ap.add_argument("--robots", type=int, nargs="+", default=[25, 50, 75, 100, 125, 150, 175, 200])
    ap.add_argument("--seed", type=int, default=0, help="the sweeps' seed")
    ap.add_argument("--first-map", type=int, default=5000)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args()
    networks = dict(item.split("=", 1) for item in a.network)
    episodes = Episodes.grid(a.seed, MAPS, RUNS, a.first_map)
    for robots in a.robots:
        rns = _iterations(a.rns, robots, episodes, a.seed, a.workers)
        for name, path in networks.items():
            net = _iterations(path, robots, episodes, a.seed, a.workers)
            d = net - rns
            row = {
                "robots": robots, "network": name, "mI": net.mean(), "rns_mI": rns.mean(),
                "change": net.mean() / rns.mean() - 1.0,
                "ranksum_p": float(ranksums(net, rns).pvalue), "paired": d.mean(),
                "paired_se": d.reshape(MAPS, RUNS).mean(axis=1).std(ddof=1) / np.sqrt(MAPS),
            }  # fmt: skip
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
