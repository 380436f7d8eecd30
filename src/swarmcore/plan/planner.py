"""The planner: a config and the registry -> the DAG of hash-keyed artefacts.

:class:`Planner` reads the artefacts of :mod:`swarmcore.plan.registry` and a (schema-valid)
config and adds to a :class:`~swarmcore.store.Store` every artefact they need, each keyed by
its rule, parameters, inputs and code (docs/store.md): the learning chain of stages 1 and 2,
one cell per strategy and world, the tables, figures, Markdown copies and the report. The
keys are computed from the config and the source tree alone, when Snakemake parses the
workflow.

A cell is a function of its world, strategy, episodes and seed only, not of the sweep that
asks for it: the 50-robot cell of the population sweep, the 10-target cell of the target
sweep and the 10-collection-times cell of the collection sweep are one artefact, computed
once. Every cell uses the config's ``seed``, so all strategies and all settings run on the
same maps (common random numbers, which the paired comparisons of the paper want).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import store
from ..compare import REFERENCE, comparable_config
from ..errors import ConfigError, ParameterError
from ..gfwa import run_budget
from ..metrics import TESTED, order, setting_value, without_obstacles
from ..world import World
from . import registry as reg
from .checks import PAPER_VALUES, check_learning, check_paper_values, check_strategies
from .scale import below_default
from .stages import STAGES, StageCode, code_stage


@dataclass
class Plan:
    """What a config asks for: the store, the published names and the targets."""

    store: store.Store
    tables: dict[str, store.Artefact] = field(default_factory=dict)
    figures: dict[str, store.Artefact] = field(default_factory=dict)
    markdown: dict[str, store.Artefact] = field(default_factory=dict)
    report: store.Artefact | None = None
    verify: store.Artefact | None = None
    targets: dict[str, list[str]] = field(default_factory=dict)
    #: The artefact behind each published file of :attr:`targets`.
    sources: dict[str, store.Artefact] = field(default_factory=dict)
    #: Where the config asks for less than the default config (config/config.yaml), one
    #: phrase each (:func:`~swarmcore.plan.scale.below_default`); empty at the default
    #: scale or above it. The report judges no claim of the paper when it is not empty.
    below_default: list[str] = field(default_factory=list)

    def files(self, target: str) -> list[str]:
        """The published files a target stands for.

        ``all`` is every target of the paper; the targets beyond it
        (:data:`~swarmcore.plan.registry.BEYOND_TARGETS`) are asked for by name.
        """
        if target == "all":
            paper = [t for t in self.targets if t not in reg.BEYOND_TARGETS]
            return sorted({f for t in paper for f in self.targets[t]})
        return self.targets[target]

    def published_source(self, kind: str, name: str) -> store.Artefact:
        """The artefact behind ``results/tables/<name>.csv`` (``.md``) or
        ``results/figures/<name>.*``: ``kind`` is ``table``, ``markdown`` or ``figure``."""
        table = {"table": self.tables, "figure": self.figures, "markdown": self.markdown}[kind]
        if name not in table:
            known = ", ".join(sorted(table))
            raise KeyError(f"there is no published {kind} {name!r} (known: {known})")
        return table[name]

    def lost(self, target: str, base: str | os.PathLike = ".") -> list[str]:
        """The missing files of artefacts that a complete artefact of ``target`` was made
        from (for example a deleted ``weights.pt`` behind existing cells).

        Snakemake would not rebuild them: a job whose outputs all exist does not run, so
        nothing asks for its missing input. A target rule that lists them has them rebuilt,
        and the jobs made from them rerun, being older; nothing is listed after a clean
        build. Paths relative to ``base``, the workflow's working directory."""
        base = Path(base)
        exists: dict[str, bool] = {}

        def present(path: str) -> bool:
            if path not in exists:
                exists[path] = (base / path).is_file()
            return exists[path]

        lost: set[str] = set()
        seen: set[str] = set()
        todo = [self.sources[f] for f in self.files(target)]
        while todo:
            a = todo.pop()
            if a.full_key in seen:
                continue
            seen.add(a.full_key)
            complete = all(present(p) for p in a.output_paths().values())
            for v in a.inputs.values():
                for u in v if isinstance(v, list | tuple) else [v]:
                    if isinstance(u, store.Output):
                        u = u.artefact
                    if not isinstance(u, store.Artefact):
                        continue  # a source file of the checkout, not the store's
                    if complete:
                        lost.update(p for p in u.output_paths().values() if not present(p))
                    todo.append(u)
        return sorted(lost)


class Planner:
    """Builds the :class:`Plan` of one config (:meth:`build`).

    ``repo`` is the checkout whose ``src/`` code is fingerprinted and whose
    ``workflow/scripts`` and ``config/paper_values`` are read; paths in the result are
    relative to it (Snakemake's working directory).
    """

    def __init__(
        self, config: Mapping[str, Any], repo: str | os.PathLike = ".", root: str = "results/store"
    ) -> None:
        self.config = config
        self.repo = Path(repo)
        self.root = root
        self.code = StageCode(self.repo)
        self.strategies = check_strategies(config)
        check_learning(config)
        check_paper_values(self.repo)
        self.store = store.Store()
        self.plan = Plan(store=self.store)
        self.seed = int(config["seed"])
        self.episodes = {
            "maps": int(config["maps"]),
            "runs_per_map": int(config["runs_per_map"]),
            "first_map": 0,
        }
        self.learned: dict[str, store.Artefact] = {}
        self.sweep_tables: dict[str, store.Artefact] = {}
        self.slopes: dict[str, store.Artefact] = {}
        #: The tables and figures the targets beyond the paper publish (set by :meth:`build`).
        self.beyond: set[str] = set()

    # -- building blocks --------------------------------------------------------------------

    def add(
        self,
        rule: str,
        params: Mapping[str, Any],
        inputs: Mapping[str, Any] | None = None,
        seeds: Mapping[str, Any] | None = None,
    ) -> store.Artefact:
        """The artefact of ``rule`` with these parameters and inputs, added to the store; its
        code is the rule's fingerprint (per strategy where the rule runs one) and its files
        are the rule's (:data:`~swarmcore.plan.stages.STAGES`)."""
        return self.store.add(
            store.Artefact(
                rule,
                params,
                inputs or {},
                self.code[code_stage(rule, params)],
                STAGES[rule].files,
                seeds=seeds or {},
                root=self.root,
            )
        )

    def paper(self, name: str) -> store.Source:
        """A file of the paper's values, ``config/paper_values/<name>``."""
        return store.Source.of(Path(PAPER_VALUES) / name, base=self.repo)

    def world(self, **over: Any) -> dict[str, Any]:
        """The sweeps' default world (50 robots, 10 targets, 10 collection times, no
        obstacles), with ``over`` changed."""
        d = self.config["defaults"]
        world = {
            "robots": int(d["robots"]),
            "targets": int(d["targets"]),
            "collect": int(d["collect"]),
            "obstacles": 0,
            "max_iters": int(self.config["max_iters"]),
            "grid_spacing": float(self.config["grid_spacing"]),
        }
        world.update(over)
        return world

    def checked(self, world: dict[str, Any], where: str) -> dict[str, Any]:
        """``world``, which the config asks for at ``where``, if :class:`World` admits it (a
        start grid inside the map, room for the obstacles); a :class:`ConfigError` naming
        ``where`` otherwise, when the workflow is parsed rather than when a job runs."""
        try:
            World(**world)
        except ParameterError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        return world

    def cell(
        self,
        strategy: str,
        world: dict[str, Any],
        *,
        weights: store.Artefact | None = None,
        eps: Mapping[str, int] | None = None,
        seed: int | None = None,
    ) -> store.Artefact:
        """One strategy in one world on the sweeps' episodes (or ``eps`` of ``seed``); a
        learned strategy reads its network (``weights``, by default the stage that makes it)."""
        eps = dict(self.episodes if eps is None else eps)
        seed = self.seed if seed is None else int(seed)
        params = {
            "strategy": strategy,
            "strategy_params": self.strategies.get(strategy, {}),
            "world": world,
            "seed": seed,
            **eps,
        }
        seeds = {
            "seed": seed,
            **eps,
            "derivation": "map m: SeedSequence(seed, spawn_key=(0, m)); run r on map m: "
            "SeedSequence(seed, spawn_key=(1, m, r)) (swarmcore.rng)",
        }
        if strategy in self.learned and weights is None:
            weights = self.learned[strategy]
        if weights is not None and self.config["train"].get("device", "cpu") != "cpu":
            # the network's forward pass where it was trained (the simulation stays on the CPU)
            device = self.config["train"]["device"]
            params["strategy_params"] = {**params["strategy_params"], "device": device}
        return self.add("cell", params, {} if weights is None else {"weights": weights}, seeds)

    def title(self, text: str) -> str:
        """A registry title with the config's values filled in (``{obstacles}``)."""
        return text.format(obstacles=int(self.config["obstacles"]))

    # -- stages 1 and 2 ---------------------------------------------------------------------

    def learning(self) -> None:
        """The data set, the trainings, Table 3, RNS, the evolutions and Fig. 5 (§4.2-4.3);
        sets the weights each learned strategy's cells read (``rns``: the selection,
        ``rnse``: the first optimiser's evolution)."""
        config = self.config
        # The data set's world is the sweeps' default one (50 robots, 10 targets, 10 collection
        # times, the start grid's spacing); its episodes stop at iteration 199 whatever
        # max_iters.
        world = {k: v for k, v in self.world().items() if k not in ("obstacles", "max_iters")}
        self.checked(world, "defaults")
        for n in config["dataset"].get("first_robots") or []:
            self.checked({**world, "robots": int(n)}, f"dataset.first_robots: {n}")
        ds_cfg = {**config["dataset"], "world": world}
        ds = self.add(
            "dataset",
            ds_cfg,
            seeds={
                "seed": ds_cfg["seed"],
                "derivation": "maps, runs, sampling and split: "
                "swarmcore.rng trees of the dataset seed (labels 0, 1, 20, 21)",
            },
        )
        tr = config["train"]
        recipe = dict(tr["config"])
        names = [(t, k) for t in tr["types"] for k in range(int(tr["networks"]))]
        # train.group: which networks share a job (swarmcore.learning.train_group); the
        # weights do not depend on it (swarmcore.training.Ensemble), only the schedule does.
        group_of = {
            "network": lambda t, k: f"{t}/{k}", "type": lambda t, k: t, "all": lambda t, k: "all",
        }[tr.get("group", "network")]  # fmt: skip
        groups: dict[str, list[str]] = {}
        for t, k in names:
            groups.setdefault(group_of(t, k), []).append(f"{t}/{k}")
        seeds_note = "initial weights, batches, dropout: swarmcore.rng stream (seed, 30)"
        jobs = {
            g: self.add(
                "ensemble",
                {"networks": members, "device": tr.get("device", "cpu"), **recipe},
                {"dataset": ds},
                seeds={
                    "seeds": [int(m.partition("/")[2]) for m in members],
                    "derivation": seeds_note,
                },
            )
            for g, members in groups.items()
        }
        trainings = [
            self.add(
                "train",
                {"network": f"{t}/{k}", "net_type": t, "seed": k, **recipe},
                {
                    "networks": store.Output(jobs[group_of(t, k)], "weights"),
                    "trainings": store.Output(jobs[group_of(t, k)], "summary"),
                },
                seeds={"seed": k, "derivation": seeds_note},
            )
            for t, k in names
        ]
        t3 = config["table3"]
        eps = {"maps": int(t3["maps"]), "runs_per_map": int(t3["runs_per_map"]), "first_map": 0}
        evals = [
            self.cell("mlp", self.world(), weights=a, eps=eps, seed=t3["seed"]) for a in trainings
        ]
        summaries = [store.Output(a, "summary") for a in trainings]
        for table in reg.items(reg.NetworkTable):
            self.plan.tables[table.name] = self.add(
                "network_table",
                {"table": table.name},
                {"trainings": summaries, "cells": evals, "paper": self.paper(f"{table.name}.csv")},
            )
        chosen = [i for i, a in enumerate(trainings) if a.params["net_type"] == config["select"]]
        rns = self.add(
            "select",
            {"network": config["select"]},
            {
                "weights": [trainings[i] for i in chosen],
                "trainings": [summaries[i] for i in chosen],
                "cells": [evals[i] for i in chosen],
            },
        )
        ev = config["evolve"]
        runs = []
        # docs/evolution.md §3: the budget of the protocol's generations, x0 and (but for the
        # paper's fixed sample) the final firework's re-measurement
        protocol = ev["protocol"]
        race = ev["race"] if protocol == "raced" else {"challengers": 1, "blocks": 1}
        budget = run_budget(
            protocol, int(ev["generations"]), int(ev["sparks"]), int(race["challengers"]),
            int(race["blocks"]),
        )  # fmt: skip
        for opt in ev["optimisers"]:
            spec = {
                "optimiser": opt,
                "budget": budget,
                "amplitude": float(ev["amplitude"]),
                "sparks": int(ev["sparks"]),
                "sigma": float(ev["sigma"]),
                "seed": int(ev["seed"]),
                "world": self.world(),
                "fitness": dict(ev["fitness"]),
                "remeasure": {**ev["remeasure"], "seed": self.seed},
            }
            if protocol != "fixed":  # the paper's fixed sample keeps the spec it had
                spec["protocol"] = protocol
            if protocol == "raced":
                spec["race"] = {k: int(v) for k, v in race.items()}
            seeds = {
                "seed": spec["seed"],
                "fitness_seed": ev["fitness"]["seed"],
                "remeasure_seed": self.seed,
            }
            runs.append(self.add("evolve", spec, {"weights": rns}, seeds))
        for item in reg.items(reg.Evolution):
            fig = self.add(
                "evolution_figure",
                {"figure": item.name, "optimisers": list(ev["optimisers"]), "title": item.title},
                {"histories": [store.Output(r, "history") for r in runs]},
            )
            self.plan.figures[item.name] = self.plan.tables[item.name] = fig
        self.learned = {"rns": rns, "rnse": runs[0], "rnsd": self.dagger(ds, rns, recipe)}

    def dagger(
        self, ds: store.Artefact, rns: store.Artefact, recipe: Mapping[str, Any]
    ) -> store.Artefact:
        """Beyond the paper: RNS trained on its own states labelled by PFSMS (DAgger,
        docs/dagger.md), and the figure of its rounds; RNSD's cells read the result."""
        dg = self.config["dagger"]
        ev = dg["evaluation"]
        spec = {
            **{k: dg[k] for k in ("rounds", "samples", "per_episode", "mode", "steps", "seed")},
            # the stage's own torch threads, not stage 1's (it runs alone: docs/dagger.md §2)
            "threads": int(dg["threads"]),
            # maps of the sweeps' seed that no sweep runs, so that the rounds' evaluations never
            # score a network on the episodes of a table it is published in
            "evaluation": {
                "seed": self.seed,
                "maps": int(ev["maps"]),
                "runs_per_map": int(ev["runs_per_map"]),
                "first_map": int(self.config["maps"]),
            },
            "recipe": {"net_type": self.config["select"], **recipe},
            "world": self.world(),
        }
        seeds = {
            "seed": int(dg["seed"]),
            "dataset_seed": int(self.config["dataset"]["seed"]),
            "evaluation_seed": self.seed,
            "derivation": "visits: the data set's training maps, run r in round r; samples: "
            "swarmcore.rng (dataset seed, 20, map, run); fine-tuning: (seed, 40, round)",
        }
        run = self.add(
            "dagger_run",
            spec,
            {"dataset": ds, "weights": rns, "selection": store.Output(rns, "summary")},
            seeds,
        )
        for item in reg.items(reg.DaggerRounds):
            fig = self.add(
                "dagger_figure",
                {"figure": item.name, "title": item.title},
                {"rounds": store.Output(run, "rounds")},
            )
            self.plan.figures[item.name] = self.plan.tables[item.name] = fig
        return run

    # -- the sweeps -------------------------------------------------------------------------

    def sweep(self, sw: reg.Sweep) -> store.Artefact:
        """Every strategy at every setting of a sweep, and their tidy table."""
        values = [sw.value_type(v) for v in self.config["sweeps"][sw.config_list]]
        strategies, seed = order(list(self.strategies)), None
        if sw.heldout:
            held = self.config["heldout"]
            strategies, seed = [s for s in strategies if s in held["strategies"]], held["seed"]
        cells = []
        for s in strategies:
            for v in values:
                world = self.world(obstacles=int(self.config["obstacles"]) if sw.obstacles else 0)
                if sw.world_key in world or v != setting_value(world, sw.world_key):
                    world[sw.world_key] = v
                where = f"sweeps.{sw.config_list}: {v}"
                cells.append(self.cell(s, self.checked(world, where), seed=seed))
        params = {
            "sweep": sw.name,
            "setting": sw.setting,
            "world_key": sw.world_key,
            "cells": [c.params for c in cells],
        }
        inputs: dict[str, Any] = {"cells": cells}
        if sw.paper:
            inputs["paper"] = self.paper(sw.paper)
        return self.add("sweep_table", params, inputs)

    def wilcoxon(self, sweep: str) -> str | None:
        """The rank-sum tests of RNS and RNSE in a sweep, published as ``wilcoxon_<sweep>``;
        None when neither strategy is configured."""
        if not any(t in self.strategies for t in TESTED):
            return None
        name = f"wilcoxon_{sweep}"
        if name not in self.plan.tables:
            table = self.sweep_tables[sweep]
            self.plan.tables[name] = self.add(
                "wilcoxon",
                {k: table.params[k] for k in ("sweep", "setting", "world_key", "cells")},
                {"cells": table.inputs["cells"]},
            )
        return name

    def effect(self, item: reg.EffectTable) -> store.Artefact:
        """Each cell of a sweep with obstacles and its twin without (planned here if no sweep
        asks for it), paired episode by episode."""
        sw = reg.SWEEPS[item.sweep]
        paired = []
        for c in self.sweep_tables[item.sweep].inputs["cells"]:
            if c.params["world"]["obstacles"]:
                twin = self.cell(c.params["strategy"], without_obstacles(c.params["world"]))
                paired += [c, twin]
        paired = list({c.key: c for c in paired}.values())
        return self.add(
            "obstacle_effect",
            {"setting": sw.setting, "world_key": sw.world_key,
             "cells": [c.params for c in paired]},
            {"cells": paired},
        )  # fmt: skip

    # -- one registry item ------------------------------------------------------------------

    def item(self, item: reg.Item) -> list[str]:
        """Plan one registry item; returns the extra tables it publishes (rank-sum tests)."""
        p, extra = self.plan, []
        if isinstance(item, reg.SweepTable):
            p.tables[item.name] = self.sweep_tables[item.sweep]
            w = self.wilcoxon(item.sweep) if item.wilcoxon else None
            if w is not None:
                extra.append(w)
            if item.markdown:
                self._markdown(item.name, "sweep", item.markdown, w)
        elif isinstance(item, reg.NetworkTable):
            self._markdown(item.name, "networks", item.markdown)
        elif isinstance(item, reg.EffectTable):
            p.tables[item.name] = self.effect(item)
            pooled = reg.SWEEPS[item.sweep].world_key == "robots"
            self._markdown(item.name, "effect", item.markdown, pooled=pooled)
        elif isinstance(item, reg.Slopes):
            slopes = self.add(
                "slopes",
                {"sweep": item.sweep, "figure": item.name},
                {"table": self.sweep_tables[item.sweep], "paper": self.paper(f"{item.name}.csv")},
            )
            p.tables[item.name] = slopes
            p.figures[item.name] = self.add(
                "slope_figure",
                {"title": item.title, "xlabel": "strategy", "figure": item.name},
                {"slopes": slopes},
            )
        elif isinstance(item, reg.SweepFigure):
            sw = reg.SWEEPS[item.sweep]
            params = {
                "metric": item.metric,
                "title": item.title,
                "xlabel": sw.xlabel,
                "figure": item.name,
                "reference_label": None,
                "bound": item.bound,
            }
            inputs: dict[str, Any] = {"table": self.sweep_tables[item.sweep]}
            if sw.obstacles:  # no published numbers for Fig. 9: show the obstacle-free ones
                params["reference_label"] = "paper, Table 4 (no obstacles)"
                inputs["reference"] = self.paper("table4.csv")
            p.figures[item.name] = self.add("sweep_figure", params, inputs)
        elif isinstance(item, reg.EffectFigure):
            effect = next(i for i in reg.items(reg.EffectTable) if i.name == item.effect)
            sw = reg.SWEEPS[effect.sweep]
            if sw.world_key == "obstacles":
                mark, mark_label = int(self.config["obstacles"]), "Fig. 9"
            else:
                mark, mark_label = setting_value({}, sw.world_key), "our default"
            params = {"title": item.title, "xlabel": sw.xlabel, "xscale": item.xscale,
                      "figure": item.name, "mark": mark, "mark_label": mark_label}  # fmt: skip
            p.figures[item.name] = self.add(
                "effect_figure", params, {"table": p.tables[effect.name]}
            )
        elif isinstance(item, reg.WorldFigure):
            d = self.config["defaults"]
            params = {
                "robots": int(d["robots"]),
                "targets": int(d["targets"]),
                "obstacles": int(self.config["obstacles"]) if item.obstacles else 0,
                "seed": self.seed,
                "map_index": 0,
                "figure": item.name,
            }
            seeds = {"seed": self.seed, "map_index": 0}
            p.figures[item.name] = self.add("world_figure", params, seeds=seeds)
        return extra

    def _markdown(
        self,
        name: str,
        kind: str,
        title: str,
        wilcoxon: str | None = None,
        pooled: bool | None = None,
    ) -> None:
        inputs = {"table": self.plan.tables[name]}
        if wilcoxon is not None:
            inputs["wilcoxon"] = self.plan.tables[wilcoxon]
        spec: dict[str, Any] = {"kind": kind, "title": self.title(title), "table": name}
        if pooled is not None:
            spec["pooled"] = pooled
        self.plan.markdown[name] = self.add("markdown", spec, inputs)

    # -- the whole plan ---------------------------------------------------------------------

    def build(self) -> Plan:
        """Every artefact of every target, the report, and each target's published files."""
        p = self.plan
        self.learning()
        for sw in reg.SWEEPS.values():
            self.sweep_tables[sw.name] = self.sweep(sw)
        published: dict[str, tuple[list[str], list[str]]] = {}
        # effect tables before the figures that draw them, whatever the registry's order
        items = [(t, i) for t in reg.TARGETS for i in t.items]
        items.sort(key=lambda ti: isinstance(ti[1], reg.EffectFigure))
        for t, item in items:
            tables, figures = published.setdefault(t.name, ([], []))
            extra = self.item(item)
            if item.table:
                tables.append(item.name)
            if item.figure:
                figures.append(item.name)
            tables.extend(extra)
        # what the targets beyond the paper publish (their rank-sum tests included) stays out
        # of verify and the report
        self.beyond = {
            n for t in reg.TARGETS if t.beyond for names in published.get(t.name, ()) for n in names
        }
        p.verify = self.verify()
        p.report = self.report()
        for t in reg.TARGETS:
            tables, figures = published.get(t.name, ([], []))
            sources = {f"results/tables/{n}.csv": p.tables[n] for n in tables}
            sources |= {f"results/tables/{n}.md": p.markdown[n] for n in tables if n in p.markdown}
            for f in figures:
                sources |= {f"results/figures/{f}.{ext}": p.figures[f] for ext in ("png", "pdf")}
            if t.name == "report":
                sources = {"results/report/index.html": p.report}
            p.targets[t.name] = list(sources)
            p.sources.update(sources)
        return p

    def _paper(self, d: Mapping[str, store.Artefact]) -> dict[str, store.Artefact]:
        """The entries of ``d`` that belong to the paper's targets (not those beyond it)."""
        return {n: a for n, a in sorted(d.items()) if n not in self.beyond}

    def verify(self) -> store.Artefact:
        """This build's published tables of the paper against the reference build's
        (:mod:`swarmcore.compare`, ``reference/default/``), cell by cell."""
        tables = {n: store.Output(a, "table") for n, a in self._paper(self.plan.tables).items()}
        ref = Path(self.repo) / REFERENCE
        files = sorted(f.name for f in ref.glob("*")) if ref.is_dir() else []
        inputs: dict[str, Any] = {
            "tables": [tables[n] for n in sorted(tables)],
            "reference": [store.Source.of(f"{REFERENCE}/{f}", base=self.repo) for f in files],
        }
        params = {"names": sorted(tables), "config": comparable_config(self.config, BEYOND_SWEEPS)}
        return self.add("verdict", params, inputs)

    def report(self) -> store.Artefact:
        """The report: every published table and figure of the paper's targets, and the
        claims (the targets beyond the paper are left out, but for DAgger's rounds when RNSD
        is among the strategies)."""
        p = self.plan
        paper = self._paper

        p_tables, p_figures = paper(p.tables), paper(p.figures)
        if "rnsd" in self.strategies:  # RNSD asked for (beyond the paper): its rounds too
            for item in reg.items(reg.DaggerRounds):
                p_tables[item.name] = p.tables[item.name]
                p_figures[item.name] = p.figures[item.name]
        tables = {n: store.Output(a, "table") for n, a in p_tables.items()}
        figures = {n: store.Output(a, "png") for n, a in p_figures.items()}
        markdown = {n: store.Output(a, "markdown") for n, a in paper(p.markdown).items()}
        prov = {n: store.Output(a, "provenance") for n, a in {**p_tables, **p_figures}.items()}
        extra = {
            f"{a.rule}: {a.params.get('optimiser', a.params.get('network', ''))}": store.Output(
                a, "summary"
            )
            for a in self.store
            if a.rule in ("select", "evolve")
        }
        inputs: dict[str, Any] = {}
        params: dict[str, Any] = {"names": {}}
        for group, d in (("tables", tables), ("figures", figures), ("markdown", markdown),
                         ("provenance", prov), ("extra", extra)):  # fmt: skip
            names = sorted(d)
            params["names"][group] = names
            inputs[group] = [d[n] for n in names]
        if p.verify is not None:
            inputs["verdict"] = store.Output(p.verify, "markdown")
        inputs["notebook"] = store.Source.of("workflow/notebooks/report.ipynb", base=self.repo)
        inputs["readme"] = store.Source.of("README.md", base=self.repo)
        params["config"] = {
            k: self.config[k] for k in ("maps", "runs_per_map", "strategies", "seed")
        }
        p.below_default = below_default(self.config, self.default_config())
        params["below_default"] = p.below_default
        return self.add("report_notebook", params, inputs)

    def default_config(self) -> dict[str, Any]:
        """The checkout's default config (``config/config.yaml``), the scale below which a
        build's numbers are not set beside the paper's."""
        import yaml

        path = self.repo / DEFAULT_CONFIG
        try:
            return yaml.safe_load(path.read_text()) or {}
        except OSError as exc:
            raise ConfigError(f"{DEFAULT_CONFIG}: {exc.strerror} (the default config)") from None


#: The default config, relative to the checkout: the scale of the paper's comparisons.
DEFAULT_CONFIG = "config/config.yaml"
_PAPER_LISTS = {sw.config_list for t in reg.TARGETS if not t.beyond for sw in t.sweeps}
#: The config lists that only sweeps beyond the paper read (they change no table of the
#: paper; the held-out sweep reads the population sweep's list, which stays).
BEYOND_SWEEPS = tuple(
    sw.config_list
    for t in reg.TARGETS
    if t.beyond
    for sw in t.sweeps
    if sw.config_list not in _PAPER_LISTS
)


def group_types(networks: list[str]) -> set[str]:
    """The net types of a training group's networks ("<type>/<seed>" each)."""
    return {name.partition("/")[0] for name in networks}


def plan(
    config: Mapping[str, Any], repo: str | os.PathLike = ".", root: str = "results/store"
) -> Plan:
    """The artefacts, published names and targets of a (schema-valid) config."""
    return Planner(config, repo, root).build()
