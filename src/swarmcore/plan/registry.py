"""Every artefact the workflow publishes, declared once.

A :class:`Target` is what a user asks Snakemake for (``snakemake table4``): a paper item
(Table 4, Fig. 9) or an experiment beyond the paper. It lists the tables and figures it
publishes, each by kind, and declares the sweeps it introduces. The planner
(:mod:`swarmcore.plan.planner`) turns the registry and a config into hash-keyed artefacts; the
Snakefile makes one target rule per entry; the report lists what the paper's targets publish.

Adding an experiment beyond the paper is one entry here (see :func:`beyond_sweep`) plus its
config list under ``sweeps:`` and the schema entry for it.

Titles may name ``{obstacles}``: the config's number of obstacles (Fig. 8-9's world).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar


@dataclass(frozen=True)
class Sweep:
    """One experiment of the paper's §5: a world field varied over a config list."""

    name: str
    world_key: str  # a swarmcore.world.World field: robots | targets | collect | obstacles ...
    setting: str  # the name of the varied quantity in the tables
    xlabel: str
    obstacles: bool = False  # run in the environment with obstacles (Fig. 8-9)
    paper: str | None = None  # file under config/paper_values with the paper's numbers
    value_type: type = int  # of the settings in the config list
    config_list: str = ""  # the key under config["sweeps"] that lists them; default: name
    paper_settings: tuple[int, ...] = ()  # the settings the paper prints a row for
    # beyond the paper: on the maps of config heldout.seed, for the strategies of
    # heldout.strategies only
    heldout: bool = False

    def __post_init__(self) -> None:
        if not self.config_list:
            object.__setattr__(self, "config_list", self.name)


# -- what a target publishes: results/tables/<name>.csv (.md), results/figures/<name>.png/.pdf


@dataclass(frozen=True)
class SweepTable:
    """A sweep's tidy table (Tables 4-6 and Fig. 9's data). ``markdown``: the title of its
    Markdown copy (none without). ``wilcoxon``: publish the rank-sum tests of RNS and RNSE
    against every strategy (as ``wilcoxon_<sweep>``) and mark the Markdown with them."""

    table: ClassVar[bool] = True  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = False  # publishes results/figures/<name>.png, .pdf

    name: str
    sweep: str
    markdown: str | None = None
    wilcoxon: bool = False


@dataclass(frozen=True)
class Slopes:
    """Extra mI per added unit of a sweep's setting (Figs. 12, 15): a table and a bar figure,
    the paper's slopes read from ``config/paper_values/<name>.csv``."""

    table: ClassVar[bool] = True  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = True  # publishes results/figures/<name>.png, .pdf

    name: str
    sweep: str
    title: str


@dataclass(frozen=True)
class EffectTable:
    """Beyond the paper: each cell of a sweep with obstacles against the same episodes
    without, with its Markdown copy titled ``markdown``."""

    table: ClassVar[bool] = True  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = False  # publishes results/figures/<name>.png, .pdf

    name: str
    sweep: str
    markdown: str


@dataclass(frozen=True)
class NetworkTable:
    """Table 3: errors, mI and dI of each network type."""

    table: ClassVar[bool] = True  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = False  # publishes results/figures/<name>.png, .pdf

    name: str
    markdown: str


@dataclass(frozen=True)
class Evolution:
    """Fig. 5: the evolution of the last layer (a figure and its curve as a table)."""

    table: ClassVar[bool] = True  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = True  # publishes results/figures/<name>.png, .pdf

    name: str
    title: str


@dataclass(frozen=True)
class DaggerRounds:
    """Beyond the paper: the rounds of DAgger on RNS (docs/dagger.md), a figure and its table:
    per network, the disagreement with PFSMS on its own states, the validation error and mI
    with its 95% interval beside PFSMS's and the travel-time bound."""

    table: ClassVar[bool] = True  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = True  # publishes results/figures/<name>.png, .pdf

    name: str
    title: str


@dataclass(frozen=True)
class SweepFigure:
    """mI or dI of every strategy against a sweep's setting; ``bound`` draws the travel-time
    lower bound (beyond the paper)."""

    table: ClassVar[bool] = False  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = True  # publishes results/figures/<name>.png, .pdf

    name: str
    sweep: str
    metric: str
    title: str
    bound: bool = False


@dataclass(frozen=True)
class EffectFigure:
    """Beyond the paper: an :class:`EffectTable` drawn against its setting."""

    table: ClassVar[bool] = False  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = True  # publishes results/figures/<name>.png, .pdf

    name: str
    effect: str
    title: str
    xscale: str = "log"


@dataclass(frozen=True)
class WorldFigure:
    """The start of an episode (Figs. 2, 8)."""

    table: ClassVar[bool] = False  # publishes results/tables/<name>.csv
    figure: ClassVar[bool] = True  # publishes results/figures/<name>.png, .pdf

    name: str
    obstacles: bool


Item = (
    SweepTable | Slopes | EffectTable | NetworkTable | Evolution | DaggerRounds | SweepFigure
    | EffectFigure | WorldFigure
)  # fmt: skip


@dataclass(frozen=True)
class Target:
    """A target rule: ``doc`` is its description in ``snakemake --list-rules``. ``beyond``:
    not the paper's, so in neither ``all`` nor the report. ``sweeps``: the sweeps this
    target introduces (others may use them by name)."""

    name: str
    doc: str
    items: tuple[Item, ...] = ()
    sweeps: tuple[Sweep, ...] = ()
    beyond: bool = False


def beyond_sweep(
    name: str, world_key: str, setting: str, xlabel: str, doc: str, markdown: str, *,
    obstacles: bool = True, value_type: type = int, figure_title: str, xscale: str = "log",
) -> Target:  # fmt: skip
    """An experiment beyond the paper: a sweep of Fig. 9's world (or one without obstacles),
    its table, each cell against the same episodes without obstacles (table and Markdown),
    and that effect drawn against the setting. Built when named, not by ``all``."""
    return Target(
        name,
        doc,
        items=(
            SweepTable(name, name),
            EffectTable(f"{name}_effect", name, markdown),
            EffectFigure(name, f"{name}_effect", figure_title, xscale),
        ),
        sweeps=(Sweep(name, world_key, setting, xlabel, obstacles, None, value_type),),
        beyond=True,
    )


#: The title of the figures that vary the avoidance rule at Fig. 9's obstacles.
_RULE_FIGURE = "Beyond the paper: mI with Fig. 9's obstacles against the same episodes without"

TARGETS: tuple[Target, ...] = (
    Target(
        "table3",
        "Table 3: train/validation/test error, mI and dI of the four network types.",
        (NetworkTable("table3", "Table 3: the four network types"),),
    ),
    Target(
        "table4",
        "Table 4: mI and dI with population 25-200 and 10 targets.",
        (SweepTable("table4", "population", "Table 4: population 25-200 (10 targets)", True),),
        (
            Sweep(
                "population",
                "robots",
                "population",
                "population size",
                paper="table4.csv",
                paper_settings=tuple(range(25, 201, 25)),
            ),
        ),  # fmt: skip
    ),
    Target(
        "table5",
        "Table 5: mI and dI with 1-50 targets and 50 robots.",
        (SweepTable("table5", "targets", "Table 5: number of targets (50 robots)", True),),
        (
            Sweep(
                "targets",
                "targets",
                "targets",
                "number of targets",
                paper="table5.csv",
                paper_settings=(1, 5, 10, 15, 20, 30, 40, 50),
            ),
        ),  # fmt: skip
    ),
    Target(
        "table6",
        "Table 6: mI and dI with collection times 1-50 (50 robots, 10 targets).",
        (
            SweepTable(
                "table6", "collect", "Table 6: collection times (50 robots, 10 targets)", True
            ),
        ),
        (
            Sweep(
                "collect",
                "collect",
                "collect",
                "collection times of targets",
                paper="table6.csv",
                paper_settings=(1, 5, 10, 15, 20, 30, 40, 50),
            ),  # fmt: skip
        ),
    ),
    Target(
        "fig2",
        "Fig. 2: the start of an episode (targets, fitness rings, the robots' grid).",
        (WorldFigure("fig2", obstacles=False),),
    ),
    Target(
        "fig5",
        "Fig. 5: the GFWA convergence curve of the network's last layer.",
        (Evolution("fig5", "Fig. 5: the evolution of the last layer (50 robots, 10 targets)"),),
    ),
    Target(
        "fig6",
        "Fig. 6: mI against population size.",
        (
            SweepFigure(
                "fig6",
                "population",
                "mI",
                "Fig. 6: mI with various population sizes (10 targets)",
                bound=True,
            ),
        ),  # fmt: skip
    ),
    Target(
        "fig7",
        "Fig. 7: dI against population size.",
        (
            SweepFigure(
                "fig7", "population", "dI", "Fig. 7: dI with various population sizes (10 targets)"
            ),
        ),
    ),
    Target(
        "fig8",
        "Fig. 8: the start of an episode with 100 small obstacles.",
        (WorldFigure("fig8", obstacles=True),),
    ),
    Target(
        "fig9",
        "Fig. 9: mI against population size with 100 small obstacles.",
        (
            SweepTable("fig9", "obstacles", wilcoxon=True),
            EffectTable(
                "fig9_effect",
                "obstacles",
                "Beyond the paper: what {obstacles} obstacles change (Fig. 9 against Table 4)",
            ),
            SweepFigure(
                "fig9",
                "obstacles",
                "mI",
                "Fig. 9: mI with various population sizes, 100 small obstacles",
            ),
        ),  # fmt: skip
        (
            Sweep(
                "obstacles",
                "robots",
                "population",
                "population size (100 obstacles)",
                obstacles=True,
                config_list="population",
            ),
        ),  # fmt: skip
    ),
    Target(
        "fig10",
        "Fig. 10: mI against the number of targets.",
        (
            SweepFigure(
                "fig10",
                "targets",
                "mI",
                "Fig. 10: mI with various numbers of targets (50 robots)",
                bound=True,
            ),
        ),  # fmt: skip
    ),
    Target(
        "fig11",
        "Fig. 11: dI against the number of targets.",
        (
            SweepFigure(
                "fig11", "targets", "dI", "Fig. 11: dI with various numbers of targets (50 robots)"
            ),
        ),
    ),
    Target(
        "fig12",
        "Fig. 12: extra mI for one added target (slopes of Fig. 10).",
        (Slopes("fig12", "targets", "Fig. 12: extra mI for one added target"),),
    ),
    Target(
        "fig13",
        "Fig. 13: mI against the collection times of targets.",
        (
            SweepFigure(
                "fig13",
                "collect",
                "mI",
                "Fig. 13: mI with various collection times (50 robots, 10 targets)",
            ),
        ),  # fmt: skip
    ),
    Target(
        "fig14",
        "Fig. 14: dI against the collection times of targets.",
        (
            SweepFigure(
                "fig14",
                "collect",
                "dI",
                "Fig. 14: dI with various collection times (50 robots, 10 targets)",
            ),
        ),  # fmt: skip
    ),
    Target(
        "fig15",
        "Fig. 15: extra mI for one added collection time (slopes of Fig. 13).",
        (Slopes("fig15", "collect", "Fig. 15: extra mI for one added collection time"),),
    ),
    Target(
        "report",
        "The report: every table and figure, ours beside the paper's (papermill notebook).",
    ),
    # Beyond the paper: DAgger on RNS's own states (RNSD). Its sweeps are the paper's with
    # rnsd among the strategies (config/dagger.yaml).
    Target(
        "dagger",
        "Beyond the paper, not in `all`: RNS trained on its own states labelled by PFSMS "
        "(DAgger, RNSD), round by round; with rnsd in `strategies` (config/dagger.yaml) RNSD "
        "joins every table and figure.",
        (
            DaggerRounds(
                "dagger", "Beyond the paper: DAgger on RNS's own states (50 robots, 10 targets)"
            ),
        ),
        beyond=True,
    ),
    # Beyond the paper: Table 4's populations on maps that no stage and no choice of the
    # training recipe ever scored a network on (Table 4's 50-robot cell is the one the recipe
    # was tuned on: docs/evolution.md §3.6-3.7), with the rank-sum tests.
    Target(
        "heldout",
        "Beyond the paper, not in `all`: Table 4's populations on maps of a seed nothing was "
        "chosen on (heldout.seed), for the strategies of heldout.strategies, with the rank-sum "
        "tests of RNS and RNSE.",
        (
            SweepTable(
                "heldout", "heldout", "Beyond the paper: population 25-200 on held-out maps", True
            ),
            SweepFigure(
                "heldout",
                "heldout",
                "mI",
                "Beyond the paper: mI with various population sizes on held-out maps (10 targets)",
                bound=True,
            ),
        ),
        (
            Sweep(
                "heldout",
                "robots",
                "population",
                "population size (held-out maps)",
                config_list="population",
                heldout=True,
            ),
        ),  # fmt: skip
        beyond=True,
    ),
    # Beyond the paper: how many obstacles it takes for the avoidance rule to cost anything.
    beyond_sweep(
        "obstacle_count",
        "obstacles",
        "obstacles",
        "number of 1 x 1 obstacles (50 robots, 10 targets)",
        "Beyond the paper, not in `all`: mI against the number of obstacles "
        "(sweeps.obstacle_count), each cell against the same episodes without.",
        "Beyond the paper: what the number of obstacles changes (50 robots, 10 targets)",
        obstacles=False,
        figure_title="Beyond the paper: mI with obstacles against the same episodes without",
    ),  # fmt: skip
    # Is Fig. 9's null effect an artefact of our push size (docs/world.md §7 gives 1-2; the
    # paper says "small")? Fig. 9's world at 50 robots, the push varied.
    beyond_sweep(
        "obstacle_push",
        "obstacle_push",
        "push",
        "size of the avoidance push (Fig. 9's obstacles, 50 robots, 10 targets)",
        "Beyond the paper, not in `all`: what Fig. 9's obstacles change with other sizes of "
        "the avoidance push (sweeps.obstacle_push), against the same episodes.",
        "Beyond the paper: what {obstacles} obstacles change with other sizes of the "
        "avoidance push (50 robots, 10 targets)",
        value_type=float,
        figure_title=_RULE_FIGURE,
    ),  # fmt: skip
    # ... or of our reading of "run into obstacles with current velocity" as the next step
    # only? The rule tests a segment this many steps long (action._avoid).
    beyond_sweep(
        "obstacle_lookahead",
        "obstacle_lookahead",
        "lookahead",
        "steps ahead the avoidance rule looks (Fig. 9's obstacles, 50 robots, 10 targets)",
        "Beyond the paper, not in `all`: what Fig. 9's obstacles change when the avoidance "
        "rule looks further ahead (sweeps.obstacle_lookahead), against the same episodes.",
        "Beyond the paper: what {obstacles} obstacles change when the avoidance rule looks "
        "further ahead (50 robots, 10 targets)",
        value_type=float,
        figure_title=_RULE_FIGURE,
    ),  # fmt: skip
)

#: The targets by name.
BY_NAME: dict[str, Target] = {t.name: t for t in TARGETS}
#: Every sweep, by name, in the order the targets declare them.
SWEEPS: dict[str, Sweep] = {s.name: s for t in TARGETS for s in t.sweeps}
#: Targets beyond the paper: built when named, not by `all`, and not in the report.
BEYOND_TARGETS: tuple[str, ...] = tuple(t.name for t in TARGETS if t.beyond)
#: Sweeps introduced by a target beyond the paper (not in the report, nor in `verify`).
BEYOND_SWEEPS: frozenset[str] = frozenset(s.name for t in TARGETS if t.beyond for s in t.sweeps)


def items(kind: type) -> list:
    """Every registry item of one kind, in the registry's order."""
    return [i for t in TARGETS for i in t.items if isinstance(i, kind)]


def _check() -> None:
    names = [t.name for t in TARGETS]
    if len(set(names)) != len(names):
        raise ValueError(f"registry: a target name is declared twice: {sorted(names)}")
    for t in TARGETS:
        for item in t.items:
            sweep = getattr(item, "sweep", None)
            if sweep is not None and sweep not in SWEEPS:
                raise ValueError(f"registry: {t.name}'s {item.name} names no sweep {sweep!r}")


_check()
