"""The behavioural data set of stage 1 (paper §4.2.1): PFSMS's decisions, sampled and balanced.

The target strategy runs on fresh maps and, per sample, the (features, action) pair of one
robot at one iteration is recorded: the 30 features of Table 1 (float32), the next heading in
(-pi, pi] (float32) and the next state (int8), with the map, run, iteration and robot it came
from. Then, as in the paper:

* **sampling** (§4.2.1): map seed, robot index 0..N-1 and iteration 1..199 uniform. Every
  episode runs on a map of its own (the paper's map seed is uniform in [0, 1), so two samples
  share a map only by chance), and for each episode ``per_episode`` distinct (iteration, robot)
  pairs are drawn uniformly in advance from a generator keyed by (seed, map, run). An episode
  that ends before a drawn iteration simply yields fewer samples, as the paper's would.
* **balancing** (§4.2.1): the "search samples" (state -1, dim 0, and fitness > 0, dim 19) are
  raised from their raw share to ``share`` (the paper: from about 1/5 to about 1/2). The paper
  does not say how. ``balance="subsample"`` (default) keeps a uniform random subset of each
  kind, so no sample appears twice; ``"oversample"`` keeps every search sample, repeated as
  evenly as possible, and needs several times fewer episodes. Both keep exactly
  ``round(samples * share)`` search samples.
* **split** 3:1:1 by map (§4.2.1): a map's samples all go to one split, so the validation and
  test errors measure generalisation to unseen maps.
* **normalisation** (Eq. 2): per-dimension mean and standard deviation of the training split
  only, stored with the data; the stored features are the raw ones.

Generation is deterministic and does not depend on the number of workers: episodes are
simulated in fixed tasks of consecutive maps, tasks are consumed in order, and generation
stops after the first prefix of tasks that holds enough samples of both kinds. Which samples
are kept is decided by a uniform priority drawn with each sample (the ``n`` smallest
priorities of a kind are a uniform random subset of it), so memory stays at about the size of
the balanced set while the raw pool grows.
"""

from __future__ import annotations

import contextlib
import time
from collections import deque
from collections.abc import Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, replace
from multiprocessing import get_context
from typing import Any, Literal

import numpy as np

from . import rng
from .data import TARGET_STRATEGY, Dataset, Samples, is_search_sample, normalisation
from .engine import Episodes, run_batch, warm_up
from .errors import ParameterError
from .strategies import make
from .strategies.base import Step, Strategy
from .world import World

#: Labels of the seed tree (:mod:`swarmcore.rng`) used here; the world uses 0 (maps), 1 (runs).
SAMPLE_LABEL = 20  # per episode: the (iteration, robot) pairs and their priorities
SPLIT_LABEL = 21  # the permutation of maps into splits

#: The float32 just below pi: headings are stored in (-pi, pi] also after rounding to float32.
_PI32 = np.nextafter(np.float32(np.pi), np.float32(0.0))

Balance = Literal["subsample", "oversample"]


# --- sampling and recording ----------------------------------------------------------------


def sample_plan(
    seed: int,
    maps: np.ndarray,
    runs: np.ndarray,
    *,
    robots: int,
    per_episode: int,
    max_iteration: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per episode, ``per_episode`` distinct (iteration, robot) pairs drawn uniformly (§4.2.1).

    Returns (episode row, iteration in 1..max_iteration, robot in 0..robots-1, priority in
    [0, 1)), sorted by iteration. Each episode's draws depend on (seed, map, run) only.
    """
    cells = max_iteration * robots
    if not 1 <= per_episode <= cells:
        raise ParameterError(f"per_episode={per_episode} is out of range (1..{cells})")
    n = len(maps)
    rows = np.repeat(np.arange(n), per_episode)
    its = np.empty(n * per_episode, np.int64)
    robs = np.empty(n * per_episode, np.int64)
    prio = np.empty(n * per_episode)
    for e in range(n):
        g = rng.stream(seed, SAMPLE_LABEL, int(maps[e]), int(runs[e]))
        cell = g.choice(cells, size=per_episode, replace=False)
        sl = slice(e * per_episode, (e + 1) * per_episode)
        its[sl] = 1 + cell // robots
        robs[sl] = cell % robots
        prio[sl] = g.random(per_episode)
    order = np.argsort(its, kind="stable")
    return rows[order], its[order], robs[order], prio[order]


class _Recorder:
    """An engine recorder that copies the planned (episode, iteration, robot) rows."""

    def __init__(
        self, n_ep: int, rows: np.ndarray, its: np.ndarray, robs: np.ndarray, max_iteration: int
    ):
        self.rows, self.robs = rows, robs
        self.bounds = np.searchsorted(its, np.arange(1, max_iteration + 2))  # it -> [lo, hi)
        self.max_iteration = max_iteration
        self.n_ep = n_ep
        self.taken: list[np.ndarray] = []  # indices into the plan
        self.feat: list[np.ndarray] = []
        self.heading: list[np.ndarray] = []
        self.state: list[np.ndarray] = []

    def __call__(self, step: Step) -> None:
        if step.it > self.max_iteration:
            return
        lo, hi = self.bounds[step.it - 1], self.bounds[step.it]
        if lo == hi:
            return
        live = np.full(self.n_ep, -1, np.int64)  # batch row -> index in the live arrays
        live[step.episode] = np.arange(len(step.episode))
        pos = live[self.rows[lo:hi]]
        ok = pos >= 0
        ok[ok] = step.active[pos[ok]]
        if not ok.any():
            return
        plan = np.arange(lo, hi)[ok]
        p, r = pos[ok], self.robs[plan]
        self.taken.append(plan)
        self.feat.append(step.feat[p, r].astype(np.float32))
        self.heading.append(step.heading[p, r].astype(np.float32))
        self.state.append(step.next_state[p, r].astype(np.int8))


def record(
    strategy: Strategy,
    world: World,
    episodes: Episodes,
    seed: int,
    *,
    per_episode: int,
    max_iteration: int,
) -> tuple[Samples, np.ndarray]:
    """Run ``episodes`` with ``strategy``, recording the planned samples: (samples, priorities).

    Episodes stop at ``max_iteration`` at the latest: later iterations are never sampled.
    """
    rows, its, robs, prio = sample_plan(
        seed, episodes.maps, episodes.runs, robots=world.robots, per_episode=per_episode,
        max_iteration=max_iteration,
    )  # fmt: skip
    short = replace(world, max_iters=min(world.max_iters, max_iteration))
    rec = _Recorder(len(episodes), rows, its, robs, max_iteration)
    run_batch(strategy, short, episodes, seed, recorder=rec)
    if not rec.taken:
        return Samples.empty(), np.empty(0)
    plan = np.concatenate(rec.taken)
    heading = np.concatenate(rec.heading)
    samples = Samples(
        features=np.concatenate(rec.feat),
        heading=np.clip(heading, -_PI32, _PI32),  # float32 rounding must not leave (-pi, pi]
        state=np.concatenate(rec.state),
        map=episodes.maps[rows[plan]].astype(np.int32),
        run=episodes.runs[rows[plan]].astype(np.int32),
        iteration=its[plan].astype(np.int16),
        robot=robs[plan].astype(np.int16),
    )
    return samples, prio[plan]


# --- balancing, streaming over tasks -------------------------------------------------------


class _Kind:
    """The kept samples of one kind (search samples or the others): ``need`` lowest priorities.

    Samples arrive task by task; whenever more than about 1.5 ``need`` are held, only the
    ``need`` with the lowest priorities are kept, which bounds memory near the balanced size.
    """

    def __init__(self, need: int | None) -> None:
        self.need = need  # None: keep all
        self.parts: list[tuple[Samples, np.ndarray]] = []
        self.held = 0
        self.seen = 0

    def add(self, s: Samples, p: np.ndarray) -> None:
        self.seen += len(s)
        self.held += len(s)
        self.parts.append((s, p))
        if self.need is not None and self.held > self.need + max(self.need // 2, 50_000):
            self._shrink()

    def _shrink(self) -> None:
        p = np.concatenate([q for _, q in self.parts]) if self.parts else np.empty(0)
        keep = np.ones(len(p), bool)
        if self.need is not None and len(p) > self.need:
            keep[:] = False
            keep[np.argpartition(p, self.need - 1)[: self.need] if self.need > 0 else []] = True
        kept, start = [], 0
        self.parts.reverse()
        while self.parts:  # part by part, releasing each: no second copy of everything
            s, q = self.parts.pop()
            k = keep[start : start + len(q)]
            kept.append(s.take(np.flatnonzero(k)))
            start += len(q)
        s = Samples.concat(kept) if kept else Samples.empty()
        self.parts = [(s, p[keep])]
        self.held = len(s)

    def final(self) -> tuple[Samples, np.ndarray]:
        self._shrink()
        return self.parts[0]


@dataclass(frozen=True)
class _Tasks:
    """Task k simulates maps first_map + k * maps_per_task ... (+ maps_per_task), all runs."""

    strategy: Strategy
    world: World
    seed: int
    first_map: int
    maps_per_task: int
    runs_per_map: int
    per_episode: int
    max_iteration: int

    def episodes(self, task: int) -> Episodes:
        first = self.first_map + task * self.maps_per_task
        return Episodes.grid(self.seed, self.maps_per_task, self.runs_per_map, first)

    def run(self, task: int) -> tuple[Samples, np.ndarray]:
        return record(
            self.strategy, self.world, self.episodes(task), self.seed,
            per_episode=self.per_episode, max_iteration=self.max_iteration,
        )  # fmt: skip


def _run_task(args: tuple[_Tasks, int]) -> tuple[Samples, np.ndarray]:
    tasks, task = args
    return tasks.run(task)


def _in_order(tasks: _Tasks, workers: int) -> Iterator[tuple[Samples, np.ndarray]]:
    """Results of tasks 0, 1, 2, ... in order, ``workers`` (forked) processes computing ahead."""
    if workers == 1:
        task = 0
        while True:
            yield tasks.run(task)
            task += 1
    ctx = get_context("fork")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        pending: deque[Future] = deque()
        task = 0
        try:
            while True:
                while len(pending) < 2 * workers:
                    pending.append(pool.submit(_run_task, (tasks, task)))
                    task += 1
                yield pending.popleft().result()
        finally:
            for f in pending:
                f.cancel()


def split_by_map(maps: np.ndarray, ratios: tuple[float, ...], seed: int) -> list[np.ndarray]:
    """Partition the distinct ``maps`` into len(ratios) groups in these proportions, at random.

    Group sizes are round(cumulative share * number of maps) differences, so 3:1:1 over 100
    maps gives exactly 60, 20 and 20 maps.
    """
    uniq = np.unique(maps)
    perm = rng.stream(seed, SPLIT_LABEL).permutation(uniq)
    cum = np.cumsum(np.asarray(ratios, dtype=np.float64))
    bounds = np.concatenate([[0], np.round(cum / cum[-1] * len(uniq)).astype(int)])
    return [np.sort(perm[bounds[k] : bounds[k + 1]]) for k in range(len(ratios))]


def build_dataset(
    samples: int = 1_500_000,
    *,
    seed: int = 1,
    share: float = 0.5,
    balance: Balance = "subsample",
    ratios: tuple[float, float, float] = (3.0, 1.0, 1.0),
    per_episode: int = 100,
    max_iteration: int = 199,
    runs_per_map: int = 1,
    first_map: int = 0,
    maps_per_task: int = 50,
    world: World | None = None,
    strategy: str | Strategy = TARGET_STRATEGY,
    workers: int = 2,
    max_maps: int = 10_000_000,
    first_samples: int = 0,
    first_robots: tuple[int, ...] = (),
) -> Dataset:
    """Simulate the target strategy and build the balanced, split, normalised data set (§4.2.1).

    ``samples`` is the size of the balanced set (the paper: 1.5 M), of which
    ``round(samples * share)`` are search samples. ``seed`` keys the maps, runs, sampling and
    split; use a seed that no evaluation uses, so that the networks are never scored on maps
    they were trained on. Fails with :class:`ParameterError` if ``max_maps`` maps do not give
    enough samples of both kinds.

    ``first_samples`` > 0 adds that many first decisions on other start grids to the training
    split (:func:`first_decisions`; beyond the paper), after the normalisation is taken.
    """
    if samples < 1:
        raise ParameterError(f"samples={samples} is out of range (an integer >= 1)")
    if not 0.0 <= share <= 1.0:
        raise ParameterError(f"share={share} is out of range (0..1)")
    if balance not in ("subsample", "oversample"):
        raise ParameterError(f"balance={balance!r} is not known (allowed: subsample, oversample)")
    if len(ratios) != 3 or min(ratios) <= 0:
        raise ParameterError(f"ratios={ratios!r} is out of range (three positive numbers)")
    if workers < 1:
        raise ParameterError(f"workers={workers} is out of range (an integer >= 1)")
    if maps_per_task < 1 or runs_per_map < 1:
        raise ParameterError("maps_per_task and runs_per_map must be integers >= 1")
    if first_samples < 0:
        raise ParameterError(f"first_samples={first_samples} is out of range (an integer >= 0)")
    if first_samples and (not first_robots or min(first_robots) < 1):
        raise ParameterError(
            f"first_robots={list(first_robots)!r} is out of range (populations >= 1, at least "
            "one when first_samples > 0)"
        )
    world = world or World()
    strat = make(strategy) if isinstance(strategy, str) else strategy
    n_search = int(round(samples * share))
    n_other = samples - n_search
    t0 = time.perf_counter()
    warm_up(strat, world)  # forked workers inherit the compiled kernels

    tasks = _Tasks(strat, world, seed, first_map, maps_per_task, runs_per_map, per_episode,
                   max_iteration)  # fmt: skip
    search = _Kind(n_search if balance == "subsample" else None)
    other = _Kind(n_other)
    n_tasks = 0
    with contextlib.closing(_in_order(tasks, workers)) as results:  # closing stops the pool
        for s, p in results:
            n_tasks += 1
            key = is_search_sample(s.features)
            search.add(s.take(key), p[key])
            other.add(s.take(~key), p[~key])
            if balance == "subsample":
                enough_search = search.seen >= n_search
            else:  # oversampling repeats what there is, but needs at least one
                enough_search = search.seen > 0 or n_search == 0
            if other.seen >= n_other and enough_search:
                break
            if n_tasks * maps_per_task >= max_maps:
                raise ParameterError(
                    f"max_maps={max_maps} maps gave {search.seen} search and {other.seen} "
                    f"other samples, fewer than the {n_search} and {n_other} needed"
                )
    s_kept, s_prio = search.final()
    o_kept, _ = other.final()
    unique_search = min(len(s_kept), n_search)
    if len(s_kept) != n_search:  # only with oversampling
        s_kept = s_kept.take(_repeat_evenly(s_prio, n_search))
    chosen = Samples.concat([s_kept, o_kept])
    order = np.lexsort((chosen.robot, chosen.iteration, chosen.run, chosen.map))
    chosen = chosen.take(order)

    n_maps = n_tasks * maps_per_task
    all_maps = np.arange(first_map, first_map + n_maps)
    groups = split_by_map(all_maps, tuple(ratios), seed)
    parts = [chosen.take(np.flatnonzero(np.isin(chosen.map, g))) for g in groups]
    mean, std = normalisation(parts[0].features)
    first = Samples.empty()
    if first_samples:
        first = first_decisions(
            strat, world, seed, first_samples, tuple(first_robots), first_map + n_maps
        )
        parts[0] = Samples.concat([parts[0], first])
    raw = search.seen + other.seen
    info: dict[str, Any] = {
        "samples": samples,
        "share_requested": share,
        "raw_samples": raw,
        "raw_search_samples": search.seen,
        "raw_share": search.seen / raw if raw else 0.0,
        "balanced_share": float(is_search_sample(chosen.features).mean()) if len(chosen) else 0.0,
        "unique_search_samples": unique_search,
        "balance": balance,
        "ratios": list(ratios),
        "maps": n_maps,
        "maps_per_split": [len(g) for g in groups],
        "samples_per_split": [len(p) for p in parts],
        "search_share_per_split": [
            float(is_search_sample(p.features).mean()) if len(p) else 0.0 for p in parts
        ],
        "episodes": n_maps * runs_per_map,
        "runs_per_map": runs_per_map,
        "per_episode": per_episode,
        "max_iteration": max_iteration,
        "first_map": first_map,
        "maps_per_task": maps_per_task,
        "seed": seed,
        "strategy": strat.name,
        "strategy_params": {
            k: v for k, v in strat.params.items() if isinstance(v, int | float | str)
        },
        "world": world.as_dict(),
        "first_decisions": {
            "samples": len(first),
            "robots": [int(n) for n in first_robots] if first_samples else [],
            "maps": len(np.unique(first.map)),
            "search_share": float(is_search_sample(first.features).mean()) if len(first) else 0.0,
        },
        "seconds": round(time.perf_counter() - t0, 3),
        "workers": workers,
    }
    return Dataset(
        train=parts[0], validation=parts[1], test=parts[2], mean=mean, std=std, info=info
    )


def first_decisions(
    strategy: Strategy,
    world: World,
    seed: int,
    samples: int,
    robots: tuple[int, ...],
    first_map: int,
) -> Samples:
    """Every robot's decision at iteration 1 from start grids of the ``robots`` populations.

    Beyond the paper. §4.2.1 samples iterations 1..199 of 50-robot episodes, so a network sees
    a start grid only in ~1/199 of its samples and never one of another size, while the sweeps
    start 25 to 200 robots from grids (Table 4). Without these samples our RNS left its start
    grid badly at 25 robots (mI 352.5 against PFSMS's 192.3; start grid of spacing 2, 30 k
    training steps); with them 237.2, and 172.9 instead of 173.9 at 50 (docs/deviations.md,
    "Stages 1 and 2"). ``samples`` are shared evenly among the populations (the first ones get the
    remainder); population k runs whole episodes on the consecutive maps of ``seed`` that
    follow the previous population's, from ``first_map`` on, so that they are maps of the
    training split only, and keeps its first samples in (map, robot) order.
    """
    k = len(robots)
    parts = []
    next_map = first_map
    for i, n in enumerate(robots):
        need = samples // k + (1 if i < samples % k else 0)
        if need == 0:
            continue
        n_maps = -(-need // n)
        w = replace(world, robots=int(n))
        eps = Episodes.grid(seed, n_maps, 1, next_map)
        s, _ = record(strategy, w, eps, seed, per_episode=int(n), max_iteration=1)
        s = s.take(np.lexsort((s.robot, s.map))[:need])
        parts.append(s)
        next_map += n_maps
    return Samples.concat(parts) if parts else Samples.empty()


def _repeat_evenly(prio: np.ndarray, n: int) -> np.ndarray:
    """n indices into m samples: the n lowest priorities if n <= m, else every sample n // m
    times and the (n mod m) lowest-priority ones once more (oversampling, §4.2.1)."""
    m = len(prio)
    if n <= m:
        return np.sort(np.argsort(prio, kind="stable")[:n])
    reps = np.full(m, n // m)
    reps[np.argsort(prio, kind="stable")[: n % m]] += 1
    return np.repeat(np.arange(m), reps)


__all__ = ["build_dataset", "first_decisions", "record", "sample_plan", "split_by_map"]
