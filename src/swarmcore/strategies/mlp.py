"""The learned strategy (paper §4.2-4.3: RNS, RNSE): the network of Fig. 4 decides for every robot.

Each iteration, the Table-1 features of all robots of all live episodes go through the network
in one batched forward pass (:class:`swarmcore.nets.Policy`: torch, float32, inference mode,
one thread per process, chunks of 2048 rows), normalised with the training split's statistics
stored in the weights file (Eq. 2). The heading output is wrapped into (-pi, pi] and the state
output rounded to the nearest of {-1, 0, 1} (DESIGN.md §4); the speed is the world's.

The weights are read when the strategy is made, so a bad file fails before any episode runs
(:class:`swarmcore.nets.WeightsError`, one line naming the file). The torch side is built
lazily in each process: :func:`swarmcore.engine.simulate` forks its workers after a warm-up
run, and a pickled strategy carries only numpy arrays.

torch is imported on first use, so that importing the strategies stays cheap.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ..world import ParameterError
from . import DIFFUSION, Strategy

if TYPE_CHECKING:
    from ..engine import Step
    from ..nets import Policy, Weights


@dataclass
class MLP(Strategy):
    """The network strategy. ``weights``: a weights file (or a :class:`~swarmcore.nets.Weights`)."""

    name: ClassVar[str] = "mlp"
    defaults: ClassVar[dict[str, Any]] = {"weights": None, "chunk": 2048, "threads": 1}
    initial_state: ClassVar[int] = DIFFUSION

    def __post_init__(self) -> None:
        super().__post_init__()
        from ..nets import Weights, load_weights

        w = self.params["weights"]
        if w is None:
            raise ParameterError("mlp: weights is required (a file written by swarmcore.nets)")
        self.weights: Weights = w if isinstance(w, Weights) else load_weights(w)
        if isinstance(w, Weights):
            self.params = {**self.params, "weights": "<in memory>"}
        threads = self.params["threads"]
        if not isinstance(threads, int) or threads < 1:
            raise ParameterError(f"threads={threads!r} is out of range (an integer >= 1)")
        self._policy: Policy | None = None

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_policy"] = None  # torch objects are rebuilt in the process that uses them
        return state

    def policy(self) -> Policy:
        import torch

        from ..nets import Policy

        threads = self.params["threads"]
        if torch.get_num_threads() != threads:  # also after numba reset it (numba#9387)
            torch.set_num_threads(threads)
        if self._policy is None:
            self._policy = Policy(self.weights, chunk=int(self.params["chunk"]))
        return self._policy

    def decide(self, step: Step) -> None:
        policy = self.policy()
        feat = step.feat
        n_ep, n_rob, n_feat = feat.shape
        if step.active.all():
            heading, state = policy.decide(feat.reshape(n_ep * n_rob, n_feat))
            step.heading[...] = heading.reshape(n_ep, n_rob)
            step.next_state[...] = state.reshape(n_ep, n_rob)
            step.speed[...] = step.world.speed
            return
        live = np.flatnonzero(step.active)
        heading, state = policy.decide(feat[live].reshape(len(live) * n_rob, n_feat))
        step.heading[live] = heading.reshape(len(live), n_rob)
        step.next_state[live] = state.reshape(len(live), n_rob)
        step.speed[live] = step.world.speed


# --- benchmark (DESIGN.md §9) --------------------------------------------------------------


def _bare_forward(args: tuple) -> float:
    """Seconds for ``rows`` rows through the network, ``batch`` rows per call, in this process."""
    weights, rows, batch, chunk = args
    import torch

    from ..nets import Policy

    torch.set_num_threads(1)
    policy = Policy(weights, chunk=chunk)
    g = np.random.default_rng(0)
    x = torch.from_numpy(g.standard_normal((batch, weights.mean.size)).astype(np.float32))
    x = x * torch.from_numpy(weights.std) + torch.from_numpy(weights.mean)  # data-like scale
    policy.forward(x[:chunk])  # warm
    t0 = time.perf_counter()
    done = 0
    while done < rows:
        n = min(batch, rows - done)
        policy.forward(x[:n])
        done += n
    return time.perf_counter() - t0


def benchmark(
    weights: str | os.PathLike | Weights,
    *,
    robots: int = 50,
    targets: int = 10,
    maps: int = 40,
    runs_per_map: int = 25,
    seed: int = 0,
    workers: int = 2,
    chunk: int = 2048,
    repeats: int = 1,
) -> dict[str, Any]:
    """One evaluation of the ``mlp`` strategy against a bare forward pass, in the same run.

    The evaluation is :func:`swarmcore.simulate` (``maps x runs_per_map`` episodes, workers
    forked after the warm-up); its robot rows are the robot-steps, one network row each. The
    bare pass pushes the same number of rows through the same :class:`~swarmcore.nets.Policy`
    in ``workers`` forked processes, in batches of the evaluation's first-iteration size per
    worker, timed the same way (fork included). ``ratio`` = evaluation rows/s over bare rows/s
    (DESIGN.md §9 asks >= 0.6, and <= 12 s for 1000 episodes at 50 robots / 10 targets).
    Best of ``repeats`` for both.
    """
    from ..engine import simulate
    from ..nets import load_weights

    w = weights if not isinstance(weights, str | os.PathLike) else load_weights(weights)
    evals = []
    for _ in range(repeats):
        res = simulate(
            "mlp", robots=robots, targets=targets, maps=maps, runs_per_map=runs_per_map,
            seed=seed, workers=workers, weights=w, chunk=chunk,
        )  # fmt: skip
        evals.append(res)
    best = min(evals, key=lambda r: r.seconds)
    rows = best.robot_steps
    n_proc = max(1, min(workers, best.episodes))
    batch = -(-best.episodes // n_proc) * robots
    per = [rows // n_proc + (1 if k < rows % n_proc else 0) for k in range(n_proc)]
    bare = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        if n_proc == 1:
            _bare_forward((w, per[0], batch, chunk))
        else:
            with ProcessPoolExecutor(n_proc, mp_context=get_context("fork")) as pool:
                list(pool.map(_bare_forward, [(w, r, batch, chunk) for r in per]))
        bare.append(time.perf_counter() - t0)
    bare_s = min(bare)
    return {
        "robots": robots,
        "targets": targets,
        "episodes": best.episodes,
        "workers": workers,
        "chunk": chunk,
        "mI": round(best.mI, 3),
        "censored": int(best.censored.sum()),
        "rows": rows,
        "evaluation_seconds": round(best.seconds, 3),
        "evaluation_rows_per_s": round(rows / best.seconds),
        "bare_forward_seconds": round(bare_s, 3),
        "bare_forward_rows_per_s": round(rows / bare_s),
        "ratio": round(bare_s / best.seconds, 3),
        "seconds_per_7_75M_rows": round(best.seconds * 7.75e6 / rows, 3),
        "torch_threads_per_process": 1,
        "loadavg": [round(x, 2) for x in os.getloadavg()],
    }
