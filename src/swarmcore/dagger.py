"""Beyond the paper: DAgger on stage 1's network, which gives the strategy RNSD.

Behavioural cloning (stage 1, §4.2) trains on the states PFSMS visits. A network that errs
drifts into states that data never showed it (covariate shift), and its errors compound.
DAgger (Ross, Gordon & Bagnell, AISTATS 2011) runs the learner, labels the states *it*
visits with the expert's decisions and trains on the aggregate. Here the label is exact:
PFSMS is a pure function of Table 1's 30 features (its four random numbers are dims 26-29,
which the engine draws for every strategy alike), so :func:`expert_labels` gives what PFSMS
would have done in any state a network reaches.

A run (:func:`run_dagger`, docs/dagger.md) starts from RNS (network 0) and does ``rounds``
rounds; round r:

1. **visit** (:func:`visit`): network r-1 runs episodes on the training split's maps of the
   stage-1 data set only (run index r on each map; stage 1 ran run 0), and (iteration,
   robot) pairs are drawn as stage 1 draws them (:func:`swarmcore.dataset.sample_plan`).
   Each sample's stored float32 row, the row the network is trained on, is labelled by
   PFSMS, and the samples are balanced as stage 1's (``share`` search samples, kept by
   uniform priority), ``samples`` a round;
2. **aggregate**: stage 1's training split and every round's samples so far; stage 1's
   normalisation (Eq. 2) stays, so the inputs keep the meaning the weights learned;
3. **train** (``mode``): ``finetune`` continues network r-1 for ``steps`` Adam steps with
   Eq. 3's rate carried on from where stage 1's schedule ended (:func:`fine_tune`), and
   keeps the last step; ``retrain`` trains stage 1's recipe afresh from the same initial
   weights on the aggregate (:func:`swarmcore.training.train`), which keeps the step of
   lowest validation error;
4. **evaluate** (:func:`evaluate`): network r on fixed episodes at the sweeps' default
   world: mI with its 95% interval (clustered by map), and, over every robot and iteration
   of those episodes, how far its decisions are from PFSMS's on the same features (the mean
   wrapped heading difference in radians, the share of different states).

The evaluation episodes are maps of the sweeps' seed that no sweep runs (the planner starts
them after the sweeps' maps): RNS was chosen on the sweeps' own 50-robot episodes, so there
network 0 would carry the winner's curse of that choice. No choice is made on them either,
the run keeps its last network whatever they say.
"""

from __future__ import annotations

import contextlib
import json
import logging
import math
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from . import rng
from .data import Dataset, Samples, is_search_sample
from .dataset import _in_order, _Kind, record
from .engine import Episodes, run_batch, warm_up
from .errors import ParameterError
from .io import atomic_write
from .nets import Weights
from .stats import mean_interval, travel_time_bound
from .strategies.base import Step, Strategy
from .strategies.mlp import MLP
from .strategies.pfsms import DEFAULTS as PFSMS_DEFAULTS
from .strategies.pfsms import PFSMS, decide_all
from .world import RUN_LABEL, World

_log = logging.getLogger(__name__)

#: Seed-tree label (swarmcore.rng) of a fine-tuning's batches and dropout masks, per round.
FINETUNE_LABEL = 40

MODES = ("finetune", "retrain")
#: Episodes per task of an evaluation (a fixed grouping: its sums do not depend on workers).
EVALUATION_CHUNK = 50


# --- the expert's labels ----------------------------------------------------------------------


def expert_labels(features: np.ndarray, world: World) -> tuple[np.ndarray, np.ndarray]:
    """PFSMS's decision (heading, state) on each feature row (n, 30), with the paper's
    parameters (the data set's expert): heading float64 in (-pi, pi], state int8."""
    f = np.ascontiguousarray(features, np.float64).reshape(-1, 1, features.shape[-1])
    n = f.shape[0]
    heading, speed = np.empty((n, 1)), np.empty((n, 1))
    state = np.empty((n, 1), np.int8)
    p = PFSMS_DEFAULTS
    decide_all(
        f, np.ones(n, bool), float(p["p_ini"]), float(p["w"]), float(p["t_b"]),
        world.target_radius, world.speed, heading, state, speed,
    )  # fmt: skip
    return heading[:, 0], state[:, 0]


def heading_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| wrapped onto the circle, in [0, pi]."""
    d = np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64)) % (2.0 * math.pi)
    return np.minimum(d, 2.0 * math.pi - d)


@dataclass(frozen=True)
class Disagreement:
    """Sums over rows of a learner's decisions against PFSMS's on the same features."""

    rows: int = 0
    heading: float = 0.0  # sum of wrapped heading differences (radians)
    state: int = 0  # rows whose next state differs

    def __add__(self, other: Disagreement) -> Disagreement:
        return Disagreement(
            self.rows + other.rows, self.heading + other.heading, self.state + other.state
        )

    @classmethod
    def of(
        cls, heading: np.ndarray, state: np.ndarray, e_heading: np.ndarray, e_state: np.ndarray
    ) -> Disagreement:
        return cls(
            int(len(heading)),
            float(heading_difference(heading, e_heading).sum()),
            int(np.count_nonzero(np.asarray(state) != np.asarray(e_state))),
        )

    def rates(self) -> tuple[float, float]:
        """(mean heading difference in radians, share of different states); NaN for no rows."""
        if not self.rows:
            return math.nan, math.nan
        return self.heading / self.rows, self.state / self.rows


# --- 1. the visit: samples of the learner's own states ---------------------------------------


def training_maps(data: Dataset) -> np.ndarray:
    """The maps of the stage-1 data set's training split (sorted): the only maps a visit runs."""
    return np.unique(data.train.map).astype(np.int64)


def episodes_on(seed: int, maps: np.ndarray, run: int) -> Episodes:
    """Run ``run`` on each of ``maps`` of ``seed``: the keys a grid of ``run + 1`` runs gives."""
    keys = np.array(
        [rng.episode_keys(seed, RUN_LABEL, int(m), count=run + 1)[run] for m in maps], np.uint64
    )
    return Episodes(maps=np.asarray(maps, np.int64), runs=np.full(len(maps), run), keys=keys)


@dataclass(frozen=True)
class _VisitTasks:
    """Task k: the learner on training maps k * maps_per_task ... (+ maps_per_task), one run."""

    learner: Strategy
    world: World
    seed: int
    maps: np.ndarray
    run_index: int
    maps_per_task: int
    per_episode: int
    max_iteration: int

    def run(self, task: int) -> tuple[Samples, np.ndarray, Disagreement]:
        """The interface of :func:`swarmcore.dataset._in_order`."""
        chunk = self.maps[task * self.maps_per_task : (task + 1) * self.maps_per_task]
        if len(chunk) == 0:
            raise ParameterError(
                f"dagger: the {len(self.maps)} training maps gave too few samples for a round "
                "(fewer dagger.samples, or a larger data set)"
            )
        s, prio = record(
            self.learner, self.world, episodes_on(self.seed, chunk, self.run_index), self.seed,
            per_episode=self.per_episode, max_iteration=self.max_iteration,
        )  # fmt: skip
        heading, state = expert_labels(s.features, self.world)
        seen = Disagreement.of(s.heading, s.state, heading, state)
        labelled = replace(s, heading=heading.astype(np.float32), state=state)
        return labelled, prio, seen


def visit(
    learner: Strategy,
    world: World,
    data: Dataset,
    *,
    run: int,
    samples: int,
    share: float,
    per_episode: int,
    max_iteration: int,
    maps_per_task: int = 50,
    workers: int = 1,
) -> tuple[Samples, Disagreement, int]:
    """``samples`` states the learner visits on the training maps, labelled by PFSMS and
    balanced as stage 1's (``round(samples * share)`` search samples); with the disagreement
    on every sample drawn (before balancing) and the number of episodes run.

    Tasks of ``maps_per_task`` maps run in order until both kinds have enough samples, so
    the result does not depend on ``workers``.
    """
    seed = int(data.info["seed"])
    n_search = int(round(samples * share))
    n_other = samples - n_search
    tasks = _VisitTasks(
        learner, world, seed, training_maps(data), run, maps_per_task, per_episode,
        max_iteration,
    )  # fmt: skip
    search, other = _Kind(n_search), _Kind(n_other)
    seen = Disagreement()
    n_tasks = 0
    with contextlib.closing(_in_order(tasks, workers)) as results:
        for s, p, d in results:
            n_tasks += 1
            seen = seen + d
            key = is_search_sample(s.features)
            search.add(s.take(key), p[key])
            other.add(s.take(~key), p[~key])
            if search.seen >= n_search and other.seen >= n_other:
                break
    kept = Samples.concat([search.final()[0], other.final()[0]])
    kept = kept.take(np.lexsort((kept.robot, kept.iteration, kept.run, kept.map)))
    episodes = min(n_tasks * maps_per_task, len(tasks.maps))
    return kept, seen, episodes


# --- 3. training -------------------------------------------------------------------------------


def fine_tune(
    weights: Weights,
    data: Dataset,
    recipe: Any,
    *,
    steps: int,
    start: int,
    seed: int,
    round_: int = 0,
) -> Weights:
    """``steps`` Adam steps from ``weights`` on ``data``'s training split, by stage 1's recipe
    (a :class:`swarmcore.recipe.TrainConfig`: batch, heading error and frame, Eq. 3's
    constants, the branch penalty of its activation), the rate Eq. 3's at step ``start`` on;
    batches and dropout masks from the stream (``seed``, FINETUNE_LABEL, ``round_``).
    Returns the network of the last step."""
    import torch

    from .nets import targets
    from .recipe import HEADING_BOUND, learning_rate
    from .training import _branch_penalty, _difference, _normalised, _torch_settings

    net = weights.network()
    g_batch, g_mask = (
        int(v) for v in rng.stream(seed, FINETUNE_LABEL, round_).integers(2**62, size=2)
    )
    batches = torch.Generator().manual_seed(g_batch)
    net.dropout.rng = np.random.Generator(np.random.PCG64(g_mask))
    hs = recipe.heading_scale
    period = 2.0 * math.pi / hs if recipe.heading_error == "wrapped" else None
    bound = HEADING_BOUND[weights.activation]
    with _torch_settings(recipe.threads):
        x = _normalised(data, "train", torch.device("cpu"))
        y = torch.from_numpy(targets(data.train, hs, recipe.heading_frame))
        opt = torch.optim.Adam(net.parameters(), lr=recipe.lr_max, fused=True)
        net.train()
        for k in range(steps):
            lr = learning_rate(start + k, recipe.lr_max, recipe.lr_min, recipe.lr_decay)
            for group in opt.param_groups:
                group["lr"] = lr
            idx = torch.randint(x.shape[0], (recipe.batch,), generator=batches)
            pred = net(x[idx])
            loss = (_difference(pred, y[idx], period) ** 2).mean()
            loss = loss + _branch_penalty(pred, period, bound)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
        net.eval()
    out = Weights.from_network(net, weights.mean, weights.std)
    out.output_scale = weights.output_scale
    out.heading_frame = weights.heading_frame
    return out


def retrain(data: Dataset, recipe: Any, checkpoint: str | os.PathLike | None = None) -> Weights:
    """Stage 1's training (``recipe``, its seed) afresh on ``data``: the kept network.
    ``checkpoint``: the trainer's (:func:`swarmcore.training.train`), resumed if it exists."""
    from .nets import load_weights
    from .training import train

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "weights.pt"
        train(data, recipe, out=out, checkpoint=checkpoint)
        return load_weights(out)


def validation_error(weights: Weights, data: Dataset, recipe: Any) -> float:
    """The error stage 1 selects on (the mean of the two outputs' MSE, training units) of
    ``weights`` on ``data``'s validation split: PFSMS's states."""
    import torch

    from .nets import targets
    from .training import _mse, _normalised, _torch_settings

    period = 2.0 * math.pi / recipe.heading_scale if recipe.heading_error == "wrapped" else None
    with _torch_settings(recipe.threads):
        x = _normalised(data, "validation", torch.device("cpu"))
        y = torch.from_numpy(targets(data.validation, recipe.heading_scale, recipe.heading_frame))
        return float(_mse(weights.network(), x, y, period).mean())


# --- 4. evaluation --------------------------------------------------------------------------


class _Compare:
    """An engine recorder: every live robot's decision against PFSMS's on its features."""

    def __init__(self) -> None:
        self.sums = Disagreement()

    def __call__(self, step: Step) -> None:
        live = np.flatnonzero(step.active)
        if len(live) == 0:
            return
        feat = step.feat[live]
        heading, state = expert_labels(feat.reshape(-1, feat.shape[-1]), step.world)
        self.sums = self.sums + Disagreement.of(
            step.heading[live].ravel(), step.next_state[live].ravel(), heading, state
        )


def _evaluate_chunk(args: tuple) -> tuple[np.ndarray, np.ndarray, Disagreement]:
    strategy, world, episodes, seed = args
    rec = _Compare()
    iterations, censored = run_batch(strategy, world, episodes, seed, recorder=rec)
    return iterations, censored, rec.sums


def evaluate(
    strategy: Strategy, world: World, episodes: Episodes, seed: int, workers: int = 1
) -> dict[str, Any]:
    """mI with its 95% interval (clustered by map), censored episodes, and the disagreement
    with PFSMS over every live robot and iteration of ``episodes``.

    The episodes run in fixed chunks of ``EVALUATION_CHUNK``, summed in order, so that the
    sums do not depend on ``workers``."""
    parts = [(strategy, world, episodes.take(slice(a, a + EVALUATION_CHUNK)), seed)
             for a in range(0, len(episodes), EVALUATION_CHUNK)]  # fmt: skip
    if workers == 1 or len(parts) == 1:
        out = [_evaluate_chunk(p) for p in parts]
    else:
        warm_up(strategy, world)
        with ProcessPoolExecutor(workers, mp_context=get_context("fork")) as pool:
            out = list(pool.map(_evaluate_chunk, parts))
    iterations = np.concatenate([o[0] for o in out])
    sums = sum((o[2] for o in out), Disagreement())
    ci = mean_interval(iterations, episodes.maps)
    heading, state = sums.rates()
    return {
        "mI": ci.mean, "ci_low": ci.ci_low, "ci_high": ci.ci_high,
        "censored": int(np.concatenate([o[1] for o in out]).sum()),
        "heading_error": heading, "state_error": state, "rows": sums.rows,
    }  # fmt: skip


# --- the run -------------------------------------------------------------------------------


class RunCheckpoint:
    """A DAgger run's rounds so far, beside its outputs, so that a killed run resumes to the
    bytes of an uninterrupted one: after every round, its row, its labelled samples and its
    network (``checkpoint.round<r>.npz``, ``.pt``), then the state (``checkpoint.json``,
    written last, atomically: a kill while saving leaves the round before); a retraining's own
    trainer checkpoint (``checkpoint.training<r>.pt``) resumes it mid-way. ``identity``: what
    the run is (its config, stage 1's recipe, the data set's sizes, RNS's digest); a state of
    another run is refused."""

    STATE = "checkpoint.json"

    def __init__(self, folder: str | os.PathLike, identity: dict[str, Any]) -> None:
        self.folder = Path(folder)
        self.identity = json.loads(json.dumps(identity, default=_plain))

    def _file(self, what: str, r: int, suffix: str) -> Path:
        return self.folder / f"checkpoint.{what}{r}{suffix}"

    def training(self, r: int) -> Path:
        """The trainer's checkpoint of round ``r``."""
        return self._file("training", r, ".pt")

    def load(self) -> tuple[list[dict[str, Any]], list[Samples], Weights] | None:
        """(rows, each round's samples, the current network) of the rounds done; None if
        there is no state."""
        from .data import load_dataset
        from .nets import load_weights

        path = self.folder / self.STATE
        if not path.is_file():
            return None
        try:
            state = json.loads(path.read_text())
        except ValueError as exc:
            raise ParameterError(
                f"checkpoint {path}: not a DAgger state ({exc}); delete it"
            ) from None
        if state.get("identity") != self.identity:
            raise ParameterError(f"checkpoint {path}: of another DAgger run; delete it to restart")
        done = int(state["rounds_done"])
        added = [load_dataset(self._file("round", r, ".npz")).train for r in range(1, done + 1)]
        return state["rows"], added, load_weights(self._file("round", done, ".pt"))

    def save(self, rows: list[dict[str, Any]], new: Samples, net: Weights, data: Dataset) -> None:
        """Round ``len(rows)`` is done: ``new`` its samples, ``net`` its network."""
        from .data import save_dataset
        from .nets import save_weights

        r = len(rows)
        empty = Samples.empty()
        save_dataset(
            Dataset(new, empty, empty, data.mean, data.std, {}), self._file("round", r, ".npz"),
            compress=False,
        )  # fmt: skip
        save_weights(self._file("round", r, ".pt"), net)
        state = {"identity": self.identity, "rounds_done": r, "rows": rows}
        atomic_write(
            self.folder / self.STATE, lambda p: p.write_text(json.dumps(state, default=_plain))
        )
        self.training(r).unlink(missing_ok=True)

    def remove(self) -> None:
        """Every file of the checkpoint (the run's outputs are written)."""
        for f in self.folder.glob("checkpoint.*"):
            f.unlink()


def _plain(v: Any) -> Any:
    """numpy scalars as Python numbers, for JSON."""
    return v.item() if isinstance(v, np.generic) else str(v)


@dataclass(frozen=True)
class DaggerConfig:
    """What a DAgger run does (the config's ``dagger`` section; docs/dagger.md)."""

    rounds: int = 4
    samples: int = 150_000  # labelled states added per round, after balancing
    share: float = 0.5  # search samples among them (stage 1's balancing)
    per_episode: int = 100  # (iteration, robot) pairs drawn per visited episode
    max_iteration: int = 199  # the last iteration sampled (stage 1's)
    mode: str = "finetune"  # finetune | retrain
    steps: int = 3000  # fine-tuning steps a round
    seed: int = 0  # keys the fine-tunings' batches and dropout masks
    evaluation: tuple[int, int, int, int] = (0, 40, 25, 40)  # (seed, maps, runs, first map)
    maps_per_task: int = 50

    def __post_init__(self) -> None:
        for name in ("rounds", "samples", "per_episode", "max_iteration", "maps_per_task"):
            if int(getattr(self, name)) < 1:
                raise ParameterError(
                    f"dagger.{name}={getattr(self, name)} is out of range (an integer >= 1)"
                )
        if self.steps < 0:
            raise ParameterError(f"dagger.steps={self.steps} is out of range (an integer >= 0)")
        if not 0.0 <= self.share <= 1.0:
            raise ParameterError(f"dagger.share={self.share} is out of range (0..1)")
        if self.mode not in MODES:
            raise ParameterError(
                f"dagger.mode={self.mode!r} is not known (allowed: {', '.join(MODES)})"
            )
        if self.evaluation[1] < 2 or self.evaluation[2] < 1:
            raise ParameterError(
                "dagger.evaluation: at least 2 maps (the interval is clustered by map) and 1 run"
            )


def run_dagger(
    rns: Weights,
    data: Dataset,
    recipe: Any,
    world: World,
    config: DaggerConfig,
    workers: int = 1,
    log: Any = None,
    checkpoint: RunCheckpoint | None = None,
) -> tuple[Weights, list[dict[str, Any]], Dataset]:
    """The rounds of DAgger from ``rns`` (module docstring). ``recipe``: stage 1's
    TrainConfig of RNS (its seed RNS's). Returns the last network, one row per network
    (0 = RNS) and the aggregate data set of the last round. With ``checkpoint``, every round
    is saved there and a saved run goes on from its last round."""
    log = log or _log
    ev_seed, ev_maps, ev_runs, ev_first = config.evaluation
    episodes = Episodes.grid(ev_seed, ev_maps, ev_runs, ev_first)
    pfsms = evaluate(PFSMS(), world, episodes, ev_seed, workers)
    bound = travel_time_bound(
        world.robots, world.targets, world.collect, grid_spacing=world.grid_spacing
    )
    sample_world = replace(world, obstacles=0)
    added: list[Samples] = []
    rows: list[dict[str, Any]] = []
    current = rns
    saved = checkpoint.load() if checkpoint is not None else None
    if saved is not None:
        rows, added, current = saved
        log.info("resumed from %s: %d rounds done", checkpoint.folder, len(rows))
    aggregate = replace(data, train=Samples.concat([data.train, *added])) if added else data
    for r in range(len(rows), config.rounds + 1):
        t0 = time.perf_counter()
        learner = MLP(params={"weights": current})
        ev = evaluate(learner, world, episodes, ev_seed, workers)
        row = {
            "network": r, "mode": config.mode, "added": sum(len(a) for a in added),
            "aggregate": len(aggregate.train),
            "validation_error": validation_error(current, data, recipe), **ev,
            "pfsms_mI": pfsms["mI"], "pfsms_ci_low": pfsms["ci_low"],
            "pfsms_ci_high": pfsms["ci_high"], "bound": bound,
        }  # fmt: skip
        if r == config.rounds:
            row.update(visit_heading_error=math.nan, visit_state_error=math.nan, episodes=0)
            row["seconds"] = round(time.perf_counter() - t0, 3)
            rows.append(row)
            log.info("network %d: mI %.2f, disagreement %.3f rad / %.3f", r, ev["mI"],
                     ev["heading_error"], ev["state_error"])  # fmt: skip
            break
        new, seen, n_episodes = visit(
            learner, sample_world, data, run=r + 1, samples=config.samples, share=config.share,
            per_episode=config.per_episode, max_iteration=config.max_iteration,
            maps_per_task=config.maps_per_task, workers=workers,
        )  # fmt: skip
        h, s = seen.rates()
        row.update(visit_heading_error=h, visit_state_error=s, episodes=n_episodes)
        added.append(new)
        aggregate = replace(data, train=Samples.concat([data.train, *added]))
        if config.mode == "finetune":
            current = fine_tune(
                current, aggregate, recipe, steps=config.steps,
                start=recipe.max_steps + r * config.steps, seed=config.seed, round_=r,
            )  # fmt: skip
        else:
            ck = checkpoint.training(r + 1) if checkpoint is not None else None
            current = retrain(aggregate, recipe, checkpoint=ck)
        row["seconds"] = round(time.perf_counter() - t0, 3)
        rows.append(row)
        if checkpoint is not None:
            checkpoint.save(rows, new, current, data)
        log.info(
            "network %d: mI %.2f, disagreement %.3f rad / %.3f on its evaluation, %.3f / %.3f "
            "on its %d visited episodes; round %d trained on %d rows", r, ev["mI"],
            ev["heading_error"], ev["state_error"], h, s, n_episodes, r + 1, len(aggregate.train),
        )  # fmt: skip
    return current, rows, aggregate


__all__ = [
    "DaggerConfig", "Disagreement", "RunCheckpoint", "evaluate", "expert_labels", "fine_tune",
    "heading_difference", "retrain", "run_dagger", "training_maps", "visit",
]  # fmt: skip
