"""A finished GFWA run of stage 2 continued for more generations: docs/evolution.md §3.9.

An experiment beside the workflow, not a stage of it: it asks what more generations would
give without paying again for the ones already run. The store keeps a run's last firework
(RNSE's output layer, float32) and its amplitudes (history.csv), not the optimiser's state.
GFWA's random stream feeds only the explosions (``sparks x d`` uniforms a generation; stage 2
has no bounds, so nothing is re-drawn), and under the resampled and raced protocols the
blocks of episodes follow from the generation's number. So the state after generation G is
rebuilt by drawing G explosions from a fresh generator and setting the firework, the
amplitude and the counters; from there the run asks what the longer run would have asked,
but for the firework's rounding to float32 on the way into the store (and the recorded
values, which under those protocols never decide anything). Writes the network every
``--every`` generations and one JSON line a generation.

    .venv/bin/python benchmarks/stage2_continue.py --run results/store/evolve/<key> \
        --generations 80 --out /tmp/continued --workers 2
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from swarmcore.gfwa import GFWA, run_budget
from swarmcore.learning import _Fitness, _race


def rebuild(
    spec: Mapping[str, Any],
    x0: np.ndarray,
    firework: np.ndarray,
    amplitudes: Sequence[float],
    value: float,
    done: int,
    generations: int,
) -> GFWA:
    """GFWA about to explode generation ``done + 1`` of a run of ``generations``.

    ``amplitudes[g]`` is the amplitude after generation g (history.csv's column), so the
    explosion of generation g + 1 drew uniforms in +-``amplitudes[g]``; ``value`` is the
    recorded best after generation ``done``, the firework's value.
    """
    protocol = spec.get("protocol", "fixed")
    race = _race(spec)
    budget = run_budget(protocol, generations, int(spec["sparks"]), **race)
    opt = GFWA(
        x0,
        budget=budget,
        amplitude=float(spec["amplitude"]),
        sparks=int(spec["sparks"]),
        sigma=float(spec["sigma"]),
        seed=int(spec["seed"]),
        protocol=protocol,
        **race,
    )
    for g in range(done):
        opt.rng.uniform(-amplitudes[g], amplitudes[g], size=(opt.sparks, opt.dim))
    opt.x = np.array(firework, dtype=np.float64)
    opt.amplitude = float(amplitudes[done])
    opt.generation, opt.evaluations = done, 1 + opt.per_generation * done
    # The firework's value decides only under "fixed", where the recorded best is exactly it;
    # under the others the firework is re-measured beside every challenger, and the value
    # (of the stored run's final re-measurement) starts a record only.
    opt.fx = float(value)
    opt.incumbent_sum, opt.incumbent_n = (float(value), 1) if protocol != "fixed" else (0.0, 0)
    opt.phase = "sparks"
    return opt


def run_to(opt: GFWA, f: Any, on_generation: Any = None) -> GFWA:
    """Run ``opt`` until its last generation has ended (its final re-measurement is not made)."""
    last = opt.generation
    while opt.phase not in ("final", "done"):
        opt.tell(f(opt.ask(), opt.block, opt.blocks))
        if opt.generation != last:
            last = opt.generation
            if on_generation is not None:
                on_generation(opt)
    return opt


def main() -> None:
    from swarmcore.nets import load_weights, save_weights
    from swarmcore.world import World

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", required=True, help="a GFWA run's folder: results/store/evolve/<key>")
    ap.add_argument("--generations", type=int, required=True, help="the longer run's generations")
    ap.add_argument("--out", required=True, help="a folder for the networks and the log")
    ap.add_argument("--every", type=int, default=10)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args()
    run = Path(a.run)
    prov = json.loads((run / "provenance.json").read_text())
    spec = prov["params"]
    if spec["optimiser"] != "gfwa":
        raise SystemExit(f"{run}: a {spec['optimiser']} run; only GFWA runs are continued")
    base = load_weights(next(iter(prov["inputs"])))
    hist = pd.read_csv(run / "history.csv")
    done = int(hist["generation"].iloc[-1])
    if a.generations <= done:
        raise SystemExit(f"--generations must exceed the run's {done}")
    opt = rebuild(spec, base.head(), load_weights(run / "weights.pt").head(),
                  hist["amplitude"].tolist(), float(hist["best"].iloc[-1]), done,
                  a.generations)  # fmt: skip
    fit = spec["fitness"]
    f = _Fitness(base, World(**spec["world"]), int(fit["maps"]), int(fit["runs_per_map"]),
                 int(fit["seed"]), a.workers)  # fmt: skip
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()

    def report(o: GFWA) -> None:
        r = o.history[-1]
        print(json.dumps({"generation": o.generation, "accepted": r["accepted"],
                          "amplitude": r["amplitude"], "challenger": r.get("challenger"),
                          "firework": r.get("firework"), "seconds": round(time.time() - t0)}),
              flush=True)  # fmt: skip
        if o.generation % a.every == 0 or o.generation == a.generations:
            save_weights(out / f"generation{o.generation}.pt", base.with_head(o.x))

    run_to(opt, f, report)


if __name__ == "__main__":
    main()
