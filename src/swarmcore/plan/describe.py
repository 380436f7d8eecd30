"""Every artefact and published file of a plan, in words.

Snakemake knows a job by its rule and its key (``cell`` ``84919bbec644bc0d``), which says
nothing of what it computes. :class:`Catalogue` reads a :class:`~swarmcore.plan.Plan` and
says it: :meth:`Catalogue.job` is the one line each job prints (its ``message:``), as in
``cell 84919bbec644bc0d: pfsms, 50 robots, 10 targets, 10 collection times, 1000 episodes
(Tables 4, 5, 6; Fig. 9)``; :meth:`Catalogue.item` and :meth:`Catalogue.title` label the
published tables and figures by the paper's item in ``snakemake --report``.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

from .. import store
from . import registry as reg
from .planner import Plan

#: World fields every cell has; any other (the avoidance rule's, beyond the paper) is named.
_WORLD_SHOWN = ("robots", "targets", "collect", "obstacles", "max_iters", "grid_spacing")


def item_label(target: str) -> str:
    """A target's name as the paper prints it: ``table4`` -> ``Table 4``, ``fig9`` ->
    ``Fig. 9``; a target beyond the paper says so."""
    m = re.fullmatch(r"(table|fig)(\d+)", target)
    if m:
        return f"{'Table' if m.group(1) == 'table' else 'Fig.'} {m.group(2)}"
    t = reg.BY_NAME.get(target)
    if t is not None and t.beyond:
        return f"beyond the paper: {target}"
    return target


def join_items(labels: list[str]) -> str:
    """Items in the paper's order, tables first: ``Tables 4, 5; Fig. 9; beyond the paper:
    obstacle_count``."""
    groups: dict[str, list[str]] = {"Table": [], "Fig.": [], "beyond the paper:": []}
    for label in labels:
        head, _, rest = label.rpartition(" ")
        if head in groups and rest not in groups[head]:
            groups[head].append(rest)
    out = []
    for head, members in groups.items():
        if not members:
            continue
        members.sort(key=lambda m: (int(m) if m.isdigit() else 0, m))
        plural = {"Table": "Tables", "Fig.": "Figs."}.get(head, head) if len(members) > 1 else head
        out.append(f"{plural} {', '.join(members)}")
    out += [label for label in labels if label.rpartition(" ")[0] not in groups]
    return "; ".join(out)


def _count(n: Any, noun: str, plural: str | None = None) -> str:
    return f"{n} {noun if n == 1 else plural or noun + 's'}"


def _upstream(a: store.Artefact) -> Iterator[store.Artefact]:
    for v in a.inputs.values():
        for u in v if isinstance(v, list | tuple) else [v]:
            if isinstance(u, store.Output):
                u = u.artefact
            if isinstance(u, store.Artefact):
                yield u


class Catalogue:
    """What each artefact of ``plan`` is (:meth:`job`) and what each published file shows
    (:meth:`item`, :meth:`title`)."""

    def __init__(self, plan: Plan) -> None:
        self.plan = plan
        #: published name -> the target that publishes it first, by kind
        self.target_of: dict[tuple[str, str], str] = {}
        for target, files in plan.targets.items():
            for f in files:
                kind, name = self._published(f)
                self.target_of.setdefault((kind, name), target)
        #: artefact (full key) -> the names it is published under
        self.names: dict[str, list[str]] = {}
        for d in (plan.tables, plan.figures, plan.markdown):
            for name, a in d.items():
                if name not in self.names.setdefault(a.full_key, []):
                    self.names[a.full_key].append(name)
        #: artefact (full key) -> the artefacts that read it
        self.readers: dict[str, list[store.Artefact]] = {}
        for a in plan.store:
            for u in _upstream(a):
                self.readers.setdefault(u.full_key, []).append(a)
        self.sweep_target = {s.name: t.name for t in reg.TARGETS for s in t.sweeps}

    @staticmethod
    def _published(path: str) -> tuple[str, str]:
        """(kind, name) of a published file: ``results/tables/table4.md`` -> (markdown,
        table4)."""
        folder, _, file = path.rpartition("/")
        name, _, ext = file.partition(".")
        if folder.endswith("figures"):
            return "figure", name
        if folder.endswith("tables"):
            return ("markdown" if ext == "md" else "table"), name
        return "report", name

    # -- published files ------------------------------------------------------------------

    def item(self, kind: str, name: str) -> str:
        """The paper's item a published file belongs to (``Table 4`` for
        ``wilcoxon_population``, which target ``table4`` publishes)."""
        if kind == "report":
            return "Report"
        target = self.target_of.get((kind, name))
        return item_label(target if target is not None else name)

    def title(self, kind: str, name: str) -> str:
        """What a published table or figure shows, in the registry's words."""
        p = self.plan
        if kind == "report":
            return "The report: every table and figure of the paper, ours beside the paper's"
        if kind in ("table", "markdown") and name in p.markdown:
            return p.markdown[name].params["title"]
        if name in p.figures and "title" in p.figures[name].params:
            return p.figures[name].params["title"]
        if name.startswith("wilcoxon_"):
            sweep = name.removeprefix("wilcoxon_")
            return (
                f"Rank-sum tests of RNS and RNSE against every strategy, {sweep} sweep "
                "(with Holm's adjustment)"
            )
        target = reg.BY_NAME.get(self.target_of.get((kind, name), name))
        return target.doc.rstrip(".") if target is not None else name

    def labels(self, kind: str, name: str) -> dict[str, str]:
        """A published file's labels in `snakemake --report`: its item and its title
        (without the item it starts with, which the first column shows)."""
        item, title = self.item(kind, name), self.title(kind, name)
        return {"item": item, "title": title.removeprefix(f"{item}: ")}

    # -- jobs -----------------------------------------------------------------------------

    def job(self, rule: str, key: str) -> str:
        """One line: the job's rule and key (its store folder and log are named by them),
        then what it computes and the paper's items it is for."""
        a = self.plan.store.get(rule, key)
        what = getattr(self, f"_{rule}", self._published_artefact)(a)
        return f"{rule} {a.key}: {what}"

    def _items_of(self, a: store.Artefact) -> list[str]:
        """The paper's items an artefact is published as (by the targets that publish it)."""
        out = []
        for name in self.names.get(a.full_key, []):
            for kind in ("table", "figure", "markdown"):
                if (kind, name) in self.target_of:
                    label = self.item(kind, name)
                    if label not in out:
                        out.append(label)
                    break
        return out

    def _published_artefact(self, a: store.Artefact) -> str:
        names = self.names.get(a.full_key, [])
        kind = "figure" if a.rule.endswith("figure") else "table"
        if not names:
            return a.rule.replace("_", " ")
        out = []
        for n in names:
            item, title = self.item(kind, n), self.title(kind, n)
            if title.startswith(item):
                out.append(title)
            elif title.startswith("Beyond the paper"):  # the name says which experiment
                out.append(f"{n}: {title}")
            else:
                out.append(f"{item}: {title}")
        return "; ".join(out)

    @staticmethod
    def _world(world: dict[str, Any]) -> str:
        parts = [
            _count(world["robots"], "robot"),
            _count(world["targets"], "target"),
            _count(world["collect"], "collection time"),
        ]
        if world.get("obstacles"):
            parts.append(_count(world["obstacles"], "obstacle"))
        parts += [f"{k} {v}" for k, v in world.items() if k not in _WORLD_SHOWN]
        return ", ".join(parts)

    def _strategy(self, a: store.Artefact) -> str:
        weights = a.inputs.get("weights")
        if isinstance(weights, store.Artefact) and weights.rule == "train":
            return f"network {weights.params['network']}"
        return str(a.params["strategy"])

    def _cell(self, a: store.Artefact) -> str:
        p = a.params
        episodes = int(p["maps"]) * int(p["runs_per_map"])
        items = []
        for r in self.readers.get(a.full_key, []):
            if r.rule == "sweep_table":
                sweep = r.params["sweep"]
                items.append(item_label(self.sweep_target.get(sweep, sweep)))
            elif r.rule in ("network_table", "obstacle_effect"):
                items += self._items_of(r)
        # a cell the paper's items read is named by them alone: the targets beyond the
        # paper that share it are built only when asked for
        paper = [i for i in items if not i.startswith("beyond the paper")]
        used = f" ({join_items(paper or items)})" if items else ""
        return f"{self._strategy(a)}, {self._world(p['world'])}, {episodes} episodes{used}"

    def _dataset(self, a: store.Artefact) -> str:
        p = a.params
        first = f" and {p['first_samples']:,} first decisions" if p.get("first_samples") else ""
        return (
            f"the behaviour data set of {p.get('strategy', 'pfsms')}, {p['samples']:,} samples"
            f"{first} (Table 3's networks learn from it)"
        )

    def _ensemble(self, a: store.Artefact) -> str:
        p = a.params
        return f"training {', '.join(p['networks'])}, {p.get('max_steps', '?')} steps each"

    def _train(self, a: store.Artefact) -> str:
        return f"network {a.params['network']} out of its group's training job (Table 3)"

    def _select(self, a: store.Artefact) -> str:
        return f"RNS, the {a.params['network']} network with the lowest simulated mI"

    def _evolve(self, a: store.Artefact) -> str:
        p = a.params
        fit = p["fitness"]
        sample = {
            "resampled": "fresh for each measurement",
            "raced": "fresh for each measurement, the best raced on more",
        }.get(p.get("protocol"), "fixed")
        return (
            f"RNS's last layer evolved by {p['optimiser']}, {p['budget']} evaluations of "
            f"{int(fit['maps']) * int(fit['runs_per_map'])} fitness episodes, {sample} (Fig. 5)"
        )

    def _dagger_run(self, a: store.Artefact) -> str:
        p = a.params
        return (
            f"RNSD: RNS trained on its own states labelled by PFSMS (DAgger), {p['rounds']} "
            f"rounds of {p['samples']:,} samples, {p['mode']} (beyond the paper)"
        )

    def _sweep_table(self, a: store.Artefact) -> str:
        p = a.params
        target = self.sweep_target.get(p["sweep"], p["sweep"])
        return f"the {p['sweep']} sweep's table, {len(p['cells'])} cells ({item_label(target)})"

    def _wilcoxon(self, a: store.Artefact) -> str:
        items = join_items(self._items_of(a))
        return f"rank-sum tests of RNS and RNSE, {a.params['sweep']} sweep ({items})"

    def _markdown(self, a: store.Artefact) -> str:
        return f"{a.params['title']}, as Markdown"

    def _obstacle_effect(self, a: store.Artefact) -> str:
        items = join_items(self._items_of(a))
        n = sum(1 for c in a.params["cells"] if c["world"]["obstacles"])
        return f"{_count(n, 'cell')} with obstacles against their twins without ({items})"

    def _verdict(self, a: store.Artefact) -> str:
        return f"this build's {len(a.params['names'])} tables against the reference build's"

    def _report_notebook(self, a: store.Artefact) -> str:
        return "the HTML report (papermill): every table, figure and claim"
