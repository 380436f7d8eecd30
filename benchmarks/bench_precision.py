"""Would bfloat16 inference change the learned strategies' search? A measurement, not a test.

docs/performance.md §3.2 measured the network's forward pass 2-5 times faster in bfloat16 (this
machine's AMX units) than in float32, and asked for a check with real trained weights before
anyone adopts it. This script does that check for one weights file (RNS by default), with the
float32 :class:`~swarmcore.nets.Policy` as the reference:

1. decision agreement on feature rows recorded from a float32 evaluation (every 10th
   iteration of the first episodes): the heading difference (wrapped) and the share of rows
   whose rounded state differs;
2. the bare forward pass in both precisions, same rows, same chunks, one thread;
3. one 1000-episode evaluation at 50 robots / 10 targets in each precision, same episodes:
   mI, the two-sided rank-sum p-value between the two (docs/design.md §5), and the seconds.

In the bfloat16 variant the first layer (30 x 128, 3% of the multiply-adds, with Eq. 2's
normalisation folded in: large offsets that cancel) stays in float32; the three hidden layers
and the output layer run in bfloat16, their outputs widened back to float32 at the end.

``.venv/bin/python benchmarks/bench_precision.py [weights.pt] [episodes]``; with no weights
file (or an empty argument) the RNS of the default config's plan is used (build ``table3`` first).
"""

from __future__ import annotations

import json
import os
import sys
import time

import numpy as np
import torch

from swarmcore import nets
from swarmcore.engine import Episodes, run_batch, simulate
from swarmcore.stats import ranksum
from swarmcore.strategies import make
from swarmcore.world import World


class BF16Policy(nets.Policy):
    """:class:`~swarmcore.nets.Policy` with every layer after the first in bfloat16."""

    def __init__(self, weights: nets.Weights, chunk: int = 2048) -> None:
        super().__init__(weights, chunk)
        self.w_lo = [w.to(torch.bfloat16) for w in self.w[1:]]
        self.b_lo = [b.to(torch.bfloat16) for b in self.b[1:]]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        r = x.shape[0]
        out = torch.empty(r, self.width[-1])
        last = len(self.w) - 1
        act = torch.relu_ if self.activation == "relu" else torch.nn.functional.selu
        with torch.inference_mode(), nets.flush_denormals():  # as the float32 Policy
            for s in range(0, r, self.chunk):
                h = x[s : s + self.chunk]
                n = h.shape[0]
                if n == 1:
                    h = torch.cat([h, h])
                h = act(torch.addmm(self.b[0], h, self.w[0])).to(torch.bfloat16)
                for k, (w, b) in enumerate(zip(self.w_lo, self.b_lo, strict=True), start=1):
                    h = torch.addmm(b, h, w)
                    if k < last:
                        h = act(h)
                out[s : s + n] = h[:n].float()
        return out


def rns_weights() -> str:
    """The RNS weights of the default config's plan (the ``select`` artefact)."""
    import yaml

    from swarmcore.plan import plan as make_plan

    with open("config/config.yaml") as f:
        config = yaml.safe_load(f)
    plan = make_plan(config, repo=".")
    (sel,) = [a for a in plan.store if a.rule == "select"]
    return sel.path("weights")


def recorded_rows(weights: nets.Weights, episodes: int) -> np.ndarray:
    """Feature rows of a float32 evaluation: every 10th iteration of ``episodes`` episodes."""
    rows: list[np.ndarray] = []

    def record(step) -> None:  # noqa: ANN001
        if step.it % 10 == 1:
            rows.append(step.feat[step.active].reshape(-1, step.feat.shape[-1]).copy())

    strat = make("mlp", weights=weights)
    run_batch(strat, World(robots=50), Episodes.grid(0, max(1, episodes // 25), 25), 0, record)
    return np.concatenate(rows)


def agreement(weights: nets.Weights, rows: np.ndarray) -> dict:
    h32, s32 = nets.Policy(weights).decide(rows)
    h16, s16 = BF16Policy(weights).decide(rows)
    dh = np.abs(nets.wrap(h16 - h32))
    return {
        "rows": len(rows),
        "heading_diff_median_rad": float(np.median(dh)),
        "heading_diff_p99_rad": float(np.quantile(dh, 0.99)),
        "heading_diff_max_rad": float(dh.max()),
        "state_differs_share": float(np.mean(s16 != s32)),
    }


def bare(policy: nets.Policy, rows: np.ndarray, repeats: int = 3) -> float:
    x = torch.from_numpy(rows.astype(np.float32))
    policy.forward(x[:4096])
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        policy.forward(x)
        best = min(best, time.perf_counter() - t0)
    return len(rows) / best


def evaluation(weights: nets.Weights, low: bool, maps: int, runs: int) -> dict:
    original = nets.Policy
    if low:  # the mlp strategy builds its Policy in each (forked) worker from this name
        nets.Policy = BF16Policy  # type: ignore[misc]
    try:
        res = simulate("mlp", weights=weights, maps=maps, runs_per_map=runs, workers=2)
    finally:
        nets.Policy = original  # type: ignore[misc]
    return {"mI": res.mI, "dI": res.dI, "seconds": res.seconds, "iterations": res.iterations}


def main() -> None:
    torch.set_num_threads(1)
    path = sys.argv[1] if len(sys.argv) > 1 and sys.argv[1] else rns_weights()
    episodes = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
    w = nets.load_weights(path)
    rows = recorded_rows(w, min(episodes, 200))
    out: dict = {"weights": path, "agreement": agreement(w, rows)}
    out["bare_rows_per_s"] = {
        "float32": round(bare(nets.Policy(w), rows)),
        "bfloat16": round(bare(BF16Policy(w), rows)),
    }
    maps, runs = max(1, episodes // 25), min(25, episodes)
    e32 = evaluation(w, False, maps, runs)
    e16 = evaluation(w, True, maps, runs)
    out["evaluation"] = {
        "episodes": maps * runs,
        "float32": {k: round(v, 3) for k, v in e32.items() if k != "iterations"},
        "bfloat16": {k: round(v, 3) for k, v in e16.items() if k != "iterations"},
        "ranksum_p": round(ranksum(e16["iterations"], e32["iterations"]).pvalue, 4),
        "episodes_equal": int(np.sum(e16["iterations"] == e32["iterations"])),
    }
    out["loadavg"] = [round(x, 2) for x in os.getloadavg()]
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
