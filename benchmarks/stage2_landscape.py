"""How much do GFWA's sparks really differ from RNS? The landscape stage 2 searches, measured.

An experiment beside the workflow (docs/evolution.md §3.6), not a stage of it. For each
amplitude A, ``--sparks`` sparks are drawn as GFWA draws them (every coordinate of RNS's
258-value head offset uniformly in [-A, A], :meth:`swarmcore.gfwa.GFWA.ask` of a fresh
optimiser with that amplitude and seed 0), and each spark, like RNS, is simulated on the same
``--maps x --runs`` episodes of the fitness seed from map 200 000 on (maps no other stage or
experiment uses). Each spark's paired difference to RNS (spark minus RNS, episode by episode)
is a measurement of its true effect with a standard error; across the sparks of one amplitude
the spread of those differences, less their noise, is the spread of the true effects, the
quantity that decides whether choosing among sparks can find a gain at all. GFWA's guiding
spark is then built from the accurately measured sparks (the guide GFWA would build if its
fitness had no noise) and measured on the same episodes.

With ``--antithetic``, each spark's offset u is also measured with its sign reversed, RNS - u
(the sparks' own random stream is untouched): half the difference of the two is the slope of
the landscape along u (the curvature cancels), half their sum less RNS's value its curvature
(the slope cancels). The slopes' spread over random directions measures the gradient's norm,
which random sparks project onto only by about 1 / sqrt(258).

Finally the best candidate of all, and RNS, are simulated on the 50-robot cell's 1000 episodes
(seed 0, 40 maps x 25 runs, Table 4's): the winner's curse of choosing on the probe's own
episodes, measured.

Resumable: every candidate's per-episode iterations go to ``OUT/<name>.npy`` as it is measured.

    .venv/bin/python benchmarks/stage2_landscape.py \
        --weights results/store/select/<key>/weights.pt --out /tmp/landscape --workers 2
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from scipy.stats import ranksums, wilcoxon

from swarmcore.engine import Episodes, run_episodes
from swarmcore.gfwa import GFWA, guiding_vector
from swarmcore.nets import Weights, load_weights
from swarmcore.strategies import make
from swarmcore.world import World

#: The fitness seed of config/config.yaml's evolve.fitness; the probe's maps start far beyond
#: those of stage 2's blocks (maps 0 on) and stage2_confirm.py's confirmations (100 000 on).
FITNESS_SEED, FIRST_MAP = 2, 200_000
WORLD = {"robots": 50, "targets": 10, "collect": 10, "obstacles": 0, "max_iters": 3000,
         "grid_spacing": 5.0}  # fmt: skip


def _measure(out: Path, name: str, weights: Weights, episodes: Episodes, seed: int,
             workers: int) -> np.ndarray:  # fmt: skip
    path = out / f"{name}.npy"
    if path.exists():
        return np.load(path)
    iters = run_episodes(make("mlp", weights=weights), World(**WORLD), episodes, seed, workers)[0]
    np.save(path, iters.astype(np.float64))
    return np.load(path)


def _paired(a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    d = a - b
    return {"diff": float(d.mean()), "se": float(d.std(ddof=1) / np.sqrt(d.size))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--weights", required=True, help="RNS's weights (the select stage's)")
    ap.add_argument("--amplitudes", type=float, nargs="+", default=[0.003, 0.01])
    ap.add_argument("--sparks", type=int, default=8)
    ap.add_argument("--maps", type=int, default=40)
    ap.add_argument("--runs", type=int, default=25)
    ap.add_argument("--antithetic", action="store_true", help="also measure RNS - u")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    base = load_weights(a.weights)
    x0 = base.head()
    probe = Episodes.grid(FITNESS_SEED, a.maps, a.runs, FIRST_MAP)

    def measure(name: str, x: np.ndarray) -> np.ndarray:
        return _measure(a.out, name, base.with_head(x), probe, FITNESS_SEED, a.workers)

    rns = measure("rns", x0)
    rows, candidates = [], {"rns": (x0, rns)}
    for amp in a.amplitudes:
        opt = GFWA(x0, budget=2 + a.sparks, amplitude=amp, sparks=a.sparks, seed=0)
        opt.ask()  # x0, measured above
        opt.tell(np.array([rns.mean()]))
        sparks = opt.ask()
        per = [measure(f"a{amp:g}-s{i}", x) for i, x in enumerate(sparks)]
        values = np.array([p.mean() for p in per])
        guide = x0 + guiding_vector(sparks, values, sigma=0.2)
        per_guide = measure(f"a{amp:g}-guide", guide)
        diffs = [_paired(p, rns) for p in per]
        d = np.array([q["diff"] for q in diffs])
        noise = float(np.mean([q["se"] ** 2 for q in diffs]))
        row = {
            "amplitude": amp, "sparks": [round(v, 3) for v in d],
            "mean_effect": float(d.mean()), "spread_observed": float(d.std(ddof=1)),
            "noise_se": float(np.sqrt(noise)),
            "spread_true": float(np.sqrt(max(0.0, d.var(ddof=1) - noise))),
            "best": float(d.min()), "guide": _paired(per_guide, rns),
            "step_norm": float(np.linalg.norm(sparks - x0, axis=1).mean()),
            "guide_norm": float(np.linalg.norm(guide - x0)),
        }  # fmt: skip
        if a.antithetic:
            per_minus = [measure(f"a{amp:g}-m{i}", 2 * x0 - x) for i, x in enumerate(sparks)]
            pairs = list(zip(per, per_minus, strict=True))
            slope = np.array([(p - m).mean() / 2 for p, m in pairs])
            curve = np.array([((p + m) / 2 - rns).mean() for p, m in pairs])
            slope_noise = float(np.mean([((p - m) / 2).var(ddof=1) / p.size for p, m in pairs]))
            row.update(
                slopes=[round(v, 3) for v in slope], curvatures=[round(v, 3) for v in curve],
                slope_rms=float(np.sqrt(np.mean(slope**2))), slope_se=float(np.sqrt(slope_noise)),
                slope_rms_true=float(np.sqrt(max(0.0, np.mean(slope**2) - slope_noise))),
                curvature_mean=float(curve.mean()),
            )  # fmt: skip
            for i, x in enumerate(sparks):
                candidates[f"a{amp:g}-m{i}"] = (2 * x0 - x, per_minus[i])
        rows.append(row)
        print(json.dumps(row), flush=True)
        for i, x in enumerate(sparks):
            candidates[f"a{amp:g}-s{i}"] = (x, per[i])
        candidates[f"a{amp:g}-guide"] = (guide, per_guide)
    best = min(candidates, key=lambda k: candidates[k][1].mean())
    sweep = Episodes.grid(0, 40, 25, 0)
    rns_sweep = _measure(a.out, "sweep-rns", base, sweep, 0, a.workers)
    best_sweep = _measure(a.out, f"sweep-{best}", base.with_head(candidates[best][0]), sweep, 0,
                          a.workers)  # fmt: skip
    summary = {
        "probe_episodes": len(probe), "rns_probe_mI": float(rns.mean()), "amplitudes": rows,
        "best": best, "best_on_probe": _paired(candidates[best][1], rns),
        "sweep_rns_mI": float(rns_sweep.mean()), "sweep_best_mI": float(best_sweep.mean()),
        "sweep_paired": _paired(best_sweep, rns_sweep),
        "sweep_ranksum_p": float(ranksums(best_sweep, rns_sweep).pvalue),
        "sweep_signed_rank_p": float(wilcoxon(best_sweep, rns_sweep).pvalue),
    }  # fmt: skip
    (a.out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
