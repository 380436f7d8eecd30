"""Which code each stage of the workflow runs, and the check that it has not changed.

A stage is a rule of the workflow (``cell``, ``train``, ...) or, for the rules that run one
strategy, ``rule/strategy`` (``cell/rpso``). :data:`STAGES` names, per rule, the swarmcore
functions its code fingerprint covers (:class:`swarmcore.codeprint.CodeFingerprinter`), the
adapter script under ``workflow/scripts/`` that calls them, and the files it writes into its
store folder. The fingerprint is part of every artefact key (docs/store.md), and
:func:`check_code` compares it again when a job starts and before it writes its provenance.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..codeprint import CodeFingerprinter
from ..data import TARGET_STRATEGY
from ..errors import CodeChangedError, ConfigError
from ..metrics import simulated_as


@dataclass(frozen=True)
class Stage:
    """One rule: the functions its key covers, its adapter script, the files it writes."""

    entries: tuple[str, ...]
    script: str
    files: Mapping[str, str]


STAGES: dict[str, Stage] = {
    "cell": Stage(("swarmcore.cells:run_cell",), "cell.py", {"episodes": "episodes.csv"}),
    "sweep_table": Stage(
        ("swarmcore.tables:assemble_table",), "sweep_table.py", {"table": "table.csv"}
    ),
    "slopes": Stage(("swarmcore.tables:slope_table",), "slopes.py", {"table": "slopes.csv"}),
    "wilcoxon": Stage(
        ("swarmcore.tables:wilcoxon_table",), "wilcoxon.py", {"table": "wilcoxon.csv"}
    ),
    "markdown": Stage(
        ("swarmcore.markdown:markdown_table",), "markdown.py", {"markdown": "table.md"}
    ),
    "obstacle_effect": Stage(
        ("swarmcore.tables:obstacle_effect_table",),
        "obstacle_effect.py",
        {"table": "effect.csv"},
    ),
    "report_notebook": Stage(
        (
            "swarmcore.report:build",
            "swarmcore.report:claims",
            "swarmcore.report:claim_table",
            "swarmcore.report:html_table",
            "swarmcore.report:scale_banner",
            "swarmcore.report:stage_tables",
            "swarmcore.report:provenance_link",
            "swarmcore.report:readme_section",
            "swarmcore.plan.describe:item_label",
        ),
        "report.py",
        {"html": "index.html", "notebook": "report.ipynb"},
    ),
    "sweep_figure": Stage(
        ("swarmcore.plots:sweep_figure",),
        "sweep_figure.py",
        {"png": "figure.png", "pdf": "figure.pdf"},
    ),
    "slope_figure": Stage(
        ("swarmcore.plots:slope_figure",),
        "slope_figure.py",
        {"png": "figure.png", "pdf": "figure.pdf"},
    ),
    "world_figure": Stage(
        ("swarmcore.plots:world_figure",),
        "world_figure.py",
        {"png": "figure.png", "pdf": "figure.pdf"},
    ),
    "effect_figure": Stage(
        ("swarmcore.plots:effect_figure",),
        "effect_figure.py",
        {"png": "figure.png", "pdf": "figure.pdf"},
    ),
    "dataset": Stage(
        ("swarmcore.learning:make_dataset",),
        "dataset.py",
        {"dataset": "dataset.npz", "summary": "summary.json"},
    ),
    "ensemble": Stage(
        ("swarmcore.learning:train_group",),
        "ensemble.py",
        {"weights": "networks.pt", "summary": "trainings.json"},
    ),
    "train": Stage(
        ("swarmcore.learning:extract_network",),
        "train.py",
        {"weights": "weights.pt", "summary": "training.json"},
    ),
    "network_table": Stage(
        ("swarmcore.learning:network_table",),
        "network_table.py",
        {"table": "table.csv", "networks": "networks.csv"},
    ),
    "select": Stage(
        ("swarmcore.learning:select_network",),
        "select.py",
        {"weights": "weights.pt", "summary": "selection.json"},
    ),
    "evolve": Stage(
        ("swarmcore.learning:evolve",),
        "evolve.py",
        {"weights": "weights.pt", "history": "history.csv", "summary": "summary.json"},
    ),
    "dagger_run": Stage(
        ("swarmcore.learning:dagger",),
        "dagger_run.py",
        {"weights": "weights.pt", "rounds": "rounds.csv", "summary": "summary.json"},
    ),
    "dagger_figure": Stage(
        ("swarmcore.plots:dagger_figure",),
        "dagger_figure.py",
        {"png": "figure.png", "pdf": "figure.pdf", "table": "rounds.csv"},
    ),
    "verdict": Stage(
        ("swarmcore.compare:verify",),
        "verdict.py",
        {"table": "verify.csv", "markdown": "verdict.md"},
    ),
    "evolution_figure": Stage(
        ("swarmcore.plots:evolution_figure",),
        "evolution_figure.py",
        {"png": "figure.png", "pdf": "figure.pdf", "table": "curve.csv"},
    ),
}

#: Rules that run one strategy. Their code is fingerprinted per strategy, as ``rule/strategy``
#: (:func:`code_stage`): the rule's functions and that strategy's class, with the registry
#: hashed as written but not followed (an edit to RPSO reruns RPSO's cells, not PFSMS's data
#: set and everything trained on it).
STRATEGY_RULES = ("cell", "dataset", "evolve")
#: What the registry lookup (swarmcore.strategies.make) would otherwise pull in whole.
REGISTRY_ENTRY = "swarmcore.strategies:REGISTRY"


def code_stage(rule: str, spec: Mapping[str, Any] | None = None) -> str:
    """The name a job's code is fingerprinted under: ``rule``, or ``rule/strategy`` for the
    rules of :data:`STRATEGY_RULES` (the learned strategies are the ``mlp`` strategy)."""
    if rule not in STRATEGY_RULES:
        return rule
    if rule == "evolve":
        name = "mlp"
    elif rule == "dataset":
        name = (spec or {}).get("strategy", TARGET_STRATEGY)
    else:
        if spec is None or "strategy" not in spec:
            raise ConfigError(f"{rule}: the job's spec names no strategy")
        name = spec["strategy"]
    return f"{rule}/{simulated_as(name)}"


def stage_entries(stage: str) -> tuple[list[str], str, list[str]]:
    """Entries, adapter script and shallow names of a stage (a rule or ``rule/strategy``)."""
    from ..strategies import REGISTRY

    rule, _, strategy = stage.partition("/")
    entries, script = list(STAGES[rule].entries), STAGES[rule].script
    if not strategy:
        return entries, script, []
    if rule not in STRATEGY_RULES or strategy not in REGISTRY:
        raise ConfigError(
            f"code stage {stage!r}: {strategy!r} is not a strategy or {rule!r} does not run one "
            f"(rules that do: {', '.join(STRATEGY_RULES)})"
        )
    cls = REGISTRY[strategy]
    return [*entries, f"{cls.__module__}:{cls.__name__}"], script, [REGISTRY_ENTRY]


class StageCode(dict[str, str]):
    """Code fingerprints by stage name (:func:`code_stage`), computed on first use from the
    checkout ``repo`` with one shared :class:`~swarmcore.codeprint.CodeFingerprinter`."""

    def __init__(self, repo: str | os.PathLike) -> None:
        super().__init__()
        self.repo = Path(repo)
        self.fp = CodeFingerprinter(self.repo / "src")

    def script(self, stage: str) -> Path:
        return self.repo / "workflow" / "scripts" / stage_entries(stage)[1]

    def __missing__(self, stage: str) -> str:
        entries, _, shallow = stage_entries(stage)
        self[stage] = self.fp.fingerprint(entries, [self.script(stage)], shallow)
        return self[stage]


def stage_fingerprints(
    repo: str | os.PathLike, stages: Sequence[str] | None = None, *, stamp: dict | None = None
) -> dict[str, str]:
    """The code fingerprint of each stage (a rule of :data:`STAGES`, or ``rule/strategy``
    for :data:`STRATEGY_RULES`), read from the checkout ``repo``; by default every rule,
    the strategy rules as a whole (their code with every strategy).

    A ``stamp`` dict, if given, is filled with (mtime, size) of every file read.
    """
    code = StageCode(repo)
    out = {stage: code[stage] for stage in (STAGES if stages is None else stages)}
    if stamp is not None:
        files = code.fp.files_read() + [code.script(s) for s in out]
        stamp.update(_stamp(files))
    return out


def _stamp(files: Sequence[Path]) -> dict[str, tuple[int, int]]:
    out = {}
    for f in files:
        st = Path(f).stat()
        out[str(f)] = (st.st_mtime_ns, st.st_size)
    return out


def check_code(
    rule: str,
    expected: str,
    repo: str | os.PathLike,
    when: str,
    stamp: dict | None = None,
    spec: Mapping[str, Any] | None = None,
) -> dict[str, tuple[int, int]]:
    """Raise :class:`CodeChangedError` unless the code of ``rule`` has the fingerprint ``expected``.

    Jobs check it when they start and before they write provenance, so that an artefact's key
    always names the code that made it, even when the source is edited during a run. ``spec``
    is the job's (it names the strategy of the rules that run one, :func:`code_stage`).
    Returns a stamp of the files read; given that stamp back, a later check whose files are
    all untouched is a few ``stat`` calls.
    """
    if stamp:
        try:
            if _stamp([Path(f) for f in stamp]) == stamp:
                return stamp
        except OSError:
            pass
    new_stamp: dict[str, tuple[int, int]] = {}
    stage = code_stage(rule, spec)
    now = stage_fingerprints(repo, [stage], stamp=new_stamp)[stage]
    if now != expected:
        raise CodeChangedError(
            f"the swarmcore code of rule {rule} changed {when} (fingerprint {expected[:12]} when "
            f"Snakemake planned the job, {now[:12]} now): run snakemake again to plan with it"
        )
    return new_stamp
