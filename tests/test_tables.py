"""The tables assembled from the cells: ours beside the paper's, effects, slopes, tests."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import REPO

from swarmcore import markdown, stats, tables
from swarmcore.world import World


def test_assemble_table_puts_ours_beside_the_papers(tmp_path):
    cells, specs = [], []
    for robots, its in ((25, [180, 200]), (50, [150, 146])):
        f = tmp_path / f"{robots}.csv"
        pd.DataFrame(
            {"map": [0, 0], "run": [0, 1], "iterations": its, "censored": [False, False]}
        ).to_csv(f, index=False)
        cells.append(f)
        specs.append(
            {
                "strategy": "pfsms",
                "world": {"robots": robots, "targets": 10, "collect": 10, "obstacles": 0},
            }
        )
    spec = {"setting": "population", "world_key": "robots", "cells": specs}
    df = tables.assemble_table(
        spec, cells, REPO / "config/paper_values/table4.csv", tmp_path / "t.csv"
    )
    row = df[df["value"] == 50].iloc[0]
    assert row["mI"] == 148.0 and row["paper_mI"] == 148.4 and row["diff_mI"] == pytest.approx(-0.4)
    assert row["episodes"] == 2 and row["censored"] == 0
    assert (tmp_path / "t.csv").read_text() == df.to_csv(index=False)


def _episodes(path: Path, maps: list[int], runs: list[int], its: list[int]) -> Path:
    frame = {"map": maps, "run": runs, "iterations": its, "censored": False}
    pd.DataFrame(frame).to_csv(path, index=False)
    return path


def _world(robots: int, obstacles: int) -> dict:
    return {"robots": robots, "targets": 10, "collect": 10, "obstacles": obstacles}


def test_assemble_table_gives_each_mI_its_interval_over_maps(tmp_path):
    # 3 maps x 2 runs: map means 105, 125, 145 -> mI 125, se 20 / sqrt 3, t_{0.975, 2} 4.3027
    cells = [
        _episodes(
            tmp_path / "a.csv", [0, 0, 1, 1, 2, 2], [0, 1] * 3, [100, 110, 120, 130, 140, 150]
        ),
        _episodes(tmp_path / "b.csv", [0, 0], [0, 1], [90, 95]),  # one map: no interval
    ]
    specs = [{"strategy": "pfsms", "world": _world(robots, 0)} for robots in (50, 100)]
    specs[1]["world"]["grid_spacing"] = 2.0
    spec = {"setting": "population", "world_key": "robots", "cells": specs}
    df = tables.assemble_table(spec, cells, None, tmp_path / "t.csv").set_index("value")
    se = 20.0 / math.sqrt(3.0)
    assert df.loc[50, "maps"] == 3 and df.loc[50, "se_mI"] == pytest.approx(se, abs=5e-4)
    assert df.loc[50, "mI_low"] == pytest.approx(125.0 - 4.302653 * se, abs=1e-3)
    assert df.loc[50, "mI_high"] == pytest.approx(125.0 + 4.302653 * se, abs=1e-3)
    assert df.loc[100, "maps"] == 1 and np.isnan(df.loc[100, ["se_mI", "mI_low", "mI_high"]]).all()
    # the start grid's spacing travels with the row: the lower bound needs it
    assert df.loc[50, "grid_spacing"] == World().grid_spacing and df.loc[100, "grid_spacing"] == 2.0


def test_slope_table_gives_the_papers_slope_its_interval(tmp_path):
    rows = [("pfsms", "targets", v, m, se, 40) for v, m, se in ((1, 100.0, 3.0), (5, 120.0, 3.5),
                                                                (10, 145.0, 4.0))]  # fmt: skip
    pd.DataFrame(rows, columns=["strategy", "setting", "value", "mI", "se_mI", "maps"]).to_csv(
        tmp_path / "t.csv", index=False
    )
    out = tables.slope_table(tmp_path / "t.csv", None, tmp_path / "s.csv").iloc[0]
    ref = stats.slope_between([1, 10], [100.0, 145.0], [3.0, 4.0], [39, 39])
    assert out["slope"] == 5.0 and out["slope_se"] == pytest.approx(ref.stderr, abs=5e-4)
    assert out["slope_low"] == pytest.approx(ref.ci_low, abs=5e-4)
    assert out["slope_high"] == pytest.approx(ref.ci_high, abs=5e-4)


def test_obstacle_effect_pairs_each_episode_with_its_twin_without_obstacles(tmp_path):
    maps, runs = [0, 0, 1, 1], [0, 1, 0, 1]
    free50 = _episodes(tmp_path / "f50.csv", maps, runs, [100, 110, 120, 130])
    # the same episodes in another row order: 101, 110, 123, 130 -> d = [1, 0, 3, 0]
    obst50 = _episodes(tmp_path / "o50.csv", [1, 0, 1, 0], [1, 1, 0, 0], [130, 110, 123, 101])
    free25 = _episodes(tmp_path / "f25.csv", maps, runs, [200, 200, 200, 200])
    obst25 = _episodes(tmp_path / "o25.csv", maps, runs, [200, 200, 200, 200])
    specs = [
        {"strategy": "pfsms", "seed": 0, "world": _world(50, 100)},
        {"strategy": "pfsms", "seed": 0, "world": _world(25, 100)},
        {"strategy": "pfsms", "seed": 0, "world": _world(25, 0)},
        {"strategy": "pfsms", "seed": 0, "world": _world(50, 0)},
    ]
    spec = {"setting": "population", "world_key": "robots", "cells": specs}
    out = tmp_path / "effect.csv"
    df = tables.obstacle_effect_table(spec, [obst50, obst25, free25, free50], out)
    assert list(df["value"]) == [25, 50] and (df["obstacles"] == 100).all()
    r = df[df["value"] == 50].iloc[0]
    # clustered by map: maps 0 and 1 changed by [1, 0] and [3, 0]
    ref = stats.paired_difference([100, 110, 120, 130], [101, 110, 123, 130], groups=maps)
    assert ref.groups == 2 and r["maps"] == 2
    assert r["mI_free"] == 115.0 and r["mI"] == 116.0 and r["diff"] == 1.0
    assert r["diff_low"] == pytest.approx(ref.ci_low) and r["p"] == pytest.approx(ref.pvalue)
    assert r["rel"] == pytest.approx(100 / 115) and r["changed"] == 0.5
    assert r["rel_high"] == pytest.approx(100 * ref.ci_high / 115)
    unchanged = df[df["value"] == 25].iloc[0]
    assert unchanged["diff"] == 0.0 and unchanged["changed"] == 0.0 and np.isnan(unchanged["p"])
    assert pd.read_csv(out)["diff_se"].tolist() == pytest.approx(df["diff_se"].tolist())
    pooled = tables.pooled_effect(df).iloc[0]
    assert pooled["settings"] == 2 and pooled["above"] == 1
    assert pooled["rel"] == pytest.approx(50 / 115)
    half = 1.959964 * math.hypot(0.0, 100 * ref.stderr / 115) / 2
    assert pooled["rel_low"] == pytest.approx(50 / 115 - half)
    md = markdown.markdown_table({"kind": "effect", "title": "T"}, out, tmp_path / "e.md")
    assert "| 50 | +0.87% [" in md and "| mean | +0.43% [" in md and "1 of 2" in md


def test_obstacle_effect_of_other_pushes_pairs_with_the_one_cell_without(tmp_path):
    maps, runs = [0, 0, 1, 1], [0, 1, 0, 1]
    free = _episodes(tmp_path / "free.csv", maps, runs, [100, 110, 120, 130])
    small = _episodes(tmp_path / "small.csv", maps, runs, [100, 110, 120, 130])
    large = _episodes(tmp_path / "large.csv", maps, runs, [102, 110, 124, 130])
    base = {"strategy": "pfsms", "seed": 0}
    specs = [
        {**base, "world": _world(50, 100)},  # the default push, left out of the world
        {**base, "world": {**_world(50, 100), "obstacle_push": 10.0}},
        {**base, "world": _world(50, 0)},
    ]
    spec = {"setting": "push", "world_key": "obstacle_push", "cells": specs}
    df = tables.obstacle_effect_table(spec, [small, large, free], tmp_path / "e.csv")
    assert list(df["value"]) == [World().obstacle_push, 10.0]
    assert list(df["diff"]) == [0.0, 1.5] and list(df["mI_free"]) == [115.0, 115.0]
    md = markdown.markdown_table(
        {"kind": "effect", "title": "T", "pooled": False}, tmp_path / "e.csv", tmp_path / "e.md"
    )
    assert "| 1.5 | +0.00% [" in md and "| 10 | +1.30% [" in md and "mean" not in md


def test_obstacle_effect_refuses_cells_it_cannot_pair(tmp_path):
    a = _episodes(tmp_path / "a.csv", [0, 0], [0, 1], [100, 110])
    b = _episodes(tmp_path / "b.csv", [0, 1], [0, 0], [100, 110])
    obst = {"strategy": "pfsms", "seed": 0, "world": _world(50, 100)}
    other = {"strategy": "pfsms", "seed": 1, "world": _world(50, 0)}  # another seed: no twin
    spec = {"setting": "population", "world_key": "robots", "cells": [obst, other]}
    with pytest.raises(ValueError, match="no cell of the same strategy"):
        tables.obstacle_effect_table(spec, [a, a], tmp_path / "e.csv")
    twin = {**other, "seed": 0}
    spec["cells"] = [obst, twin]
    with pytest.raises(ValueError, match="same .map, run. episodes"):
        tables.obstacle_effect_table(spec, [a, b], tmp_path / "e.csv")
    spec["cells"] = [twin, twin]
    with pytest.raises(ValueError, match="no cell with obstacles"):
        tables.obstacle_effect_table(spec, [a, a], tmp_path / "e.csv")
    assert not (tmp_path / "e.csv").exists()


def test_slopes_reproduce_the_papers_figures_12_and_15(tmp_path):
    """The paper's slopes are (last - first) / (range) of Tables 5 and 6: feed them in as ours."""
    for table, fig in (("table5.csv", "fig12.csv"), ("table6.csv", "fig15.csv")):
        paper = pd.read_csv(REPO / "config/paper_values" / table)
        paper.to_csv(tmp_path / "ours.csv", index=False)
        out = tables.slope_table(
            tmp_path / "ours.csv", REPO / "config/paper_values" / fig, tmp_path / "s.csv"
        )
        assert len(out) == 7
        assert (out["slope"] - out["paper_slope"]).abs().max() <= 0.006
        # the least-squares slope sits inside its own 95% interval, which is not degenerate
        assert (out["lstsq_ci_low"] < out["slope_lstsq"]).all()
        assert (out["slope_lstsq"] < out["lstsq_ci_high"]).all()
        # the paper's tables have no standard errors: the end-point slope has no interval
        assert out[["slope_se", "slope_low", "slope_high"]].isna().all().all()


def test_wilcoxon_tests_rns_and_rnse_against_every_other_strategy_once(tmp_path):
    g = np.random.default_rng(3)
    means = {"pfsms": 150, "rns": 160, "rnse": 155, "tfs": 210}
    cells, specs = [], []
    for s, m in means.items():
        for targets in (1, 10):
            its = np.rint(g.normal(m * targets / 10 + 50, 20, size=40)).astype(int)
            path = tmp_path / f"{s}-{targets}.csv"
            pd.DataFrame({"map": 0, "run": range(40), "iterations": its, "censored": False}).to_csv(
                path, index=False
            )
            cells.append(path)
            specs.append({"strategy": s, "world": {"targets": targets}})
    spec = {"setting": "targets", "world_key": "targets", "cells": specs}
    df = tables.wilcoxon_table(spec, cells, tmp_path / "w.csv")
    pairs = set(zip(df["strategy"], df["other"], strict=True))
    assert pairs == {("rns", "pfsms"), ("rns", "tfs"), ("rns", "rnse"),
                     ("rnse", "pfsms"), ("rnse", "tfs")}  # fmt: skip
    assert len(df) == 2 * len(pairs)
    row = df[(df.value == 10) & (df.strategy == "rns") & (df.other == "tfs")].iloc[0]
    a = pd.read_csv(tmp_path / "rns-10.csv")["iterations"]
    b = pd.read_csv(tmp_path / "tfs-10.csv")["iterations"]
    ref = stats.ranksum(a, b)
    assert row["p"] == pytest.approx(ref.pvalue) and row["U"] == ref.statistic
    assert row["significant"] and row["mI"] == pytest.approx(a.mean())
    assert np.allclose(df["p_holm"], stats.holm(df["p"].to_numpy()))
    assert (df["p_holm"] >= df["p"]).all()
