"""The two learning stages as workflow artefacts (paper §4.2-4.3, docs/design.md §5.1-5.4).

Each function here is the body of one Snakemake rule (``workflow/rules/learning.smk``):

* :func:`make_dataset`: PFSMS's behaviour data set (§4.2.1), :mod:`swarmcore.dataset`;
* :func:`train_group`: a group of networks (§4.2.2-4.2.3) in one job, each type's as one
  batched ensemble (:func:`swarmcore.training.train_ensemble`), resumable from its checkpoint;
  :func:`extract_network` gives each network its own artefact;
* :func:`network_table`: Table 3, the errors and the simulated mI and dI of every network,
  averaged per type, beside the paper's;
* :func:`select_network`: RNS, the ReLU_NoSAE network with the lowest simulated mI (§4.2.4);
* :func:`evolve`: the second stage (§4.3), GFWA (or, beyond the paper, separable CMA-ES) on
  the 258 values of RNS's last layer; the result is RNSE, and the run's curve is Fig. 5.

The networks are simulated by the sweep rule's :func:`swarmcore.cells.run_cell` with the
weights file as an input, so Table 3's evaluations and the sweeps of RNS and RNSE are cells
like any other.

Noise in stage 2 (docs/evolution.md §3): a candidate's fitness is its mean iterations over a
fixed set of episodes (``fitness_seed``, ``maps x runs_per_map``), the same episodes for every
candidate of the run (common random numbers). The recorded best therefore carries the winner's
curse; the incumbent is re-measured on fresh maps (the evaluation maps of the sweeps, seed
``remeasure_seed``) at a few generations, and RNSE is only ever reported from such fresh runs.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import fields
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .errors import ParameterError
from .io import atomic_write, write_json

_log = logging.getLogger(__name__)

#: What :func:`train_network` takes from a train spec besides the TrainConfig fields.
_TRAIN_META = ("network",)


def train_config(spec: Mapping[str, Any], threads: int = 1, device: str | None = None) -> Any:
    """The :class:`swarmcore.recipe.TrainConfig` of a train spec; unknown keys are refused."""
    from .recipe import TrainConfig

    known = {f.name for f in fields(TrainConfig)} - {"threads", "device"}
    cfg = {k: v for k, v in spec.items() if k not in _TRAIN_META}
    unknown = sorted(set(cfg) - known)
    if unknown:
        raise ParameterError(
            f"train: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(known))})"
        )
    return TrainConfig(**cfg, threads=int(threads), device=device)


# --------------------------------------------------------------------------------------------
# Stage 1


def make_dataset(
    spec: Mapping[str, Any], out: str | os.PathLike, summary: str | os.PathLike, workers: int = 1
) -> dict[str, Any]:
    """Build the balanced, split data set of ``spec`` into ``out``.

    ``spec`` holds build_dataset's keywords, ``world`` as a dict of World fields and
    ``first_robots`` as a list.
    """
    from .data import save_dataset
    from .dataset import build_dataset
    from .world import World

    kw = dict(spec)
    if "world" in kw:
        kw["world"] = World(**kw["world"])
    if "first_robots" in kw:
        kw["first_robots"] = tuple(int(n) for n in kw["first_robots"])
    ds = build_dataset(**kw, workers=int(workers))
    save_dataset(ds, out)
    write_json(summary, ds.info)
    return ds.info


def train_group(
    spec: Mapping[str, Any],
    dataset: str | os.PathLike,
    out: str | os.PathLike,
    summary: str | os.PathLike,
    threads: int = 1,
) -> list[dict[str, Any]]:
    """Train a group of networks in one job (``train.group``): per net type of ``spec``, its
    seeds as one :class:`swarmcore.training.Ensemble`, the types one after another.

    ``spec``: ``networks`` (names "<type>/<seed>"), ``device`` and TrainConfig's recipe
    fields. Writes every kept network to ``out`` (:func:`swarmcore.nets.save_networks`) and
    the trainings' records to ``summary`` (JSON, one per network, in ``networks``' order). A
    killed job resumes from the checkpoint of the type it was training (``checkpoint-<type>.pt``
    beside ``out``, removed with the type's end) and ends with the same weights. The weights
    are bitwise those of one job per network: the grouping is a schedule, not a recipe.
    """
    import tempfile

    from .data import load_dataset
    from .nets import load_weights, save_networks
    from .training import train_ensemble

    names = list(spec["networks"])
    recipe = {k: v for k, v in spec.items() if k not in ("networks", "device")}
    by_type: dict[str, list[int]] = {}
    for name in names:
        net_type, _, seed = name.partition("/")
        by_type.setdefault(net_type, []).append(int(seed))
    data = load_dataset(dataset)
    folder = Path(out).parent
    records: dict[str, dict[str, Any]] = {}
    weights = {}
    with tempfile.TemporaryDirectory() as tmp:
        for net_type, seeds in by_type.items():
            configs = [
                train_config(
                    {**recipe, "net_type": net_type, "seed": k}, threads, spec.get("device")
                )
                for k in seeds
            ]
            outs = [Path(tmp) / f"{net_type}-{k}.pt" for k in seeds]
            checkpoint = folder / f"checkpoint-{net_type}.pt"
            _log.info("training %s, seeds %s, as one ensemble", net_type, seeds)
            results = train_ensemble(data, configs, outs=outs, checkpoint=checkpoint)
            for k, path, res in zip(seeds, outs, results, strict=True):
                name = f"{net_type}/{k}"
                weights[name] = load_weights(path)
                records[name] = {"network": name, **res.as_dict()}
                _log.info(
                    "%s: validation error %.5f at step %d of %d", name, res.validation_error,
                    res.best_step, res.steps,
                )  # fmt: skip
            checkpoint.unlink(missing_ok=True)
    save_networks(out, {n: weights[n] for n in names})
    write_json(summary, [records[n] for n in names])
    return [records[n] for n in names]


def extract_network(
    spec: Mapping[str, Any],
    networks: str | os.PathLike,
    trainings: str | os.PathLike,
    out: str | os.PathLike,
    summary: str | os.PathLike,
) -> dict[str, Any]:
    """One network of a group's training (``spec['network']``): its weights file, the same
    bytes as a job of its own writes (:func:`swarmcore.nets.save_weights`), and its record."""
    from .nets import load_networks, save_weights

    name = spec["network"]
    group = load_networks(networks)
    if name not in group:
        raise ParameterError(f"train: {name!r} is not among the group's {sorted(group)}")
    record = next(r for r in json.loads(Path(trainings).read_text()) if r["network"] == name)
    save_weights(out, group[name])
    write_json(summary, record)
    return record


def _cell_stats(path: str | os.PathLike) -> dict[str, Any]:
    from .metrics import cell_summary

    return cell_summary(pd.read_csv(path))


def network_rows(
    trainings: Sequence[str | os.PathLike], cells: Sequence[str | os.PathLike]
) -> pd.DataFrame:
    """One row per network: type, seed, errors (training units and radians), mI, dI."""
    if len(trainings) != len(cells):
        raise ValueError(f"{len(trainings)} trainings but {len(cells)} evaluations")
    rows = []
    for t, c in zip(trainings, cells, strict=True):
        rec = json.loads(Path(t).read_text())
        rad = rec["errors_radians"]
        rows.append(
            {
                "network": rec["net_type"],
                "seed": rec["seed"],
                "train_error": rec["train_error"],
                "vali_error": rec["validation_error"],
                "test_error": rec["test_error"],
                "train_error_rad": rad["train"],
                "vali_error_rad": rad["validation"],
                "test_error_rad": rad["test"],
                "best_step": rec["best_step"],
                "steps": rec["steps"],
                **_cell_stats(c),
            }
        )
    return pd.DataFrame(rows)


def network_table(
    trainings: Sequence[str | os.PathLike],
    cells: Sequence[str | os.PathLike],
    paper: str | os.PathLike,
    out: str | os.PathLike,
    networks_out: str | os.PathLike,
) -> pd.DataFrame:
    """Table 3: per network type the mean errors, mI and dI of its networks, beside the paper's.

    The paper's Table 3 does not say whether a type's row is one network or an average of its
    ten; we give the mean over the type's networks (``networks`` of them, ``episodes`` in all)
    and, per network, everything in ``networks_out``. mI and dI of a type are the mean of its
    networks' mI and dI.
    Errors are the MSE on (heading / pi, state) and also with the heading in radians
    (``*_rad``); the paper's units are not stated. Training times are not part of the tables
    (a rebuild must give the same bytes); they are in each train job's provenance and log.
    """
    per = network_rows(trainings, cells)
    atomic_write(networks_out, lambda p: per.round(6).to_csv(p, index=False))
    cols = ["train_error", "vali_error", "test_error", "train_error_rad", "vali_error_rad"]
    cols += ["test_error_rad", "mI", "dI", "censored"]
    agg = per.groupby("network", sort=False)[cols].mean()
    agg["networks"] = per.groupby("network", sort=False).size()
    agg["episodes"] = per.groupby("network", sort=False)["episodes"].sum()
    agg["best_mI"] = per.groupby("network", sort=False)["mI"].min()
    agg = agg.reset_index()
    ref = pd.read_csv(paper).drop(columns=["activation", "sae"], errors="ignore")
    ref = ref.rename(columns={c: f"paper_{c}" for c in ref.columns if c != "network"})
    df = agg.merge(ref, on="network", how="left")
    for m in ("mI", "dI"):
        df[f"rel_{m}"] = 100.0 * (df[m] - df[f"paper_{m}"]) / df[f"paper_{m}"]
    order = {n: i for i, n in enumerate(ref["network"])}
    df = df.sort_values("network", key=lambda c: c.map(order)).reset_index(drop=True)
    df = df.round(4)
    atomic_write(out, lambda p: df.to_csv(p, index=False))
    return df


def select_network(
    spec: Mapping[str, Any],
    weights: Sequence[str | os.PathLike],
    trainings: Sequence[str | os.PathLike],
    cells: Sequence[str | os.PathLike],
    out: str | os.PathLike,
    summary: str | os.PathLike,
) -> dict[str, Any]:
    """RNS (§4.2.4): of the networks of ``spec['network']``, the one with the lowest simulated mI.

    Ties go to the lower seed. The chosen weights are copied to ``out``; ``summary`` names the
    choice and every candidate's mI.
    """
    per = network_rows(trainings, cells)
    want = spec["network"]
    cand = per.index[per["network"] == want].tolist()
    if not cand:
        raise ParameterError(
            f"select: no network of type {want!r} among {sorted(set(per.network))}"
        )
    best = min(cand, key=lambda i: (per.loc[i, "mI"], per.loc[i, "seed"]))
    data = Path(weights[best]).read_bytes()
    atomic_write(out, lambda p: p.write_bytes(data))
    record = {
        "network": want,
        "chosen_seed": int(per.loc[best, "seed"]),
        "chosen_mI": float(per.loc[best, "mI"]),
        "source": os.fspath(weights[best]),
        "candidates": per.loc[cand, ["seed", "mI", "dI", "vali_error"]].to_dict("records"),
    }
    write_json(summary, record)
    return record


# --------------------------------------------------------------------------------------------
# Stage 2


class _Fitness:
    """Mean iterations of candidate last layers over a block of episodes, a call at a time.

    Block b is ``maps`` maps of the fitness seed from map ``b * maps`` on, ``runs`` runs each:
    block 0 is the paper's fixed sample, and the "resampled" protocol draws a new block for
    every measurement it makes (docs/evolution.md §3.2). All candidates of one call share the
    block (common random numbers); their episodes are spread over ``workers`` forked
    processes, each running whole candidates, so the values do not depend on ``workers``.
    """

    def __init__(self, weights: Any, world: Any, maps: int, runs: int, seed: int, workers: int):
        self.weights = weights
        self.world = world
        self.maps, self.runs = int(maps), int(runs)
        self.seed = seed
        self.workers = max(1, int(workers))
        self.calls = 0

    def episodes(self, block: int, blocks: int = 1) -> Any:
        """Blocks ``block`` ... ``block + blocks - 1``: their maps are consecutive."""
        from .engine import Episodes

        return Episodes.grid(self.seed, self.maps * blocks, self.runs, first_map=block * self.maps)

    def strategy(self, head: np.ndarray) -> Any:
        from .strategies import make

        return make("mlp", weights=self.weights.with_head(head))

    def __call__(self, X: np.ndarray, block: int = 0, blocks: int = 1) -> np.ndarray:
        from .engine import run_batch, warm_up

        self.calls += 1
        episodes = self.episodes(block, blocks)
        strategies = [self.strategy(x) for x in np.atleast_2d(X)]
        warm_up(strategies[0], self.world)
        tasks = [(s, k) for k, s in enumerate(strategies)]
        if self.workers == 1 or len(tasks) == 1:
            its = [run_batch(s, self.world, episodes, self.seed)[0] for s, _ in tasks]
        else:
            ctx = get_context("fork")
            args = [(s, self.world, episodes, self.seed) for s, _ in tasks]
            with ProcessPoolExecutor(min(self.workers, len(args)), mp_context=ctx) as pool:
                its = [r[0] for r in pool.map(_run_one, args)]
        return np.array([float(np.mean(i)) for i in its])


def _run_one(args: tuple) -> tuple[np.ndarray, np.ndarray]:
    from .engine import run_batch

    strategy, world, episodes, seed = args
    return run_batch(strategy, world, episodes, seed)


def _race(spec: Mapping[str, Any]) -> dict[str, int]:
    """GFWA's race settings under the "raced" protocol (docs/evolution.md §3.6); none otherwise."""
    if spec.get("protocol") != "raced":
        return {}
    race = spec["race"]
    return {"challengers": int(race["challengers"]), "confirm_blocks": int(race["blocks"])}


def _gfwa_run(
    f: _Fitness, x0: np.ndarray, spec: Mapping[str, Any], checkpoint: Path | None
) -> tuple[Any, list[dict[str, Any]]]:
    """GFWA with the incumbent of every generation; resumable from ``checkpoint``."""
    from .gfwa import GFWA

    opt = GFWA(
        x0,
        budget=int(spec["budget"]),
        amplitude=float(spec["amplitude"]),
        sparks=int(spec["sparks"]),
        sigma=float(spec["sigma"]),
        seed=int(spec["seed"]),
        protocol=spec.get("protocol", "fixed"),
        **_race(spec),
    )
    incumbents: list[list[float]] = []
    if checkpoint is not None and checkpoint.exists():
        state = json.loads(checkpoint.read_text())
        resumed = GFWA.from_state(state["gfwa"])
        if json.loads(json.dumps(opt.config())) != resumed.config():
            raise ParameterError(f"checkpoint {checkpoint} belongs to another run; delete it")
        opt, incumbents = resumed, state["incumbents"]
        _log.info(
            "resumed from %s: %d generations done, %d of %d evaluations",
            checkpoint, opt.generation, opt.evaluations, opt.budget,
        )  # fmt: skip
    while not opt.done:
        opt.tell(f(opt.ask(), opt.block, opt.blocks))
        while len(incumbents) < len(opt.history):  # a generation ended: keep its firework
            incumbents.append(opt.x.tolist())
        if checkpoint is not None:
            state = {"gfwa": opt.state_dict(), "incumbents": incumbents}
            _write_text(checkpoint, json.dumps(state))
    res = opt.result()
    return res, [
        {"generation": r["generation"], "evaluations": r["evaluations"], "best": r["best"],
         "amplitude": r["amplitude"], "x": incumbents[k]}
        for k, r in enumerate(res.history)
    ]  # fmt: skip


def _digest(X: np.ndarray) -> str:
    """SHA-256 of ``X`` as contiguous float64: which candidates (or which x0) a record is of."""
    return hashlib.sha256(np.ascontiguousarray(X, dtype=np.float64).tobytes()).hexdigest()


class _Replayed:
    """A fitness whose calls are recorded in ``checkpoint`` and replayed from it after a kill.

    pycma's state is not written down (only its pickle would hold it, and nothing here loads
    pickles); but a run is a deterministic function of its seed and of the values it is told.
    So each call's values are kept, with a digest of the candidates asked; a resumed run asks
    the same candidates in the same order, gets the recorded values without simulating, and
    goes on exactly as the uninterrupted run. A digest that differs (another run, other code)
    stops it with a message.
    """

    def __init__(self, f: Any, checkpoint: Path | None, identity: Any):
        self.f, self.checkpoint = f, checkpoint
        self.identity = json.loads(json.dumps(identity, sort_keys=True))
        self.calls: list[dict[str, Any]] = []
        self.replayed = 0
        if checkpoint is not None and checkpoint.exists():
            state = json.loads(checkpoint.read_text())
            if state.get("identity") != self.identity:
                raise ParameterError(f"checkpoint {checkpoint} belongs to another run; delete it")
            self.calls = state["calls"]
            _log.info("resumed from %s: %d recorded calls to replay", checkpoint, len(self.calls))

    def __call__(self, X: np.ndarray, block: int = 0, blocks: int = 1) -> np.ndarray:
        X = np.atleast_2d(X)
        digest = _digest(X)
        k = self.replayed
        if k < len(self.calls):
            if self.calls[k]["x"] != digest:
                raise ParameterError(
                    f"checkpoint {self.checkpoint}: call {k} asks other candidates than the "
                    "recorded run did; delete it"
                )
            self.replayed += 1
            return np.array(self.calls[k]["y"], dtype=np.float64)
        y = np.asarray(self.f(X, block, blocks), dtype=np.float64)
        self.calls.append({"x": digest, "y": y.tolist()})  # floats round-trip exactly in JSON
        self.replayed += 1
        if self.checkpoint is not None:
            state = {"identity": self.identity, "calls": self.calls}
            _write_text(self.checkpoint, json.dumps(state))
        return y


def _sep_cma_run(
    f: _Fitness, x0: np.ndarray, spec: Mapping[str, Any], checkpoint: Path | None
) -> tuple[Any, list[dict[str, Any]]]:
    """pycma's separable CMA-ES on the same budget (docs/evolution.md §4).

    Resumable from ``checkpoint`` by replaying the recorded fitness values (:class:`_Replayed`).
    The population is ``sparks + 1`` under the paper's fixed sample (GFWA's evaluations per
    generation) and ``sparks + 2`` under "resampled", where the mean is measured beside it:
    the ``sparks + 3`` GFWA spends there, its challenger and firework included. Under "raced"
    it is ``sparks + 1``, measured with the mean on as many blocks as a GFWA generation's
    evaluations pay for.
    """
    from .gfwa import generation_cost, minimize_sep_cma

    protocol = spec.get("protocol", "fixed")
    popsize, blocks = int(spec["sparks"]) + (1 if protocol == "fixed" else 2), 1
    if protocol == "raced":
        # docs/evolution.md §3.6: a GFWA generation's evaluations spent as a population of
        # sparks + 1 and the mean, each on as many blocks as fit (4 at the default's 11
        # sparks, 3 challengers and 10 blocks: 52 = 13 x 4)
        popsize = int(spec["sparks"]) + 1
        blocks = generation_cost(protocol, int(spec["sparks"]), **_race(spec)) // (popsize + 1)
    identity = {
        "spec": {k: v for k, v in spec.items() if k != "remeasure"},
        "x0": _digest(x0),
    }
    replayed = _Replayed(f, checkpoint, identity)
    res = minimize_sep_cma(
        replayed,
        x0,
        budget=int(spec["budget"]),
        sigma0=float(spec["amplitude"]),
        popsize=popsize,
        seed=int(spec["seed"]),
        protocol=protocol,
        blocks=blocks,
    )
    return res, [
        {"generation": r["generation"], "evaluations": r["evaluations"], "best": r["best"],
         "amplitude": r["amplitude"], "x": r["x"]}
        for r in res.history
    ]  # fmt: skip


def _write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda p: p.write_text(text))


def remeasure_generations(generations: int, points: int) -> list[int]:
    """``points`` generations spread evenly over 0..generations, both ends included."""
    if points < 2 or generations < 1:
        return [0, generations] if generations else [0]
    return sorted({int(round(v)) for v in np.linspace(0, generations, points)})


def evolve(
    spec: Mapping[str, Any],
    weights: str | os.PathLike,
    out: str | os.PathLike,
    history: str | os.PathLike,
    summary: str | os.PathLike,
    checkpoint: str | os.PathLike | None = None,
    workers: int = 1,
) -> dict[str, Any]:
    """Stage 2 (§4.3): optimise the last layer of ``weights``; write RNSE, the curve and a summary.

    ``spec``: ``optimiser`` (gfwa | sep-cma), ``budget`` (evaluations, x0's included),
    ``amplitude`` (GFWA's initial amplitude, sep-CMA's sigma0), ``sparks`` (GFWA's sparks;
    sep-CMA's population is sparks + 1, the evaluations of one GFWA generation), ``sigma``
    (GFWA's guide share), ``seed``; ``world``; the fitness episodes ``fitness`` {seed, maps,
    runs_per_map}; the fresh re-measurements ``remeasure`` {seed, maps, runs_per_map, points}.
    ``history`` (CSV) has one row per generation: evaluations, the recorded best (on the
    fitness episodes), the amplitude and, at the re-measured generations, the incumbent's mI,
    its 95% interval clustered by map (:func:`swarmcore.stats.mean_interval`) and dI on the
    fresh episodes. ``spec["protocol"]`` (absent: "fixed") is how candidates
    are measured (docs/evolution.md §3), ``spec["race"]`` {challengers, blocks} the raced
    protocol's confirmation (§3.6).
    """
    from .engine import simulate
    from .nets import load_weights, save_weights
    from .stats import mean_interval
    from .world import World

    base = load_weights(weights)
    world = World(**spec["world"])
    fit = spec["fitness"]
    f = _Fitness(base, world, int(fit["maps"]), int(fit["runs_per_map"]), int(fit["seed"]), workers)
    x0 = base.head()
    ck = Path(checkpoint) if checkpoint is not None else None
    if spec["optimiser"] == "gfwa":
        res, gens = _gfwa_run(f, x0, spec, ck)
    elif spec["optimiser"] == "sep-cma":
        res, gens = _sep_cma_run(f, x0, spec, ck)
    else:
        raise ParameterError(f"optimiser={spec['optimiser']!r} is not known (gfwa, sep-cma)")
    fresh = spec["remeasure"]
    at = set(remeasure_generations(len(gens) - 1, int(fresh["points"])))
    rows = []
    for g in gens:
        row = {k: g[k] for k in ("generation", "evaluations", "best", "amplitude")}
        row.update(dict.fromkeys(("fresh_mI", "fresh_ci_low", "fresh_ci_high", "fresh_dI"), np.nan))
        if g["generation"] in at:
            r = simulate(
                "mlp",
                weights=base.with_head(np.asarray(g["x"])),
                world=world,
                maps=int(fresh["maps"]),
                runs_per_map=int(fresh["runs_per_map"]),
                seed=int(fresh["seed"]),
                workers=int(workers),
            )
            ci = mean_interval(r.iterations, r.maps)
            row.update(
                fresh_mI=r.mI, fresh_ci_low=ci.ci_low, fresh_ci_high=ci.ci_high, fresh_dI=r.dI
            )
        rows.append(row)
    df = pd.DataFrame(rows)
    evolved = base.with_head(res.x)
    save_weights(out, evolved)
    atomic_write(history, lambda p: df.to_csv(p, index=False))
    last = df.dropna(subset=["fresh_mI"]).iloc[-1]
    first = df.dropna(subset=["fresh_mI"]).iloc[0]
    record = {
        "optimiser": spec["optimiser"],
        "evaluations": int(res.nfev),
        "generations": int(len(gens) - 1),
        "recorded_start": float(df["best"].iloc[0]),
        "recorded_best": float(res.fun),
        "fresh_start_mI": float(first["fresh_mI"]),
        "fresh_final_mI": float(last["fresh_mI"]),
        "message": res.message,
    }
    write_json(summary, record)
    if ck is not None:
        ck.unlink(missing_ok=True)
    return record


# --------------------------------------------------------------------------------------------
# Beyond the paper: DAgger (docs/dagger.md)

#: The columns of a DAgger run's rounds table, one row per network (0 = RNS).
DAGGER_COLUMNS = (
    "network", "mode", "added", "aggregate", "episodes", "visit_heading_error",
    "visit_state_error", "validation_error", "heading_error", "state_error", "rows", "mI",
    "ci_low", "ci_high", "censored", "pfsms_mI", "pfsms_ci_low", "pfsms_ci_high", "bound",
)  # fmt: skip


def dagger(
    spec: Mapping[str, Any],
    dataset: str | os.PathLike,
    weights: str | os.PathLike,
    selection: str | os.PathLike,
    out: str | os.PathLike,
    rounds: str | os.PathLike,
    summary: str | os.PathLike,
    workers: int = 1,
    checkpoint: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """RNS improved by DAgger on its own states (:mod:`swarmcore.dagger`): RNSD.

    ``spec``: ``rounds``, ``samples``, ``per_episode``, ``mode`` (finetune | retrain),
    ``steps``, ``threads`` (torch's, for the stage's trainings), ``seed``, ``evaluation``
    {seed, maps, runs_per_map, first_map}, ``recipe`` (stage 1's TrainConfig fields and
    ``net_type``; the seed is RNS's, read from ``selection``) and ``world``. The balancing
    share and the last sampled iteration are the data set's own. Writes the last network to
    ``out``, one row per network (:data:`DAGGER_COLUMNS`) to ``rounds`` and the run's
    record, its timings included, to ``summary``. ``checkpoint``: a folder for the run's
    rounds (:class:`swarmcore.dagger.RunCheckpoint`), resumed from and emptied at the end.
    """
    from dataclasses import asdict

    from .dagger import DaggerConfig, RunCheckpoint, run_dagger
    from .data import load_dataset
    from .nets import load_weights, save_weights
    from .world import World

    data = load_dataset(dataset)
    chosen = json.loads(Path(selection).read_text())["chosen_seed"]
    recipe = train_config({**spec["recipe"], "seed": int(chosen)}, threads=int(spec["threads"]))
    ev = spec["evaluation"]
    config = DaggerConfig(
        rounds=int(spec["rounds"]), samples=int(spec["samples"]),
        share=float(data.info["share_requested"]), per_episode=int(spec["per_episode"]),
        max_iteration=int(data.info["max_iteration"]), mode=str(spec["mode"]),
        steps=int(spec["steps"]), seed=int(spec["seed"]),
        evaluation=(int(ev["seed"]), int(ev["maps"]), int(ev["runs_per_map"]),
                    int(ev["first_map"])),
    )  # fmt: skip
    ck = None
    if checkpoint is not None:
        identity = {
            "config": asdict(config), "recipe": recipe.identity(),
            "data": [len(data.train), len(data.validation), len(data.test)],
            "rns": hashlib.sha256(Path(weights).read_bytes()).hexdigest(),
        }  # fmt: skip
        ck = RunCheckpoint(checkpoint, identity)
    net, rows, aggregate = run_dagger(
        load_weights(weights), data, recipe, World(**spec["world"]), config, int(workers),
        checkpoint=ck,
    )  # fmt: skip
    save_weights(out, net)
    df = pd.DataFrame(rows)
    atomic_write(rounds, lambda p: df[list(DAGGER_COLUMNS)].to_csv(p, index=False))
    record = {
        "mode": config.mode,
        "rounds": config.rounds,
        "rns_seed": int(chosen),
        "rns_mI": float(df["mI"].iloc[0]),
        "rnsd_mI": float(df["mI"].iloc[-1]),
        "pfsms_mI": float(df["pfsms_mI"].iloc[0]),
        "aggregate": int(len(aggregate.train)),
        "seconds": [float(s) for s in df["seconds"]],
    }
    write_json(summary, record)
    if ck is not None:
        ck.remove()
    return record
