"""Evolved networks against RNS on held-out maps: the comparison of docs/evolution.md §3.6.

An experiment beside the workflow, not a stage of it. Table 4's 50-robot cell (seed 0, maps
0-39) holds the episodes RNS was chosen on (Table 3's cells), so it flatters RNS against any
network evolved from it. This script simulates RNS and each named network on 40 maps x 25 runs
of each set given (``--sets SEED:FIRST_MAP``; 0:5000 in §3.6, maps no stage chose anything
on), at each population given, and prints the change, the two-sided rank-sum p (the report's
test, :func:`swarmcore.stats.ranksum`) and the paired difference with its standard error
clustered by map. With ``--power B`` it then estimates, by B resamples of 40 of all the maps
measured (their RNS and network episodes together), how often one set of 1000 fresh
episodes would show the network at least ``--threshold`` below RNS with p below ``--alpha``
(the acceptance of docs/evolution.md §3.9).

    .venv/bin/python benchmarks/stage2_heldout.py --rns results/store/select/<key>/weights.pt \
        --network raced=/tmp/raced/weights.pt --robots 50 --sets 4:0 5:0 --power 4000 --workers 2
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from swarmcore.engine import Episodes, run_episodes
from swarmcore.nets import load_weights
from swarmcore.stats import ranksum
from swarmcore.strategies import make
from swarmcore.world import World

#: The sweeps' world at each population (config/config.yaml's defaults, no obstacles).
WORLD = {"targets": 10, "collect": 10, "obstacles": 0, "max_iters": 3000, "grid_spacing": 5.0}
MAPS, RUNS = 40, 25


def _iterations(weights_path: str, robots: int, episodes: Episodes, seed: int, workers: int):
    strategy = make("mlp", weights=load_weights(weights_path))
    world = World(robots=robots, **WORLD)
    return run_episodes(strategy, world, episodes, seed, workers)[0].astype(np.float64)


def acceptance_power(
    rns: np.ndarray,
    net: np.ndarray,
    *,
    resamples: int,
    threshold: float,
    alpha: float,
    seed: int = 0,
) -> dict[str, float]:
    """Cluster bootstrap of one fresh set of ``MAPS`` maps x ``RUNS`` runs.

    ``rns`` and ``net`` are (maps, RUNS) arrays of the same episodes. Each resample draws
    ``MAPS`` maps with replacement and tests the network against RNS there; returned are the
    shares of resamples with the network at least ``threshold`` below RNS, with p below
    ``alpha``, and with both.
    """
    rng = np.random.default_rng(seed)
    below = significant = both = 0
    for _ in range(resamples):
        m = rng.integers(0, rns.shape[0], MAPS)
        a, b = rns[m].ravel(), net[m].ravel()
        is_below = b.mean() <= (1.0 - threshold) * a.mean()
        is_significant = ranksum(b, a).pvalue < alpha
        below += is_below
        significant += is_significant
        both += is_below and is_significant
    return {"below": below / resamples, "significant": significant / resamples,
            "both": both / resamples}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rns", required=True, help="RNS's weights (the select stage's)")
    ap.add_argument("--network", action="append", required=True, metavar="NAME=WEIGHTS")
    ap.add_argument("--robots", type=int, nargs="+", default=[25, 50, 75, 100, 125, 150, 175, 200])
    ap.add_argument("--sets", nargs="+", default=["0:5000"], metavar="SEED:FIRST_MAP",
                    help="sets of 40 maps: a seed and the first map")  # fmt: skip
    ap.add_argument("--power", type=int, default=0, metavar="B", help="resamples (0: none)")
    ap.add_argument("--threshold", type=float, default=0.02)
    ap.add_argument("--alpha", type=float, default=0.01)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args()
    networks = dict(item.split("=", 1) for item in a.network)
    sets = [tuple(int(v) for v in item.split(":")) for item in a.sets]
    for robots in a.robots:
        measured: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {n: [] for n in networks}
        for seed, first_map in sets:
            episodes = Episodes.grid(seed, MAPS, RUNS, first_map)
            rns = _iterations(a.rns, robots, episodes, seed, a.workers)
            for name, path in networks.items():
                net = _iterations(path, robots, episodes, seed, a.workers)
                measured[name].append((rns, net))
                d = net - rns
                row = {
                    "robots": robots, "seed": seed, "first_map": first_map, "network": name,
                    "mI": net.mean(), "rns_mI": rns.mean(), "change": net.mean() / rns.mean() - 1.0,
                    "ranksum_p": ranksum(net, rns).pvalue, "paired": d.mean(),
                    "paired_se": d.reshape(MAPS, RUNS).mean(axis=1).std(ddof=1) / np.sqrt(MAPS),
                }  # fmt: skip
                print(json.dumps(row), flush=True)
        for name, pairs in measured.items():
            if a.power:
                rns = np.concatenate([r.reshape(MAPS, RUNS) for r, _ in pairs])
                net = np.concatenate([n.reshape(MAPS, RUNS) for _, n in pairs])
                power = acceptance_power(rns, net, resamples=a.power, threshold=a.threshold,
                                         alpha=a.alpha)  # fmt: skip
                print(json.dumps({"robots": robots, "network": name, "maps": len(rns),
                                  "pooled_change": net.mean() / rns.mean() - 1.0,
                                  "threshold": a.threshold, "alpha": a.alpha, **power}),
                      flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
