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
from dataclasses import dataclass, field, fields  # noqa: F401 - moves in phase 2
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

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


def simulated_as(strategy: str) -> str:
    """The registry strategy a config strategy runs as: the learned ones are ``mlp``."""
    return "mlp" if strategy in LEARNED else strategy
