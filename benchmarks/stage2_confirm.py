"""Stage 2 with large confirmations: does a reliable acceptance make RNSE better than RNS?

An experiment beside the workflow (docs/evolution.md §3.5), not a stage of it. GFWA runs
under the "resampled" protocol as ``evolve`` does (:class:`swarmcore.gfwa.GFWA`, the
default's 11 sparks, amplitude 0.003, sigma 0.2, seed 0), with one change: the challenger's
paired confirmation beside the firework, and the final firework's re-measurement, are on
``--confirm-maps x --confirm-runs`` episodes instead of the sparks' 10 x 5. The sparks and
the guide stay on blocks of 10 maps x 5 runs of the fitness seed (block b: maps 10 b ...);
confirmation k is on the fitness seed's maps from ``100000 + k * confirm_maps`` on, so no
episode is measured twice and none is the sweeps' (seed 0). Each confirmation's paired
difference (challenger minus firework) is logged with its standard error.

At the end RNS and the final firework are simulated on the 50-robot cell's 1000 episodes
(seed 0, 40 maps x 25 runs, the episodes of Table 4's 50-robot cell) and compared: the
rank-sum test of the issue, and the paired difference.

Resumable: ``OUT/state.json`` (the optimiser's state) after every measurement, ``OUT/log.jsonl``
one line per measurement; a rerun with the same arguments goes on from the state.

    .venv/bin/python benchmarks/stage2_confirm.py --weights results/store/select/<key>/weights.pt \
        --confirm-maps 140 --confirm-runs 25 --generations 20 --out /tmp/confirm --workers 2
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from scipy.stats import ranksums, wilcoxon

from swarmcore.engine import Episodes, run_episodes, simulate
from swarmcore.gfwa import GFWA
from swarmcore.nets import load_weights
from swarmcore.strategies import make
from swarmcore.world import World

#: The fitness seed of config/config.yaml's evolve.fitness, and its sparks' block size.
FITNESS_SEED, SPARK_MAPS, SPARK_RUNS = 2, 10, 5
#: Where the confirmation blocks start, far beyond any map the sparks' blocks reach.
CONFIRM_FIRST_MAP = 100_000
WORLD = {"robots": 50, "targets": 10, "collect": 10, "obstacles": 0, "max_iters": 3000,
         "grid_spacing": 5.0}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--weights", required=True, help="RNS's weights (the select stage's)")
    ap.add_argument("--confirm-maps", type=int, default=140)
    ap.add_argument("--confirm-runs", type=int, default=25)
    ap.add_argument("--generations", type=int, default=20)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args()
    base = load_weights(a.weights)
    world = World(**WORLD)
    a.out.mkdir(parents=True, exist_ok=True)
    state_file, log_file = a.out / "state.json", a.out / "log.jsonl"
    # the resampled protocol's budget: x0, sparks + 3 a generation, the final re-measurement
    opt = GFWA(base.head(), budget=2 + a.generations * 14, amplitude=0.003, sparks=11,
               sigma=0.2, seed=0, protocol="resampled")  # fmt: skip
    if state_file.exists():
        opt = GFWA.from_state(json.loads(state_file.read_text()))
        print(f"resumed: {opt.generation} generations done", flush=True)
    t0 = time.time()
    while not opt.done:
        X = opt.ask()
        phase, g = opt.phase, opt.generation + 1
        if phase in ("confirm", "final"):
            k = g if phase == "confirm" else a.generations + 1
            first = CONFIRM_FIRST_MAP + k * a.confirm_maps
            episodes = Episodes.grid(FITNESS_SEED, a.confirm_maps, a.confirm_runs, first)
        else:
            first = opt.block * SPARK_MAPS
            episodes = Episodes.grid(FITNESS_SEED, SPARK_MAPS, SPARK_RUNS, first)
        per = [
            run_episodes(make("mlp", weights=base.with_head(x)), world, episodes, FITNESS_SEED,
                         a.workers)[0].astype(np.float64)
            for x in X
        ]  # fmt: skip
        y = np.array([p.mean() for p in per])
        rec = {"generation": g, "phase": phase, "episodes": len(episodes), "values": y.tolist(),
               "seconds": round(time.time() - t0, 1)}  # fmt: skip
        if phase == "confirm":
            d = per[0] - per[1]
            rec.update(diff=float(d.mean()), se=float(d.std(ddof=1) / np.sqrt(d.size)))
        opt.tell(y)
        state_file.write_text(json.dumps(opt.state_dict()))
        with log_file.open("a") as fh:
            fh.write(json.dumps(rec) + "\n")
        print(json.dumps(rec | {"amplitude": opt.amplitude}), flush=True)
    res = {}
    for name, x in (("rns", base.head()), ("final", opt.x)):
        r = simulate("mlp", weights=base.with_head(x), world=world, maps=40, runs_per_map=25,
                     seed=0, workers=a.workers)  # fmt: skip
        res[name] = r.iterations.astype(np.float64)
        print(f"{name}: mI {r.mI:.3f}", flush=True)
    rns, final = res["rns"], res["final"]
    d = final - rns
    summary = {
        "rns_mI": float(rns.mean()), "final_mI": float(final.mean()),
        "change": float(final.mean() / rns.mean() - 1.0),
        "ranksum_p": float(ranksums(final, rns).pvalue),
        "paired_diff": float(d.mean()), "paired_se": float(d.std(ddof=1) / np.sqrt(d.size)),
        "signed_rank_p": float(wilcoxon(final, rns).pvalue),
    }  # fmt: skip
    np.save(a.out / "final_head.npy", opt.x)
    (a.out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
