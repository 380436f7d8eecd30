"""The engine: E episodes x N robots stepped in lock-step (docs/design.md §4).

Each iteration: the sensing kernel builds the 30-D features, the strategy decides, the
shared action kernel moves robots and collects targets. Finished episodes are skipped at
once and compacted out of the arrays when enough of them have finished, so the cost follows
the sum of episode lengths. Episodes are spread over worker processes in fixed contiguous
chunks; since every random number is keyed by its episode (:mod:`swarmcore.rng`), results do
not depend on the number of workers or on batching.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context

import numpy as np

from . import rng
from .action import act, sort_obstacles
from .errors import ParameterError
from .sensing import N_FEATURES, sense
from .strategies import make
from .strategies.base import Step, Strategy
from .world import RUN_LABEL, World, make_map, start_grid

#: Compact when at least this share of the batch's rows belongs to finished episodes.
COMPACT_SHARE = 0.2


@dataclass
class Episodes:
    """Which episodes to run: per episode a map index and a random-stream key."""

    maps: np.ndarray  # (E,) map index
    runs: np.ndarray  # (E,) run index on that map
    keys: np.ndarray  # (E,) uint64

    @classmethod
    def grid(cls, seed: int, maps: int, runs_per_map: int, first_map: int = 0) -> Episodes:
        """maps x runs_per_map episodes, map-major; keys depend on (seed, map, run) only."""
        m_idx = np.repeat(np.arange(first_map, first_map + maps), runs_per_map)
        r_idx = np.tile(np.arange(runs_per_map), maps)
        keys = (
            np.concatenate(
                [
                    rng.episode_keys(seed, RUN_LABEL, m, count=runs_per_map)
                    for m in range(first_map, first_map + maps)
                ]
            )
            if maps
            else np.empty(0, np.uint64)
        )
        return cls(maps=m_idx, runs=r_idx, keys=keys)

    def __len__(self) -> int:
        return len(self.maps)

    def take(self, sl: slice) -> Episodes:
        return Episodes(self.maps[sl], self.runs[sl], self.keys[sl])


Recorder = Callable[[Step], None]


def run_batch(
    strategy: Strategy,
    world: World,
    episodes: Episodes,
    seed: int,
    recorder: Recorder | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Run every episode to its end or to the cap. Returns (iterations, censored)."""
    n_ep = len(episodes)
    n = world.robots
    m = world.targets
    iterations = np.full(n_ep, world.max_iters, dtype=np.int64)
    censored = np.ones(n_ep, dtype=bool)
    if n_ep == 0:
        return iterations, censored
    gx, gy = start_grid(world)
    maps = {int(k): make_map(world, seed, int(k)) for k in np.unique(episodes.maps)}
    tx = np.stack([maps[int(k)].targets[:, 0] for k in episodes.maps])
    ty = np.stack([maps[int(k)].targets[:, 1] for k in episodes.maps])
    obst, oid = sort_obstacles(
        np.stack([maps[int(k)].obstacles for k in episodes.maps]).reshape(n_ep, world.obstacles, 2)
    )
    arr = {
        "x": np.tile(gx, (n_ep, 1)),
        "y": np.tile(gy, (n_ep, 1)),
        "vx": np.zeros((n_ep, n)),
        "vy": np.zeros((n_ep, n)),
        "state": np.full((n_ep, n), strategy.initial_state, dtype=np.int8),
        "tstate": np.zeros((n_ep, n), dtype=np.int64),
        "hist_x": np.zeros((n_ep, n, world.memory)),
        "hist_y": np.zeros((n_ep, n, world.memory)),
        "hist_f": np.zeros((n_ep, n, world.memory)),
        "hist_n": np.zeros((n_ep, n), dtype=np.int64),
        "hist_head": np.zeros((n_ep, n), dtype=np.int64),
        "tx": tx,
        "ty": ty,
        "work": np.zeros((n_ep, m)),
        "alive": np.ones((n_ep, m), dtype=np.bool_),
        "obst": obst,
        "oid": oid,
        "keys": episodes.keys.copy(),
        "active": np.ones(n_ep, dtype=np.bool_),
        "row": np.arange(n_ep),
    }
    memory = strategy.init_memory(n_ep, n)
    feat = np.zeros((n_ep, n, N_FEATURES))
    fit = np.zeros((n_ep, n))
    seen = np.zeros((n_ep, n), dtype=np.int64)
    heading = np.zeros((n_ep, n))
    next_state = np.zeros((n_ep, n), dtype=np.int8)
    speed = np.zeros((n_ep, n))
    live = n_ep
    for it in range(1, world.max_iters + 1):
        a = arr
        sense(
            a["x"], a["y"], a["vx"], a["vy"], a["state"], a["tstate"],
            a["hist_x"], a["hist_y"], a["hist_f"], a["hist_n"], a["hist_head"],
            a["tx"], a["ty"], a["alive"], a["keys"], a["active"], it,
            world.sense_radius, world.target_radius, world.ring_width, float(world.rings),
            feat[:live], fit[:live], seen[:live],
        )  # fmt: skip
        step = Step(
            world=world, it=it, feat=feat[:live], fit=fit[:live], seen=seen[:live],
            x=a["x"], y=a["y"], vx=a["vx"], vy=a["vy"], state=a["state"], keys=a["keys"],
            active=a["active"], tx=a["tx"], ty=a["ty"], alive=a["alive"], memory=memory,
            heading=heading[:live], next_state=next_state[:live], speed=speed[:live],
            episode=a["row"],
        )  # fmt: skip
        strategy.decide(step)
        if recorder is not None:
            recorder(step)
        was_active = a["active"].copy()
        act(
            a["x"], a["y"], a["vx"], a["vy"], a["state"], a["tstate"],
            a["hist_x"], a["hist_y"], a["hist_f"], a["hist_n"], a["hist_head"],
            fit[:live], seen[:live], heading[:live], next_state[:live], speed[:live],
            a["work"], a["alive"], a["active"], a["obst"], a["oid"], world.obstacles,
            float(world.collect), world.size, world.obstacle_push,
            float(world.obstacle_lookahead),
        )  # fmt: skip
        finished = was_active & ~a["active"]
        if finished.any():
            rows = a["row"][finished]
            iterations[rows] = it
            censored[rows] = False
        n_active = int(a["active"].sum())
        if n_active == 0:
            break
        if live - n_active >= COMPACT_SHARE * live:
            keep = a["active"]
            arr = {k: np.ascontiguousarray(v[keep]) for k, v in a.items()}
            memory = {k: np.ascontiguousarray(v[keep]) for k, v in memory.items()}
            live = n_active
    return iterations, censored


@dataclass
class Result:
    """Per-episode outcome of :func:`simulate`, with the paper's summary statistics."""

    strategy: str
    world: World
    maps: np.ndarray
    runs: np.ndarray
    iterations: np.ndarray
    censored: np.ndarray
    seconds: float

    @property
    def episodes(self) -> int:
        return len(self.iterations)

    @property
    def mI(self) -> float:  # noqa: N802 (the paper's name)
        return float(np.mean(self.iterations))

    @property
    def dI(self) -> float:  # noqa: N802
        return float(np.std(self.iterations, ddof=1)) if self.episodes > 1 else 0.0

    @property
    def robot_steps(self) -> int:
        return int(self.iterations.sum()) * self.world.robots

    def summary(self) -> dict:
        return {
            "strategy": self.strategy,
            "robots": self.world.robots,
            "targets": self.world.targets,
            "collect": self.world.collect,
            "obstacles": self.world.obstacles,
            "episodes": self.episodes,
            "mI": round(self.mI, 3),
            "dI": round(self.dI, 3),
            "censored": int(self.censored.sum()),
            "seconds": round(self.seconds, 3),
            "robot_steps_per_s": round(self.robot_steps / self.seconds, 1)
            if self.seconds > 0
            else None,
        }


def _worker(args: tuple) -> tuple[np.ndarray, np.ndarray]:
    strategy, world, episodes, seed = args
    return run_batch(strategy, world, episodes, seed)


def _chunks(n: int, parts: int) -> list[slice]:
    bounds = np.linspace(0, n, parts + 1).round().astype(int)
    return [slice(bounds[k], bounds[k + 1]) for k in range(parts) if bounds[k + 1] > bounds[k]]


def run_episodes(
    strategy: Strategy, world: World, episodes: Episodes, seed: int, workers: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """Run ``episodes`` over ``workers`` processes (forked after the kernels compiled)."""
    if workers < 1:
        raise ParameterError(f"workers={workers} is out of range (an integer >= 1)")
    n = len(episodes)
    parts = _chunks(n, min(workers, max(n, 1)))
    if workers == 1 or len(parts) <= 1:
        return run_batch(strategy, world, episodes, seed)
    warm_up(strategy, world)  # the forked workers inherit the compiled kernels
    ctx = get_context("fork")
    with ProcessPoolExecutor(max_workers=len(parts), mp_context=ctx) as pool:
        out = list(pool.map(_worker, [(strategy, world, episodes.take(s), seed) for s in parts]))
    return np.concatenate([o[0] for o in out]), np.concatenate([o[1] for o in out])


def warm_up(strategy: Strategy, world: World) -> None:
    """Compile (or load from numba's cache) every kernel once, in this process."""
    tiny = World(**{**world.as_dict(), "max_iters": 2})
    run_batch(strategy, tiny, Episodes.grid(0, 1, 1), 0)


def simulate(
    strategy: str | Strategy,
    *,
    robots: int = 50,
    targets: int = 10,
    collect: int = 10,
    obstacles: int = 0,
    maps: int = 40,
    runs_per_map: int = 25,
    seed: int = 0,
    first_map: int = 0,
    max_iters: int = 3000,
    workers: int = 2,
    weights: str | os.PathLike | None = None,
    world: World | None = None,
    **params,
) -> Result:
    """Run ``maps x runs_per_map`` episodes of one strategy; the Python API under the CLI.

    ``params`` are the strategy's own parameters (e.g. ``p_ini`` for PFSMS). ``world``, if
    given, overrides the world keywords wholesale.
    """
    if maps < 1:
        raise ParameterError(f"maps={maps} is out of range (an integer >= 1)")
    if runs_per_map < 1:
        raise ParameterError(f"runs_per_map={runs_per_map} is out of range (an integer >= 1)")
    if world is None:
        world = World(
            robots=robots,
            targets=targets,
            collect=collect,
            obstacles=obstacles,
            max_iters=max_iters,
        )
    if isinstance(strategy, Strategy):
        strat = strategy
    else:
        if weights is not None:
            params["weights"] = weights
        strat = make(strategy, **params)
    eps = Episodes.grid(seed, maps, runs_per_map, first_map)
    warm_up(strat, world)  # compile outside the timed part
    t0 = time.perf_counter()
    iters, cens = run_episodes(strat, world, eps, seed, workers)
    seconds = time.perf_counter() - t0
    return Result(strat.name, world, eps.maps, eps.runs, iters, cens, seconds)


# --- progress ---------------------------------------------------------------------------
# Kept beside simulate and run_episodes rather than inside them: their code is part of every
# cell's key (swarmcore.plan.stages), and a progress report changes no result.

#: ``progress(done, total)``: episodes finished so far, of all; called in the calling process.
Progress = Callable[[int, int], None]

#: The finished-episodes counter a forked worker shares with its parent (see _share_counter).
_finished_counter = None


class _CountFinished:
    """A recorder that reports, as they happen, how many episodes of its batch finished."""

    def __init__(self, episodes: int, report: Callable[[int], None]) -> None:
        self.episodes = episodes
        self.report = report
        self.done = 0

    def __call__(self, step: Step) -> None:
        # Rows of finished episodes are either compacted away or inactive, so the active
        # ones are exactly the episodes still running.
        self._reach(self.episodes - int(step.active.sum()))

    def finish(self) -> None:
        """All of them: those that ended in the last iteration, and those cut at the cap."""
        self._reach(self.episodes)

    def _reach(self, done: int) -> None:
        if done > self.done:
            self.report(done - self.done)
            self.done = done


def _share_counter(counter) -> None:  # noqa: ANN001 - a multiprocessing.Value
    global _finished_counter
    _finished_counter = counter


def _add_finished(k: int) -> None:
    with _finished_counter.get_lock():
        _finished_counter.value += k


def _counted_worker(args: tuple) -> tuple[np.ndarray, np.ndarray]:
    strategy, world, episodes, seed = args
    count = _CountFinished(len(episodes), _add_finished)
    out = run_batch(strategy, world, episodes, seed, recorder=count)
    count.finish()
    return out


def run_episodes_reporting(
    strategy: Strategy,
    world: World,
    episodes: Episodes,
    seed: int,
    workers: int,
    progress: Progress,
    interval: float = 0.5,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`run_episodes`, calling ``progress(done, total)`` as episodes finish.

    The same chunks go to the same number of workers, so the results are those of
    :func:`run_episodes`. With several workers the parent polls a shared counter every
    ``interval`` seconds; with one, each iteration that ends an episode reports it.
    """
    from concurrent.futures import wait

    if workers < 1:
        raise ParameterError(f"workers={workers} is out of range (an integer >= 1)")
    n = len(episodes)
    parts = _chunks(n, min(workers, max(n, 1)))
    progress(0, n)
    if workers == 1 or len(parts) <= 1:
        done = 0

        def add(k: int) -> None:
            nonlocal done
            done += k
            progress(done, n)

        count = _CountFinished(n, add)
        out = run_batch(strategy, world, episodes, seed, recorder=count)
        count.finish()
        return out
    warm_up(strategy, world)  # the forked workers inherit the compiled kernels
    ctx = get_context("fork")
    counter = ctx.Value("q", 0)
    with ProcessPoolExecutor(
        max_workers=len(parts), mp_context=ctx, initializer=_share_counter, initargs=(counter,)
    ) as pool:
        futures = [
            pool.submit(_counted_worker, (strategy, world, episodes.take(s), seed)) for s in parts
        ]
        pending = set(futures)
        while pending:
            _, pending = wait(pending, timeout=interval)
            progress(int(counter.value), n)
    out = [f.result() for f in futures]
    return np.concatenate([o[0] for o in out]), np.concatenate([o[1] for o in out])


def simulate_reporting(
    strategy: Strategy,
    world: World,
    *,
    maps: int,
    runs_per_map: int,
    seed: int = 0,
    workers: int = 2,
    progress: Progress | None = None,
) -> Result:
    """:func:`simulate` of a made strategy in a made world, reporting progress if asked
    (the command line's); its results are :func:`simulate`'s."""
    if progress is None:
        return simulate(strategy, world=world, maps=maps, runs_per_map=runs_per_map, seed=seed,
                        workers=workers)  # fmt: skip
    if maps < 1:
        raise ParameterError(f"maps={maps} is out of range (an integer >= 1)")
    if runs_per_map < 1:
        raise ParameterError(f"runs_per_map={runs_per_map} is out of range (an integer >= 1)")
    eps = Episodes.grid(seed, maps, runs_per_map)
    warm_up(strategy, world)  # compile outside the timed part
    t0 = time.perf_counter()
    iters, cens = run_episodes_reporting(strategy, world, eps, seed, workers, progress)
    seconds = time.perf_counter() - t0
    return Result(strategy.name, world, eps.maps, eps.runs, iters, cens, seconds)
