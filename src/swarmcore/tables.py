"""Tables of the paper's experiments (§5) from their cells' per-episode CSVs.

* :func:`assemble_table`: a sweep's tidy table, our mI and dI beside the paper's and the
  difference (Tables 4-6).
* :func:`slope_table`: the slopes of Figs. 12 and 15 from such a table.
* :func:`wilcoxon_table`: two-sided rank-sum tests of RNS and RNSE against every strategy.
* :func:`obstacle_effect_table`, beyond the paper: what obstacles change, episode by episode
  (each cell with obstacles against the same cell without), and :func:`pooled_effect`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .io import atomic_write
from .metrics import TESTED, cell_summary, order, read_paper, setting_value, without_obstacles
from .store import canonical_json

# pandas is imported inside the table functions, as everywhere the sweep jobs might reach.
if TYPE_CHECKING:
    import pandas as pd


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
    grid_spacing, episodes, censored, mI, dI, maps, se_mI, mI_low, mI_high (mI's standard
    error and 95% interval clustered by map, :func:`_mI_interval`), paper_mI, paper_dI,
    diff_mI, diff_dI (ours minus the paper's) and rel_mI, rel_dI (the difference in % of the
    paper's value).
    """
    import pandas as pd

    if len(spec["cells"]) != len(cells):
        raise ValueError(f"{len(spec['cells'])} cell specs but {len(cells)} cell files")
    rows = []
    for cell, path in zip(spec["cells"], cells, strict=True):
        w = cell["world"]
        episodes = pd.read_csv(path)
        rows.append(
            {
                "strategy": cell["strategy"],
                "setting": spec["setting"],
                "value": setting_value(w, spec["world_key"]),
                "robots": w["robots"],
                "targets": w["targets"],
                "collect": w["collect"],
                "obstacles": w["obstacles"],
                # the start grid's size enters the travel-time bound of Figs. 6 and 10
                "grid_spacing": setting_value(w, "grid_spacing"),
                **cell_summary(episodes),
                **_mI_interval(episodes),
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
    rank = {s: i for i, s in enumerate(order(df["strategy"].unique()))}
    df = df.sort_values(
        ["strategy", "value"], key=lambda c: c.map(rank) if c.name == "strategy" else c
    )
    df = df.reset_index(drop=True)
    df = df.round(
        {
            "mI": 3,
            "dI": 3,
            "se_mI": 3,
            "mI_low": 3,
            "mI_high": 3,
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


def _mI_interval(episodes: pd.DataFrame) -> dict[str, Any]:
    """The 95% interval of a cell's mI over its maps (:func:`swarmcore.stats.mean_interval`):
    the runs of a map share its targets, so the map is the unit of sampling. NaN with fewer
    than two maps, where there is nothing to estimate the spread between maps from."""
    from .stats import mean_interval

    maps = int(episodes["map"].nunique())
    if maps < 2:
        nan = float("nan")
        return {"maps": maps, "se_mI": nan, "mI_low": nan, "mI_high": nan}
    r = mean_interval(episodes["iterations"].to_numpy(dtype=float), episodes["map"].to_numpy())
    return {"maps": maps, "se_mI": r.stderr, "mI_low": r.ci_low, "mI_high": r.ci_high}


def _between(d: pd.DataFrame) -> dict[str, float]:
    """The interval of the paper's slope from its two end cells (:func:`stats.slope_between`);
    NaN for a table without the standard errors (the paper's own tables)."""
    from .stats import slope_between

    nan = {"slope_se": float("nan"), "slope_low": float("nan"), "slope_high": float("nan")}
    if not {"se_mI", "maps"} <= set(d.columns):
        return nan
    ends = d.iloc[[0, -1]]
    if ends[["se_mI", "maps"]].isna().to_numpy().any():
        return nan
    r = slope_between(ends["value"], ends["mI"], ends["se_mI"], ends["maps"] - 1)
    return {"slope_se": r.stderr, "slope_low": r.ci_low, "slope_high": r.ci_high}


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
    (e.g. PFSMS (236.5 - 84.8) / 49 = 3.10); ``slope_se``, ``slope_low``, ``slope_high`` are
    its standard error and 95% interval from the two end cells' ``se_mI`` (NaN where the table
    has none). ``slope_lstsq`` is the least-squares slope over all settings with its 95%
    confidence interval (``lstsq_ci_low``, ``lstsq_ci_high``; NaN with fewer than three
    settings). Columns: strategy, setting, first, last, slope, slope_se, slope_low,
    slope_high, slope_lstsq, lstsq_ci_low, lstsq_ci_high, paper_slope, diff, rel (% of the
    paper's slope).
    """
    import pandas as pd

    from .stats import slope as lstsq

    df = pd.read_csv(table)
    rows = []
    for s in order(df["strategy"].unique()):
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
                **_between(d),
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
        {"slope": 3, "slope_se": 3, "slope_low": 3, "slope_high": 3, "slope_lstsq": 3,
         "lstsq_ci_low": 3, "lstsq_ci_high": 3, "paper_slope": 3, "diff": 3, "rel": 2}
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
    rank = {s: i for i, s in enumerate(order(df["strategy"].unique()))}
    df = df.sort_values(
        ["strategy", "value"], key=lambda c: c.map(rank) if c.name == "strategy" else c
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
    for s in order(effect["strategy"].unique()):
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
    strategies = order(sorted({s for s, _ in samples}))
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
