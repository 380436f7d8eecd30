"""The paper's experiments (§5) as workflow artefacts: sweep cells, tables, slopes, the plan.

* :func:`run_cell` runs one cell of a sweep (a strategy in one world, ``maps x runs_per_map``
  episodes) and writes one CSV row per episode.
* :func:`assemble_table` turns the cells of a sweep into a tidy table, our mI and dI beside
  the paper's and the difference (Tables 4-6).
* :func:`slope_table` computes the slopes of Figs. 12 and 15 from such a table.
* :func:`obstacle_effect_table`, beyond the paper, measures what obstacles change, episode by
  episode: each cell with obstacles against the same cell without (Fig. 9 against Table 4,
  and the optional sweeps over the number of obstacles, the size of the avoidance push and
  how far ahead the rule looks).
* :func:`plan` turns a config into the DAG of hash-keyed artefacts (:mod:`swarmcore.store`)
  and the published names (``results/tables/table4.csv`` ...) that the Snakefile serves.

A cell is a function of its world, strategy, episodes and seed only, not of the sweep that
asks for it: the 50-robot cell of the population sweep, the 10-target cell of the target
sweep and the 10-collection-times cell of the collection sweep are one artefact, computed
once. Every cell uses the config's ``seed``, so all strategies and all settings run on the
same maps (common random numbers, which the paired comparisons of the paper want).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import store
from .io import atomic_write
from .store import canonical_json

# pandas is imported inside the table functions: the sweep jobs (run_cell) do without it.
if TYPE_CHECKING:
    import pandas as pd

#: The paper's strategies, in the order of its tables, and how it writes their names.
PAPER_ORDER = ("rpso", "arpso", "iges", "tfs", "pfsms", "rns", "rnse")
LABELS = {
    "rpso": "RPSO",
    "arpso": "A-RPSO",
    "iges": "IGES",
    "tfs": "TFS",
    "pfsms": "PFSMS",
    "rns": "RNS",
    "rnse": "RNSE",
}
#: Strategies that run a network, and the stage that makes it.
LEARNED = {"rns": "select", "rnse": "evolve"}


@dataclass(frozen=True)
class Sweep:
    """One of the paper's experiments: a world key varied over a config list."""

    name: str
    world_key: str  # a swarmcore.world.World field: robots | targets | collect | obstacles ...
    setting: str  # the name of the varied quantity in the tables
    config_list: str  # key under config["sweeps"]
    obstacles: bool  # run in the environment with obstacles (Fig. 8-9)
    paper: str | None  # file under config/paper_values with the paper's numbers
    xlabel: str
    beyond: bool = False  # not the paper's: an optional target, in neither `all` nor the report
    value_type: type = int  # of the settings in the config list


SWEEPS: dict[str, Sweep] = {
    "population": Sweep(
        "population", "robots", "population", "population", False, "table4.csv", "population size"
    ),
    "obstacles": Sweep(
        "obstacles",
        "robots",
        "population",
        "population",
        True,
        None,
        "population size (100 obstacles)",
    ),
    "targets": Sweep(
        "targets", "targets", "targets", "targets", False, "table5.csv", "number of targets"
    ),
    "collect": Sweep(
        "collect",
        "collect",
        "collect",
        "collect",
        False,
        "table6.csv",
        "collection times of targets",
    ),
    # Beyond the paper: how many obstacles it takes for the avoidance rule to cost anything.
    "obstacle_count": Sweep(
        "obstacle_count",
        "obstacles",
        "obstacles",
        "obstacle_count",
        False,
        None,
        "number of 1 x 1 obstacles (50 robots, 10 targets)",
        beyond=True,
    ),
    # Beyond the paper: is Fig. 9's null effect an artefact of our push size (research §7
    # gives 1-2; the paper says "small")? Fig. 9's world at 50 robots, the push varied.
    "obstacle_push": Sweep(
        "obstacle_push",
        "obstacle_push",
        "push",
        "obstacle_push",
        True,
        None,
        "size of the avoidance push (Fig. 9's obstacles, 50 robots, 10 targets)",
        beyond=True,
        value_type=float,
    ),
    # ... or of our reading of "run into obstacles with current velocity" as the next step
    # only? The rule tests a segment this many steps long (action._avoid).
    "obstacle_lookahead": Sweep(
        "obstacle_lookahead",
        "obstacle_lookahead",
        "lookahead",
        "obstacle_lookahead",
        True,
        None,
        "steps ahead the avoidance rule looks (Fig. 9's obstacles, 50 robots, 10 targets)",
        beyond=True,
        value_type=float,
    ),
}

#: World fields that matter only where there are obstacles: a cell without obstacles leaves
#: them out, so the twin of a cell with any push is the one obstacle-free cell.
OBSTACLE_ONLY = ("obstacle_push", "obstacle_lookahead")


def setting_value(world: Mapping[str, Any], key: str) -> int | float:
    """A cell's value of the world field ``key``; a field its world leaves out has
    :class:`swarmcore.world.World`'s default (the default push's cell is Fig. 9's)."""
    from .world import World

    if key in world:
        v = world[key]
    else:
        v = next(f.default for f in fields(World) if f.name == key)
    return int(v) if isinstance(v, (int, np.integer)) else float(v)


def without_obstacles(world: Mapping[str, Any]) -> dict[str, Any]:
    """``world`` with no obstacles, and without the fields that only obstacles use."""
    return {**{k: v for k, v in world.items() if k not in OBSTACLE_ONLY}, "obstacles": 0}


@dataclass
class Plan:
    """What a config asks for: the store, the published names and the targets."""

    store: store.Store
    tables: dict[str, store.Artefact] = field(default_factory=dict)
    figures: dict[str, store.Artefact] = field(default_factory=dict)
    markdown: dict[str, store.Artefact] = field(default_factory=dict)
    report: store.Artefact | None = None
    targets: dict[str, list[str]] = field(default_factory=dict)
    pending: dict[str, str] = field(default_factory=dict)

    @property
    def ready_targets(self) -> list[str]:
        return [t for t in self.targets if t not in self.pending]

    def files(self, target: str) -> list[str]:
        """The published files a target stands for; a pending target raises with the reason.

        ``all`` is every ready target of the paper; the targets beyond it
        (:data:`BEYOND_TARGETS`) are asked for by name.
        """
        if target == "all":
            paper = [t for t in self.ready_targets if t not in BEYOND_TARGETS]
            return sorted({f for t in paper for f in self.targets[t]})
        if target in self.pending:
            raise PendingStageError(self.pending[target])
        return self.targets[target]


class PendingStageError(RuntimeError):
    """A target whose stage does not exist yet."""


class ConfigError(ValueError):
    """A config value the schema allows but the code cannot serve; the message names the key."""


# --------------------------------------------------------------------------------------------
# Running one cell


def compile_lock_path() -> Path:
    import numba

    base = Path(numba.config.CACHE_DIR or tempfile.gettempdir())
    base.mkdir(parents=True, exist_ok=True)
    return base / ".swarmcore-compile.lock"


@contextlib.contextmanager
def compile_lock() -> Iterator[None]:
    """Exclusive lock around numba compilation, shared by every process on this machine.

    numba's on-disk cache is not safe when several processes compile the same kernel at once
    (numba#4807): the first simulation job compiles and writes the cache under the lock, the
    others wait and then only load it.
    """
    with open(compile_lock_path(), "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def run_cell(
    spec: Mapping[str, Any],
    out: str | os.PathLike,
    workers: int = 1,
    weights: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """Run one sweep cell and write ``map, run, iterations, censored`` per episode to ``out``.

    ``spec`` is the cell's parameters as :func:`plan` builds them: ``strategy``,
    ``strategy_params``, ``world`` (robots, targets, collect, obstacles, max_iters,
    grid_spacing), ``maps``, ``runs_per_map``, ``first_map`` and ``seed``. The learned
    strategies (``rns``, ``rnse`` and the networks of Table 3, ``mlp``) are the ``mlp``
    strategy on the ``weights`` file. Returns the run's summary.
    """
    from .engine import simulate, warm_up
    from .strategies import make
    from .world import World

    name = spec["strategy"]
    if simulated_as(name) == "mlp":
        if weights is None:
            raise ConfigError(f"cell: strategy {name!r} needs a weights file")
        strategy = make("mlp", weights=weights, **spec["strategy_params"])
    else:
        strategy = make(name, **spec["strategy_params"])
    world = World(**spec["world"])
    with compile_lock():
        warm_up(strategy, world)
    res = simulate(
        strategy,
        world=world,
        maps=int(spec["maps"]),
        runs_per_map=int(spec["runs_per_map"]),
        first_map=int(spec["first_map"]),
        seed=int(spec["seed"]),
        workers=int(workers),
    )
    atomic_write(out, lambda p: write_episodes(p, res.maps, res.runs, res.iterations, res.censored))
    return res.summary()


def write_episodes(
    path: str | os.PathLike,
    maps: np.ndarray,
    runs: np.ndarray,
    iterations: np.ndarray,
    censored: np.ndarray,
) -> None:
    """A cell's episodes as CSV (``map,run,iterations,censored``, ``True``/``False``), the bytes
    pandas' ``to_csv(index=False)`` writes; by hand, because importing pandas cost a sweep job
    0.16 s of its 1-2 s."""
    rows = zip(maps.tolist(), runs.tolist(), iterations.tolist(), censored.tolist(), strict=True)
    with open(path, "w", newline="") as f:
        f.write("map,run,iterations,censored\n")
        f.writelines(f"{m},{r},{i},{bool(c)}\n" for m, r, i, c in rows)


# --------------------------------------------------------------------------------------------
# Tables


def read_paper(path: str | os.PathLike | None) -> pd.DataFrame:
    """The paper's values as a tidy frame (strategy, setting, value, mI, dI); empty for None."""
    import pandas as pd

    if path is None:
        return pd.DataFrame(columns=["strategy", "setting", "value", "mI", "dI"])
    return pd.read_csv(path)


def _order(strategies: Sequence[str]) -> list[str]:
    rank = {s: i for i, s in enumerate(PAPER_ORDER)}
    return sorted(strategies, key=lambda s: (rank.get(s, len(rank)), s))


def cell_summary(episodes: pd.DataFrame) -> dict[str, Any]:
    """mI, dI (sample standard deviation, as the engine), episodes and censored of one cell."""
    it = episodes["iterations"].to_numpy(dtype=float)
    return {
        "episodes": int(len(it)),
        "censored": int(episodes["censored"].astype(bool).sum()),
        "mI": float(np.mean(it)),
        "dI": float(np.std(it, ddof=1)) if len(it) > 1 else 0.0,
    }


def assemble_table(
    spec: Mapping[str, Any],
    cells: Sequence[str | os.PathLike],
    paper: str | os.PathLike | None,
    out: str | os.PathLike,
) -> pd.DataFrame:
    """The tidy table of one sweep: per strategy and setting our mI, dI beside the paper's.

    ``spec["cells"]`` lists the cell parameters in the order of ``cells`` (their per-episode
    CSVs); ``spec["setting"]`` names the varied quantity and ``spec["world_key"]`` the world
    key it is. Columns: strategy, setting, value, robots, targets, collect, obstacles,
    episodes, censored, mI, dI, paper_mI, paper_dI, diff_mI, diff_dI (ours minus the paper's)
    and rel_mI, rel_dI (the difference in % of the paper's value).
    """
    import pandas as pd

    if len(spec["cells"]) != len(cells):
        raise ValueError(f"{len(spec['cells'])} cell specs but {len(cells)} cell files")
    rows = []
    for cell, path in zip(spec["cells"], cells, strict=True):
        w = cell["world"]
        rows.append(
            {
                "strategy": cell["strategy"],
                "setting": spec["setting"],
                "value": setting_value(w, spec["world_key"]),
                "robots": w["robots"],
                "targets": w["targets"],
                "collect": w["collect"],
                "obstacles": w["obstacles"],
                **cell_summary(pd.read_csv(path)),
            }
        )
    df = pd.DataFrame(rows)
    ref = read_paper(paper)
    ref = ref[ref["setting"] == spec["setting"]] if len(ref) else ref
    ref = ref.rename(columns={"mI": "paper_mI", "dI": "paper_dI"})[
        ["strategy", "value", "paper_mI", "paper_dI"]
    ]
    df = df.merge(ref, on=["strategy", "value"], how="left")
    for m in ("mI", "dI"):
        df[f"diff_{m}"] = df[m] - df[f"paper_{m}"]
        df[f"rel_{m}"] = 100.0 * df[f"diff_{m}"] / df[f"paper_{m}"]
    order = {s: i for i, s in enumerate(_order(df["strategy"].unique()))}
    df = df.sort_values(
        ["strategy", "value"], key=lambda c: c.map(order) if c.name == "strategy" else c
    )
    df = df.reset_index(drop=True)
    df = df.round(
        {
            "mI": 3,
            "dI": 3,
            "paper_mI": 3,
            "paper_dI": 3,
            "diff_mI": 3,
            "diff_dI": 3,
            "rel_mI": 2,
            "rel_dI": 2,
        }
    )
    atomic_write(out, lambda p: df.to_csv(p, index=False))
    return df


def _ci(lstsq: Any, v: np.ndarray, m: np.ndarray) -> dict[str, float]:
    if len(v) < 3:
        return {"lstsq_ci_low": float("nan"), "lstsq_ci_high": float("nan")}
    r = lstsq(v, m)
    return {"lstsq_ci_low": r.ci_low, "lstsq_ci_high": r.ci_high}


def slope_table(
    table: str | os.PathLike, paper: str | os.PathLike | None, out: str | os.PathLike
) -> pd.DataFrame:
    """Extra mI per added target or collection time (Figs. 12 and 15), per strategy.

    ``slope`` is the paper's definition, (mI at the last setting - mI at the first) / (last -
    first): it reproduces every published slope from Tables 5 and 6 to the printed digits
    (e.g. PFSMS (236.5 - 84.8) / 49 = 3.10). ``slope_lstsq`` is the least-squares slope over
    all settings with its 95% confidence interval (``lstsq_ci_low``, ``lstsq_ci_high``; NaN
    with fewer than three settings). Columns: strategy, setting, first, last, slope,
    slope_lstsq, lstsq_ci_low, lstsq_ci_high, paper_slope, diff, rel (% of the paper's slope).
    """
    import pandas as pd

    from .stats import slope as lstsq

    df = pd.read_csv(table)
    rows = []
    for s in _order(df["strategy"].unique()):
        d = df[df["strategy"] == s].sort_values("value")
        v = d["value"].to_numpy(dtype=float)
        m = d["mI"].to_numpy(dtype=float)
        if len(v) < 2:
            raise ValueError(f"{s}: a slope needs at least two settings, got {len(v)}")
        rows.append(
            {
                "strategy": s,
                "setting": d["setting"].iloc[0],
                "first": int(v[0]),
                "last": int(v[-1]),
                "slope": (m[-1] - m[0]) / (v[-1] - v[0]),
                "slope_lstsq": float(np.polyfit(v, m, 1)[0]),
                **_ci(lstsq, v, m),
            }
        )
    out_df = pd.DataFrame(rows)
    ref = read_paper(paper) if paper is not None else pd.DataFrame(columns=["strategy", "slope"])
    ref = ref.rename(columns={"slope": "paper_slope"})[["strategy", "paper_slope"]]
    out_df = out_df.merge(ref, on="strategy", how="left")
    out_df["diff"] = out_df["slope"] - out_df["paper_slope"]
    out_df["rel"] = 100.0 * out_df["diff"] / out_df["paper_slope"]
    out_df = out_df.round(
        {"slope": 3, "slope_lstsq": 3, "lstsq_ci_low": 3, "lstsq_ci_high": 3, "paper_slope": 3,
         "diff": 3, "rel": 2}
    )  # fmt: skip
    atomic_write(out, lambda p: out_df.to_csv(p, index=False))
    return out_df


def _free_of_obstacles(cell: Mapping[str, Any]) -> str:
    """A cell's parameters with no obstacles, as a key that finds its obstacle-free twin."""
    return canonical_json({**cell, "world": without_obstacles(cell["world"])})


def obstacle_effect_table(
    spec: Mapping[str, Any], cells: Sequence[str | os.PathLike], out: str | os.PathLike
) -> pd.DataFrame:
    """Beyond the paper: the change in iterations that obstacles cause, per cell, episode by
    episode (Fig. 9's remark "the mI in obstructive environments is a little higher").

    ``spec["cells"]`` lists the cell parameters in the order of ``cells`` (their episode CSVs):
    cells with obstacles and, for each, its twin without (the same strategy, world, maps, runs
    and seed). A map's targets do not depend on its obstacles (:func:`swarmcore.world.make_map`
    draws them first) and a run's stream is the same, so the two cells run the same episodes
    and differ only from a robot's first obstacle on: the pairs resolve changes far below the
    cells' spread (:func:`swarmcore.stats.paired_difference`). The runs of one map share its
    obstacles, so the pairs are clustered by map: the standard error is the cluster-robust
    one over the maps, and the test is on the maps' mean differences. (On Fig. 9's default
    cells that error is 0.8-1.5 times, median 1.06, the one that takes the 1000 pairs as
    independent; with 10000 obstacles up to 2.1 times.) One row per cell with
    obstacles: strategy, setting, value, robots, targets, collect, obstacles, episodes, maps,
    mI_free, mI, diff (mean of with - without), diff_se, diff_low and diff_high (the 95% t
    interval), rel, rel_se, rel_low, rel_high (the same in % of mI_free, taken as fixed),
    changed (the share of episodes whose iterations differ) and p (two-sided Wilcoxon
    signed-rank test of the maps' mean differences, NaN when no episode changed).
    """
    import pandas as pd

    from .stats import paired_difference

    if len(spec["cells"]) != len(cells):
        raise ValueError(f"{len(spec['cells'])} cell specs but {len(cells)} cell files")
    free = {
        _free_of_obstacles(c): path
        for c, path in zip(spec["cells"], cells, strict=True)
        if int(c["world"]["obstacles"]) == 0
    }
    rows = []
    read: dict[str | os.PathLike, pd.DataFrame] = {}
    for cell, path in zip(spec["cells"], cells, strict=True):
        w = cell["world"]
        if int(w["obstacles"]) == 0:
            continue
        twin = free.get(_free_of_obstacles(cell))
        if twin is None:
            raise ValueError(
                f"{cell['strategy']} with {w['obstacles']} obstacles ({path}): no cell of the "
                "same strategy, world, episodes and seed without obstacles among the inputs"
            )
        if twin not in read:  # one twin may serve several counts of obstacles
            read[twin] = pd.read_csv(twin).sort_values(["map", "run"], kind="stable")
        a = read[twin]
        b = pd.read_csv(path).sort_values(["map", "run"], kind="stable")
        if not np.array_equal(a[["map", "run"]].to_numpy(), b[["map", "run"]].to_numpy()):
            raise ValueError(f"{path} and {twin} do not hold the same (map, run) episodes")
        d = paired_difference(
            a["iterations"].to_numpy(float),
            b["iterations"].to_numpy(float),
            groups=a["map"].to_numpy(),
        )
        base = float(a["iterations"].mean())
        rows.append(
            {
                "strategy": cell["strategy"], "setting": spec["setting"],
                "value": setting_value(w, spec["world_key"]), "robots": w["robots"],
                "targets": w["targets"], "collect": w["collect"], "obstacles": w["obstacles"],
                "episodes": d.n, "maps": d.groups, "mI_free": base,
                "mI": float(b["iterations"].mean()),
                "diff": d.mean, "diff_se": d.stderr, "diff_low": d.ci_low,
                "diff_high": d.ci_high, "rel": 100.0 * d.mean / base,
                "rel_se": 100.0 * d.stderr / base, "rel_low": 100.0 * d.ci_low / base,
                "rel_high": 100.0 * d.ci_high / base, "changed": d.changed, "p": d.pvalue,
            }
        )  # fmt: skip
    if not rows:
        raise ValueError("obstacle_effect_table: no cell with obstacles among the inputs")
    df = pd.DataFrame(rows)
    order = {s: i for i, s in enumerate(_order(df["strategy"].unique()))}
    df = df.sort_values(
        ["strategy", "value"], key=lambda c: c.map(order) if c.name == "strategy" else c
    ).reset_index(drop=True)
    atomic_write(out, lambda p: df.to_csv(p, index=False, float_format="%.6g"))
    return df


def pooled_effect(effect: pd.DataFrame) -> pd.DataFrame:
    """Per strategy, the mean of an :func:`obstacle_effect_table`'s ``rel`` over its settings,
    with a 95% normal interval from the settings' ``rel_se`` taken as independent (the cells
    of different settings run on the same maps, but with other worlds; no other dependence is
    modelled). Columns: strategy, settings, rel, rel_low, rel_high, above (settings with
    rel > 0)."""
    import pandas as pd

    rows = []
    for s in _order(effect["strategy"].unique()):
        d = effect[effect["strategy"] == s]
        k = len(d)
        rel = float(d["rel"].mean())
        half = 1.959964 * float(np.sqrt((d["rel_se"] ** 2).sum())) / k
        rows.append(
            {"strategy": s, "settings": k, "rel": rel, "rel_low": rel - half,
             "rel_high": rel + half, "above": int((d["rel"] > 0).sum())}
        )  # fmt: skip
    columns = ["strategy", "settings", "rel", "rel_low", "rel_high", "above"]
    return pd.DataFrame(rows, columns=columns)


#: The strategies the paper tests against every other one (§5: two-sided rank-sum tests).
TESTED = ("rns", "rnse")


def wilcoxon_table(
    spec: Mapping[str, Any], cells: Sequence[str | os.PathLike], out: str | os.PathLike
) -> pd.DataFrame:
    """Two-sided Wilcoxon rank-sum tests of RNS and RNSE against every other strategy, per setting.

    ``spec`` is a sweep table's spec (its ``cells`` in the order of ``cells``). The samples are
    the cells' per-episode iterations (censored episodes at the cap, as in mI). One row per
    (setting, tested strategy, other strategy): both mI, U, z, the p-value
    (:func:`swarmcore.stats.ranksum`, MATLAB's ``ranksum``), and Holm's adjusted p-value over
    every test of the sweep (the family); ``significant`` is p < 0.05, as the paper's 95%
    level, and ``significant_holm`` the same for the adjusted value.
    """
    import pandas as pd

    from .stats import holm, ranksum

    if len(spec["cells"]) != len(cells):
        raise ValueError(f"{len(spec['cells'])} cell specs but {len(cells)} cell files")
    samples: dict[tuple[str, int | float], np.ndarray] = {}
    for cell, path in zip(spec["cells"], cells, strict=True):
        value = setting_value(cell["world"], spec["world_key"])
        samples[(cell["strategy"], value)] = pd.read_csv(path)["iterations"].to_numpy(float)
    strategies = _order(sorted({s for s, _ in samples}))
    values = sorted({v for _, v in samples})
    rows = []
    for v in values:
        for a in (t for t in TESTED if t in strategies):
            for b in (t for t in strategies if t != a):
                if a in TESTED and b in TESTED and TESTED.index(b) < TESTED.index(a):
                    continue  # RNS against RNSE once
                r = ranksum(samples[(a, v)], samples[(b, v)])
                rows.append(
                    {
                        "setting": spec["setting"], "value": v, "strategy": a, "other": b,
                        "mI": float(np.mean(samples[(a, v)])),
                        "other_mI": float(np.mean(samples[(b, v)])),
                        "U": r.statistic, "z": r.z, "p": r.pvalue, "n": r.n_a, "other_n": r.n_b,
                    }
                )  # fmt: skip
    cols = ["setting", "value", "strategy", "other", "mI", "other_mI", "U", "z", "p", "n"]
    df = pd.DataFrame(rows, columns=[*cols, "other_n"])
    df["p_holm"] = holm(df["p"].to_numpy()) if len(df) else []
    df["significant"] = df["p"] < 0.05
    df["significant_holm"] = df["p_holm"] < 0.05
    atomic_write(out, lambda p: df.to_csv(p, index=False, float_format="%.6g"))
    return df


def _md(rows: Sequence[Sequence[str]]) -> str:
    head, *body = rows
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines) + "\n"


def _ours_paper(ours: float, paper: float) -> str:
    import pandas as pd

    if pd.isna(paper):
        return f"{ours:.1f}"
    return f"{ours:.1f} ({paper:.1f}, {100.0 * (ours - paper) / paper:+.1f}%)"


def _effect_markdown(df: pd.DataFrame, title: str, *, pooled: bool) -> str:
    """An :func:`obstacle_effect_table` as Markdown: a row per setting, a column per strategy,
    and with ``pooled`` their :func:`pooled_effect` (over populations; not over obstacle
    counts, where a mean of 100 and 10000 obstacles means nothing)."""
    strategies = _order(df["strategy"].unique())

    def pct(rel: float, lo: float, hi: float) -> str:
        return f"{rel:+.2f}% [{lo:+.2f}, {hi:+.2f}]"

    rows = [[df["setting"].iloc[0]] + [LABELS.get(s, s) for s in strategies]]
    for v in sorted(df["value"].unique()):
        row = [f"{v:g}"]
        for s in strategies:
            d = df[(df["strategy"] == s) & (df["value"] == v)]
            row.append("" if d.empty else pct(*d[["rel", "rel_low", "rel_high"]].iloc[0]))
        rows.append(row)
    if pooled:
        mean = pooled_effect(df).set_index("strategy")
        rows.append(
            ["mean"] + [pct(*mean.loc[s, ["rel", "rel_low", "rel_high"]]) for s in strategies]
        )
        rows.append(["settings above"] + [f"{mean.loc[s, 'above']} of {mean.loc[s, 'settings']}"
                                          for s in strategies])  # fmt: skip
    obstacles = sorted(int(o) for o in df["obstacles"].unique())
    changed = 100.0 * float(df["changed"].mean())
    return (
        f"{title}\n\nmI with obstacles ({', '.join(map(str, obstacles))}) against the same "
        "episodes without, in % of the obstacle-free mI, with the 95% interval of the paired "
        f"difference. {changed:.0f}% of the episodes changed at all.\n\n" + _md(rows)
    )


def markdown_table(
    spec: Mapping[str, Any],
    table: str | os.PathLike,
    out: str | os.PathLike,
    wilcoxon: str | os.PathLike | None = None,
) -> str:
    """A published table as Markdown: ours, then (the paper's, the difference in %).

    ``spec['kind']``: ``sweep`` (Tables 4-6: one row per setting, a column per strategy, mI
    then dI), ``networks`` (Table 3) or ``effect`` (an :func:`obstacle_effect_table`: the
    change in % with its interval per setting and strategy, and with ``spec['pooled']`` (the
    default) their :func:`pooled_effect`). With
    ``wilcoxon`` (a :func:`wilcoxon_table`), an RNS or RNSE entry is followed by ``= X`` for
    each strategy X from which it does not differ significantly (two-sided rank-sum test,
    p >= 0.05), the way the paper's text reports them.
    """
    import pandas as pd

    df = pd.read_csv(table)
    title = spec.get("title", "")
    if spec["kind"] == "networks":
        rows = [["network", "train_error", "vali_error", "test_error", "mI", "dI", "networks"]]
        for _, r in df.iterrows():
            rows.append(
                [r["network"]]
                + [f"{r[c]:.4f} ({r[f'paper_{c}']:.2f})" for c in
                   ("train_error", "vali_error", "test_error")]
                + [_ours_paper(r["mI"], r["paper_mI"]), _ours_paper(r["dI"], r["paper_dI"])]
                + [str(int(r["networks"]))]
            )  # fmt: skip
        text = (
            f"{title}\n\nOurs (the paper's, difference). Errors: MSE on (heading / pi, state).\n\n"
        )
        atomic_write(out, lambda p: p.write_text(text + _md(rows)))
        return text
    if spec["kind"] == "effect":
        text = _effect_markdown(df, title, pooled=bool(spec.get("pooled", True)))
        atomic_write(out, lambda p: p.write_text(text))
        return text
    same: dict[tuple[str, int], list[str]] = {}
    if wilcoxon is not None:
        w = pd.read_csv(wilcoxon)
        for _, r in w[~w["significant"].astype(bool)].iterrows():
            same.setdefault((r["strategy"], int(r["value"])), []).append(
                LABELS.get(r["other"], r["other"])
            )
            if r["other"] in TESTED:
                same.setdefault((r["other"], int(r["value"])), []).append(LABELS[r["strategy"]])
    strategies = _order(df["strategy"].unique())
    parts = [f"{title}\n\nOurs (the paper's, difference in %)."]
    if wilcoxon is not None:
        parts[0] += " `= X`: no significant difference from X (two-sided rank-sum, 95%)."
    for metric in ("mI", "dI"):
        rows = [[df["setting"].iloc[0]] + [LABELS.get(s, s) for s in strategies]]
        for v in sorted(df["value"].unique()):
            row = [str(v)]
            for s in strategies:
                d = df[(df["strategy"] == s) & (df["value"] == v)]
                if d.empty:
                    row.append("")
                    continue
                r = d.iloc[0]
                cell = _ours_paper(r[metric], r[f"paper_{metric}"])
                if metric == "mI" and same.get((s, int(v))):
                    cell += " " + " ".join(f"= {x}" for x in same[(s, int(v))])
                row.append(cell)
            rows.append(row)
        parts.append(f"**{metric}**\n\n" + _md(rows))
    text = "\n\n".join(parts)
    atomic_write(out, lambda p: p.write_text(text))
    return text


# --------------------------------------------------------------------------------------------
# The plan: config -> artefacts, published names, targets

#: Functions whose code keys each rule's artefacts (see store.CodeFingerprinter), and the
#: adapter script each rule runs.
STAGE_CODE: dict[str, tuple[list[str], str]] = {
    "cell": (["swarmcore.experiments:run_cell"], "cell.py"),
    "sweep_table": (["swarmcore.experiments:assemble_table"], "sweep_table.py"),
    "slopes": (["swarmcore.experiments:slope_table"], "slopes.py"),
    "wilcoxon": (["swarmcore.experiments:wilcoxon_table"], "wilcoxon.py"),
    "markdown": (["swarmcore.experiments:markdown_table"], "markdown.py"),
    "report_notebook": (["swarmcore.report:build", "swarmcore.report:claims"], "report.py"),
    "sweep_figure": (["swarmcore.plots:sweep_figure"], "sweep_figure.py"),
    "slope_figure": (["swarmcore.plots:slope_figure"], "slope_figure.py"),
    "world_figure": (["swarmcore.plots:world_figure"], "world_figure.py"),
    "dataset": (["swarmcore.learning:make_dataset"], "dataset.py"),
    "train": (["swarmcore.learning:train_network"], "train.py"),
    "network_table": (["swarmcore.learning:network_table"], "network_table.py"),
    "select": (["swarmcore.learning:select_network"], "select.py"),
    "evolve": (["swarmcore.learning:evolve"], "evolve.py"),
    "evolution_figure": (["swarmcore.plots:evolution_figure"], "evolution_figure.py"),
    "obstacle_effect": (["swarmcore.experiments:obstacle_effect_table"], "obstacle_effect.py"),
    "effect_figure": (["swarmcore.plots:effect_figure"], "effect_figure.py"),
}

#: Targets whose stages do not exist yet, and why.
PENDING: dict[str, str] = {}

#: Paper artefact -> (published tables, published figures).
TARGETS: dict[str, tuple[list[str], list[str]]] = {
    "table3": (["table3"], []),
    "table4": (["table4"], []),
    "table5": (["table5"], []),
    "table6": (["table6"], []),
    "fig2": ([], ["fig2"]),
    "fig5": (["fig5"], ["fig5"]),
    "fig6": ([], ["fig6"]),
    "fig7": ([], ["fig7"]),
    "fig8": ([], ["fig8"]),
    "fig9": (["fig9", "fig9_effect"], ["fig9"]),
    "fig10": ([], ["fig10"]),
    "fig11": ([], ["fig11"]),
    "fig12": (["fig12"], ["fig12"]),
    "fig13": ([], ["fig13"]),
    "fig14": ([], ["fig14"]),
    "fig15": (["fig15"], ["fig15"]),
    "report": ([], []),  # results/report/index.html, added by plan()
    "obstacle_count": (["obstacle_count", "obstacle_count_effect"], ["obstacle_count"]),
    "obstacle_push": (["obstacle_push", "obstacle_push_effect"], ["obstacle_push"]),
    "obstacle_lookahead": (
        ["obstacle_lookahead", "obstacle_lookahead_effect"],
        ["obstacle_lookahead"],
    ),
}
#: Targets beyond the paper: built when named, not by `all`, and not in the report.
BEYOND_TARGETS = ("obstacle_count", "obstacle_push", "obstacle_lookahead")

#: Published tables: name -> (sweep, kind).
TABLES = {
    "table4": ("population", "sweep"),
    "table5": ("targets", "sweep"),
    "table6": ("collect", "sweep"),
    "fig9": ("obstacles", "sweep"),
    "obstacle_count": ("obstacle_count", "sweep"),
    "obstacle_push": ("obstacle_push", "sweep"),
    "obstacle_lookahead": ("obstacle_lookahead", "sweep"),
    "fig12": ("targets", "slopes"),
    "fig15": ("collect", "slopes"),
}
#: Published sweep figures: name -> (sweep, metric, title).
SWEEP_FIGURES = {
    "fig6": ("population", "mI", "Fig. 6: mI with various population sizes (10 targets)"),
    "fig7": ("population", "dI", "Fig. 7: dI with various population sizes (10 targets)"),
    "fig9": ("obstacles", "mI", "Fig. 9: mI with various population sizes, 100 small obstacles"),
    "fig10": ("targets", "mI", "Fig. 10: mI with various numbers of targets (50 robots)"),
    "fig11": ("targets", "dI", "Fig. 11: dI with various numbers of targets (50 robots)"),
    "fig13": ("collect", "mI", "Fig. 13: mI with various collection times (50 robots, 10 targets)"),
    "fig14": ("collect", "dI", "Fig. 14: dI with various collection times (50 robots, 10 targets)"),
}
SLOPE_FIGURES = {
    "fig12": ("targets", "Fig. 12: extra mI for one added target"),
    "fig15": ("collect", "Fig. 15: extra mI for one added collection time"),
}
WORLD_FIGURES = {"fig2": False, "fig8": True}  # name -> with obstacles
#: Beyond the paper: published tables of what obstacles change, episode by episode
#: (:func:`obstacle_effect_table`): name -> the sweep whose cells with obstacles are paired
#: with their twins without.
EFFECT_TABLES = {
    "fig9_effect": "obstacles",  # Fig. 9 against Table 4
    "obstacle_count_effect": "obstacle_count",
    "obstacle_push_effect": "obstacle_push",
    "obstacle_lookahead_effect": "obstacle_lookahead",
}
#: The title of the figures that vary the avoidance rule at Fig. 9's obstacles.
_RULE_FIGURE_TITLE = (
    "Beyond the paper: mI with Fig. 9's obstacles against the same episodes without"
)
#: ... and their figures: name -> (effect table, title, x axis scale).
EFFECT_FIGURES = {
    "obstacle_count": (
        "obstacle_count_effect",
        "Beyond the paper: mI with obstacles against the same episodes without",
        "log",
    ),
    "obstacle_push": ("obstacle_push_effect", _RULE_FIGURE_TITLE, "log"),
    "obstacle_lookahead": ("obstacle_lookahead_effect", _RULE_FIGURE_TITLE, "log"),
}
#: Beyond the paper: figures with the travel-time lower bound drawn in.
BOUND_FIGURES = ("fig6", "fig10")


#: Rules that run one strategy. Their code is fingerprinted per strategy, as
#: ``rule/strategy`` (:func:`code_stage`): the rule's functions and that strategy's class,
#: with the registry hashed as written but not followed (DESIGN.md §7: an edit to RPSO
#: reruns RPSO's cells, not PFSMS's data set and everything trained on it).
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
        from .dataset import TARGET_STRATEGY

        name = (spec or {}).get("strategy", TARGET_STRATEGY)
    else:
        if spec is None or "strategy" not in spec:
            raise ConfigError(f"{rule}: the job's spec names no strategy")
        name = spec["strategy"]
    return f"{rule}/{simulated_as(name)}"


def simulated_as(strategy: str) -> str:
    """The registry strategy a config strategy runs as: the learned ones are ``mlp``."""
    return "mlp" if strategy in LEARNED else strategy


def stage_entries(stage: str) -> tuple[list[str], str, list[str]]:
    """Entries, adapter script and shallow names of a stage (a rule or ``rule/strategy``)."""
    from .strategies import REGISTRY

    rule, _, strategy = stage.partition("/")
    entries, script = STAGE_CODE[rule]
    if not strategy:
        return list(entries), script, []
    if rule not in STRATEGY_RULES or strategy not in REGISTRY:
        raise ConfigError(
            f"code stage {stage!r}: {strategy!r} is not a strategy or {rule!r} does not run one "
            f"(rules that do: {', '.join(STRATEGY_RULES)})"
        )
    cls = REGISTRY[strategy]
    return [*entries, f"{cls.__module__}:{cls.__name__}"], script, [REGISTRY_ENTRY]


class StageCode(dict[str, str]):
    """Code fingerprints by stage name (:func:`code_stage`), computed on first use from the
    checkout ``repo`` with one shared :class:`~swarmcore.store.CodeFingerprinter`."""

    def __init__(self, repo: str | os.PathLike) -> None:
        super().__init__()
        self.repo = Path(repo)
        self.fp = store.CodeFingerprinter(self.repo / "src")

    def script(self, stage: str) -> Path:
        return self.repo / "workflow" / "scripts" / stage_entries(stage)[1]

    def __missing__(self, stage: str) -> str:
        entries, _, shallow = stage_entries(stage)
        self[stage] = self.fp.fingerprint(entries, [self.script(stage)], shallow)
        return self[stage]


def stage_fingerprints(
    repo: str | os.PathLike, stages: Sequence[str] | None = None, *, stamp: dict | None = None
) -> dict[str, str]:
    """The code fingerprint of each stage (a rule of :data:`STAGE_CODE`, or ``rule/strategy``
    for :data:`STRATEGY_RULES`), read from the checkout ``repo``; by default every rule,
    the strategy rules as a whole (their code with every strategy).

    A ``stamp`` dict, if given, is filled with (mtime, size) of every file read.
    """
    code = StageCode(repo)
    out = {stage: code[stage] for stage in (STAGE_CODE if stages is None else stages)}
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


class CodeChangedError(RuntimeError):
    """The code of a rule changed between planning a job and running it."""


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


def check_strategies(config: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Each configured strategy's effective parameters (its defaults updated by the config).

    Raises :class:`ConfigError` naming the key for a strategy swarmcore does not know or a
    parameter it does not take.
    """
    from .strategies import REGISTRY, make

    out = {}
    overrides = config.get("strategy_params") or {}
    for name in sorted(overrides):
        if name not in config["strategies"]:
            raise ConfigError(
                f"strategy_params: {name!r} is not in strategies {config['strategies']}"
            )
    for name in config["strategies"]:
        if name in LEARNED:
            if overrides.get(name):
                raise ConfigError(
                    f"strategy_params: {name!r} takes no parameters (its network comes from the "
                    f"{LEARNED[name]} stage)"
                )
            out[name] = {}
            continue
        if name == "mlp":
            raise ConfigError(
                "strategies: 'mlp' needs a weights file; the workflow runs its networks as 'rns' "
                "(trained) and 'rnse' (evolved)"
            )
        if name not in REGISTRY:
            known = ", ".join(sorted(set(REGISTRY) - {"mlp"}) + sorted(LEARNED))
            raise ConfigError(f"strategies: {name!r} is not a swarmcore strategy (known: {known})")
        try:
            out[name] = dict(make(name, **(overrides.get(name) or {})).params)
        except ValueError as exc:  # UnknownStrategyError, ParameterError
            raise ConfigError(f"strategy_params: {exc}") from None
    return out


def _plan_learning(
    config: Mapping[str, Any],
    st: store.Store,
    p: Plan,
    code: Mapping[str, str],
    root: str,
    cell: Any,
    world_of: Any,
    paper: Any,
) -> dict[str, store.Artefact]:
    """Stages 1 and 2 (DESIGN.md §5.1-5.4): dataset, trainings, Table 3, RNS, evolution, Fig. 5.

    Returns the weights artefact of each learned strategy (``rns``: the selection, ``rnse``:
    the first optimiser's evolution), which the sweeps' cells of those strategies read.
    """
    from .learning import train_config
    from .world import ParameterError

    # The data set's world is the sweeps' default one (50 robots, 10 targets, 10 collection
    # times, the start grid's spacing); its episodes stop at iteration 199 whatever max_iters.
    ds_cfg = {**config["dataset"], "world": {k: v for k, v in world_of().items()
                                             if k not in ("obstacles", "max_iters")}}  # fmt: skip
    if int(ds_cfg["seed"]) == int(config["seed"]):
        raise ConfigError(
            f"dataset.seed: {ds_cfg['seed']} is also 'seed'; the networks would be scored on the "
            "maps they were trained on (use another seed)"
        )
    if int(config["evolve"]["fitness"]["seed"]) == int(config["seed"]):
        raise ConfigError(
            "evolve.fitness.seed: equal to 'seed'; RNSE would be measured on its fitness maps "
            "(use another seed)"
        )
    ds = st.add(
        store.Artefact(
            "dataset",
            ds_cfg,
            {},
            code[code_stage("dataset", ds_cfg)],
            {"dataset": "dataset.npz", "summary": "summary.json"},
            seeds={
                "seed": ds_cfg["seed"],
                "derivation": "maps, runs, sampling and split: "
                "swarmcore.rng trees of the dataset seed (labels 0, 1, 20, 21)",
            },
            root=root,
        )
    )
    tr = config["train"]
    try:
        train_config({"net_type": tr["types"][0], **tr["config"]})
    except (ParameterError, TypeError) as exc:
        raise ConfigError(f"train.config: {exc}") from None
    trainings: list[store.Artefact] = []
    for net_type in tr["types"]:
        for k in range(int(tr["networks"])):
            spec = {"network": f"{net_type}/{k}", "net_type": net_type, "seed": k, **tr["config"]}
            trainings.append(
                st.add(
                    store.Artefact(
                        "train",
                        spec,
                        {"dataset": ds},
                        code["train"],
                        {"weights": "weights.pt", "summary": "training.json"},
                        seeds={
                            "seed": k,
                            "derivation": "initial weights, batches, dropout: "
                            "swarmcore.rng stream (seed, 30)",
                        },
                        root=root,
                    )
                )
            )
    t3 = config["table3"]
    eps = {"maps": int(t3["maps"]), "runs_per_map": int(t3["runs_per_map"]), "first_map": 0}
    evals = [cell("mlp", world_of(), weights=a, eps=eps) for a in trainings]
    summaries = [store.Output(a, "summary") for a in trainings]
    p.tables["table3"] = st.add(
        store.Artefact(
            "network_table",
            {"table": "table3"},
            {"trainings": summaries, "cells": evals, "paper": paper("table3.csv")},
            code["network_table"],
            {"table": "table.csv", "networks": "networks.csv"},
            root=root,
        )
    )
    chosen = [i for i, a in enumerate(trainings) if a.params["net_type"] == config["select"]]
    if not chosen:
        raise ConfigError(f"select: {config['select']!r} is not one of train.types {tr['types']}")
    rns = st.add(
        store.Artefact(
            "select",
            {"network": config["select"]},
            {
                "weights": [trainings[i] for i in chosen],
                "trainings": [summaries[i] for i in chosen],
                "cells": [evals[i] for i in chosen],
            },
            code["select"],
            {"weights": "weights.pt", "summary": "selection.json"},
            root=root,
        )
    )
    ev = config["evolve"]
    runs: list[store.Artefact] = []
    for opt in ev["optimisers"]:
        spec = {
            "optimiser": opt,
            "budget": 1 + int(ev["generations"]) * (int(ev["sparks"]) + 1),
            "amplitude": float(ev["amplitude"]),
            "sparks": int(ev["sparks"]),
            "sigma": float(ev["sigma"]),
            "seed": int(ev["seed"]),
            "world": world_of(),
            "fitness": dict(ev["fitness"]),
            "remeasure": {**ev["remeasure"], "seed": int(config["seed"])},
        }
        runs.append(
            st.add(
                store.Artefact(
                    "evolve",
                    spec,
                    {"weights": rns},
                    code[code_stage("evolve")],
                    {"weights": "weights.pt", "history": "history.csv", "summary": "summary.json"},
                    seeds={
                        "seed": spec["seed"],
                        "fitness_seed": ev["fitness"]["seed"],
                        "remeasure_seed": int(config["seed"]),
                    },
                    root=root,
                )
            )
        )
    fig5 = st.add(
        store.Artefact(
            "evolution_figure",
            {
                "figure": "fig5",
                "optimisers": list(ev["optimisers"]),
                "title": "Fig. 5: the evolution of the last layer (50 robots, 10 targets)",
            },
            {"histories": [store.Output(r, "history") for r in runs]},
            code["evolution_figure"],
            {"png": "figure.png", "pdf": "figure.pdf", "table": "curve.csv"},
            root=root,
        )
    )
    p.figures["fig5"] = fig5
    p.tables["fig5"] = fig5
    return {"rns": rns, "rnse": runs[0]}


def _plan_report(
    config: Mapping[str, Any],
    st: store.Store,
    p: Plan,
    code: Mapping[str, str],
    root: str,
    repo: Path,
) -> store.Artefact:
    """The report (DESIGN.md §5.6): every published table and figure of `all`, and the claims."""
    skip_tables = {n for t in BEYOND_TARGETS for n in TARGETS[t][0]}
    skip_figures = {n for t in BEYOND_TARGETS for n in TARGETS[t][1]}

    def paper(d: Mapping[str, store.Artefact], skip: set[str]) -> dict[str, store.Artefact]:
        return {n: a for n, a in sorted(d.items()) if n not in skip}

    p_tables, p_figures = paper(p.tables, skip_tables), paper(p.figures, skip_figures)
    tables = {n: store.Output(a, "table") for n, a in p_tables.items()}
    figures = {n: store.Output(a, "png") for n, a in p_figures.items()}
    markdown = {n: store.Output(a, "markdown") for n, a in paper(p.markdown, skip_tables).items()}
    prov = {n: store.Output(a, "provenance") for n, a in {**p_tables, **p_figures}.items()}
    extra = {
        f"{a.rule}: {a.params.get('optimiser', a.params.get('network', ''))}": store.Output(
            a, "summary"
        )
        for a in st
        if a.rule in ("select", "evolve")
    }
    inputs: dict[str, Any] = {}
    params: dict[str, Any] = {"names": {}}
    for group, d in (("tables", tables), ("figures", figures), ("markdown", markdown),
                     ("provenance", prov), ("extra", extra)):  # fmt: skip
        names = sorted(d)
        params["names"][group] = names
        inputs[group] = [d[n] for n in names]
    inputs["notebook"] = store.Source.of("workflow/notebooks/report.ipynb", base=repo)
    inputs["readme"] = store.Source.of("README.md", base=repo)
    params["config"] = {k: config[k] for k in ("maps", "runs_per_map", "strategies", "seed")}
    return st.add(
        store.Artefact(
            "report_notebook",
            params,
            inputs,
            code["report_notebook"],
            {"html": "index.html", "notebook": "report.ipynb"},
            root=root,
        )
    )


def plan(
    config: Mapping[str, Any], repo: str | os.PathLike = ".", root: str = "results/store"
) -> Plan:
    """The artefacts, published names and targets of a (schema-valid) config.

    ``repo`` is the checkout whose ``src/`` code is fingerprinted and whose
    ``workflow/scripts`` and ``config/paper_values`` are read; paths in the result are
    relative to it (Snakemake's working directory).
    """
    repo = Path(repo)
    code = StageCode(repo)
    paper_dir = Path("config/paper_values")

    def paper(name: str) -> store.Source:
        return store.Source.of(paper_dir / name, base=repo)

    strategies = check_strategies(config)
    st = store.Store()
    p = Plan(store=st)
    defaults = config["defaults"]
    seed = int(config["seed"])
    episodes = {
        "maps": int(config["maps"]),
        "runs_per_map": int(config["runs_per_map"]),
        "first_map": 0,
    }

    def cell(
        strategy: str,
        world: dict[str, Any],
        *,
        weights: store.Artefact | None = None,
        eps: Mapping[str, int] | None = None,
    ) -> store.Artefact:
        eps = dict(episodes if eps is None else eps)
        params = {
            "strategy": strategy,
            "strategy_params": strategies.get(strategy, {}),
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
        if strategy in LEARNED and weights is None:
            weights = learned[strategy]
        inputs: dict[str, Any] = {} if weights is None else {"weights": weights}
        return st.add(
            store.Artefact(
                "cell",
                params,
                inputs,
                code[code_stage("cell", params)],
                {"episodes": "episodes.csv"},
                seeds=seeds,
                root=root,
            )
        )

    def world_of(**over: int) -> dict[str, Any]:
        world = {
            "robots": int(defaults["robots"]),
            "targets": int(defaults["targets"]),
            "collect": int(defaults["collect"]),
            "obstacles": 0,
            "max_iters": int(config["max_iters"]),
            "grid_spacing": float(config["grid_spacing"]),
        }
        world.update(over)
        return world

    learned = _plan_learning(config, st, p, code, root, cell, world_of, paper)

    tables: dict[str, store.Artefact] = {}
    for sw in SWEEPS.values():
        values = [sw.value_type(v) for v in config["sweeps"][sw.config_list]]
        cells = []
        for s in _order(list(strategies)):
            for v in values:
                world = world_of(obstacles=int(config["obstacles"]) if sw.obstacles else 0)
                if sw.world_key in world or v != setting_value(world, sw.world_key):
                    world[sw.world_key] = v
                cells.append(cell(s, world))
        params = {
            "sweep": sw.name,
            "setting": sw.setting,
            "world_key": sw.world_key,
            "cells": [c.params for c in cells],
        }
        inputs = {"cells": cells}
        if sw.paper:
            inputs["paper"] = paper(sw.paper)
        tables[sw.name] = st.add(
            store.Artefact(
                "sweep_table",
                params,
                inputs,
                code["sweep_table"],
                {"table": "table.csv"},
                root=root,
            )
        )

    if any(t in strategies for t in TESTED):
        for sw in (sw for sw in SWEEPS.values() if not sw.beyond):
            table = tables[sw.name]
            p.tables[f"wilcoxon_{sw.name}"] = st.add(
                store.Artefact(
                    "wilcoxon",
                    {k: table.params[k] for k in ("sweep", "setting", "world_key", "cells")},
                    {"cells": table.inputs["cells"]},
                    code["wilcoxon"],
                    {"table": "wilcoxon.csv"},
                    root=root,
                )
            )

    slopes = {}
    for name, (sweep, _title) in SLOPE_FIGURES.items():
        slopes[sweep] = st.add(
            store.Artefact(
                "slopes",
                {"sweep": sweep, "figure": name},
                {"table": tables[sweep], "paper": paper(f"{name}.csv")},
                code["slopes"],
                {"table": "slopes.csv"},
                root=root,
            )
        )

    for name, (sweep, kind) in TABLES.items():
        p.tables[name] = tables[sweep] if kind == "sweep" else slopes[sweep]

    for name, sweep in EFFECT_TABLES.items():
        sw = SWEEPS[sweep]
        paired = []
        for c in tables[sweep].inputs["cells"]:
            if c.params["world"]["obstacles"]:
                twin = cell(c.params["strategy"], without_obstacles(c.params["world"]))
                paired += [c, twin]
        paired = list({c.key: c for c in paired}.values())
        p.tables[name] = st.add(
            store.Artefact(
                "obstacle_effect",
                {"setting": sw.setting, "world_key": sw.world_key,
                 "cells": [c.params for c in paired]},
                {"cells": paired},
                code["obstacle_effect"],
                {"table": "effect.csv"},
                root=root,
            )
        )  # fmt: skip

    for name, (sweep, metric, title) in SWEEP_FIGURES.items():
        sw = SWEEPS[sweep]
        params = {
            "metric": metric,
            "title": title,
            "xlabel": sw.xlabel,
            "figure": name,
            "reference_label": None,
            "bound": name in BOUND_FIGURES,
        }
        inputs: dict[str, Any] = {"table": tables[sweep]}
        if sw.obstacles:  # no published numbers for Fig. 9: show the paper's obstacle-free ones
            params["reference_label"] = "paper, Table 4 (no obstacles)"
            inputs["reference"] = paper("table4.csv")
        p.figures[name] = st.add(
            store.Artefact(
                "sweep_figure",
                params,
                inputs,
                code["sweep_figure"],
                {"png": "figure.png", "pdf": "figure.pdf"},
                root=root,
            )
        )
    for name, (effect, title, xscale) in EFFECT_FIGURES.items():
        sw = SWEEPS[EFFECT_TABLES[effect]]
        if sw.world_key == "obstacles":
            mark, mark_label = int(config["obstacles"]), "Fig. 9"
        else:
            mark, mark_label = setting_value({}, sw.world_key), "our default"
        params = {"title": title, "xlabel": sw.xlabel, "xscale": xscale, "figure": name,
                  "mark": mark, "mark_label": mark_label}  # fmt: skip
        p.figures[name] = st.add(
            store.Artefact(
                "effect_figure",
                params,
                {"table": p.tables[effect]},
                code["effect_figure"],
                {"png": "figure.png", "pdf": "figure.pdf"},
                root=root,
            )
        )
    for name, (sweep, title) in SLOPE_FIGURES.items():
        params = {"title": title, "xlabel": "strategy", "figure": name}
        p.figures[name] = st.add(
            store.Artefact(
                "slope_figure",
                params,
                {"slopes": slopes[sweep]},
                code["slope_figure"],
                {"png": "figure.png", "pdf": "figure.pdf"},
                root=root,
            )
        )
    for name, with_obstacles in WORLD_FIGURES.items():
        params = {
            "robots": int(defaults["robots"]),
            "targets": int(defaults["targets"]),
            "obstacles": int(config["obstacles"]) if with_obstacles else 0,
            "seed": seed,
            "map_index": 0,
            "figure": name,
        }
        p.figures[name] = st.add(
            store.Artefact(
                "world_figure",
                params,
                {},
                code["world_figure"],
                {"png": "figure.png", "pdf": "figure.pdf"},
                seeds={"seed": seed, "map_index": 0},
                root=root,
            )
        )

    wilcoxon = {
        "table4": "population",
        "fig9": "obstacles",
        "table5": "targets",
        "table6": "collect",
    }
    titles = {
        "table3": "Table 3: the four network types",
        "table4": "Table 4: population 25-200 (10 targets)",
        "table5": "Table 5: number of targets (50 robots)",
        "table6": "Table 6: collection times (50 robots, 10 targets)",
        "fig9_effect": f"Beyond the paper: what {int(config['obstacles'])} obstacles change "
        "(Fig. 9 against Table 4)",
        "obstacle_count_effect": "Beyond the paper: what the number of obstacles changes "
        "(50 robots, 10 targets)",
        "obstacle_push_effect": f"Beyond the paper: what {int(config['obstacles'])} obstacles "
        "change with other sizes of the avoidance push (50 robots, 10 targets)",
        "obstacle_lookahead_effect": f"Beyond the paper: what {int(config['obstacles'])} "
        "obstacles change when the avoidance rule looks further ahead (50 robots, 10 targets)",
    }
    for name, title in titles.items():
        inputs = {"table": p.tables[name]}
        w = f"wilcoxon_{wilcoxon.get(name)}"
        if w in p.tables:
            inputs["wilcoxon"] = p.tables[w]
        kind = "networks" if name == "table3" else "effect" if name in EFFECT_TABLES else "sweep"
        spec = {"kind": kind, "title": title, "table": name}
        if kind == "effect":
            spec["pooled"] = SWEEPS[EFFECT_TABLES[name]].world_key == "robots"
        p.markdown[name] = st.add(
            store.Artefact(
                "markdown",
                spec,
                inputs,
                code["markdown"],
                {"markdown": "table.md"},
                root=root,
            )
        )
    p.report = _plan_report(config, st, p, code, root, repo)
    for target, (tabs, figs) in TARGETS.items():
        if f"wilcoxon_{wilcoxon.get(target)}" in p.tables:  # with RNS or RNSE among the strategies
            tabs = [*tabs, f"wilcoxon_{wilcoxon[target]}"]
        files = [f"results/tables/{t}.csv" for t in tabs]
        files += [f"results/tables/{t}.md" for t in tabs if t in p.markdown]
        files += [f"results/figures/{f}.{ext}" for f in figs for ext in ("png", "pdf")]
        if target == "report":
            files = ["results/report/index.html"]
        p.targets[target] = files
        if target in PENDING:
            p.pending[target] = PENDING[target]
    return p


def published_source(p: Plan, kind: str, name: str) -> store.Artefact:
    """The stored artefact behind ``results/tables/<name>.csv`` or ``results/figures/<name>.*``."""
    table = {"table": p.tables, "figure": p.figures, "markdown": p.markdown}[kind]
    if name not in table:
        raise KeyError(f"there is no published {kind} {name!r} (known: {', '.join(sorted(table))})")
    return table[name]
