"""The artefact store: keys, code fingerprints, provenance, and the plan a config gives."""

from __future__ import annotations

import copy
import json
import shutil
import textwrap
from pathlib import Path

import pandas as pd
import pytest
import yaml

from swarmcore import experiments, store

REPO = Path(__file__).resolve().parents[1]


def load_config(*names: str) -> dict:
    """config.yaml updated by the given configs, as Snakemake merges --configfile."""

    def merge(base: dict, new: dict) -> dict:
        for k, v in new.items():
            base[k] = (
                merge(base.get(k, {}), v)
                if isinstance(v, dict) and isinstance(base.get(k), dict)
                else v
            )
        return base

    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for n in names:
        cfg = merge(cfg, yaml.safe_load((REPO / "config" / n).read_text()) or {})
    return cfg


# -- keys -------------------------------------------------------------------------------------


def test_canonical_json_ignores_key_order_and_rejects_nan():
    assert store.canonical_json({"b": 1, "a": [1, 2]}) == store.canonical_json(
        {"a": [1, 2], "b": 1}
    )
    with pytest.raises(ValueError):
        store.canonical_json({"x": float("nan")})


def test_key_changes_with_every_ingredient_and_only_with_them():
    base = dict(rule="r", params={"a": 1}, inputs={"x": "k1"}, code="c")
    k = store.artefact_key(**base)
    assert k == store.artefact_key(**base)
    assert len(k) == 64
    for change in ({"rule": "s"}, {"params": {"a": 2}}, {"inputs": {"x": "k2"}}, {"code": "d"}):
        assert store.artefact_key(**{**base, **change}) != k


def test_keys_chain_down_the_dag_and_sources_count_by_content(tmp_path):
    src = tmp_path / "paper.csv"
    src.write_text("a,b\n1,2\n")
    up = store.Artefact("cell", {"n": 1}, {}, "code", {"episodes": "episodes.csv"})
    down = store.Artefact(
        "table", {}, {"cells": [up], "paper": store.Source.of(src)}, "code", {"table": "t.csv"}
    )
    up2 = store.Artefact("cell", {"n": 2}, {}, "code", {"episodes": "episodes.csv"})
    down2 = store.Artefact(
        "table", {}, {"cells": [up2], "paper": store.Source.of(src)}, "code", {"table": "t.csv"}
    )
    assert up.key != up2.key and down.key != down2.key
    # the same content under another name gives the same key; other content another key
    other = tmp_path / "copy.csv"
    shutil.copy(src, other)
    same = store.Artefact(
        "table", {}, {"cells": [up], "paper": store.Source.of(other)}, "code", {"table": "t.csv"}
    )
    assert same.key == down.key
    other.write_text("a,b\n1,3\n")
    changed = store.Artefact(
        "table", {}, {"cells": [up], "paper": store.Source.of(other)}, "code", {"table": "t.csv"}
    )
    assert changed.key != down.key
    assert down.path() == f"results/store/table/{down.key}/t.csv"
    assert down.input_paths() == {"cells": [up.path()], "paper": str(src)}
    assert down.output_paths()["provenance"].endswith(f"{down.key}/provenance.json")


def test_store_lookup_names_the_missing_artefact():
    st = store.Store()
    a = st.add(store.Artefact("cell", {"n": 1}, {}, "code", {"episodes": "e.csv"}))
    assert st.get("cell", a.key) is a
    with pytest.raises(store.UnknownArtefactError, match="no cell artefact with key"):
        st.get("cell", "0" * 16)


# -- code fingerprints ------------------------------------------------------------------------


def make_pkg(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        p = root / "swarmcore" / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return root


PKG = {
    "__init__.py": "",
    "engine.py": '''
        """The engine."""
        import numpy as np

        FACTOR = 2

        def simulate(n):
            """Docstring."""
            return np.arange(n) * FACTOR

        def unrelated():
            return 1
    ''',
    "plots.py": """
        def plot(x):
            return x
    """,
    "experiments.py": """
        from .engine import simulate
        from . import plots

        def run_cell(n):
            return helper(simulate(n))

        def helper(x):
            return x

        def assemble_table(rows):
            return sorted(rows)

        def figure(x):
            return plots.plot(x)
    """,
}


PKG = {name: textwrap.dedent(text) for name, text in PKG.items()}


def fingerprints(root: Path) -> dict[str, str]:
    fp = store.CodeFingerprinter(root)
    return {
        e: fp.fingerprint([e])
        for e in (
            "swarmcore.experiments:run_cell",
            "swarmcore.experiments:assemble_table",
            "swarmcore.experiments:figure",
        )
    }


def test_fingerprint_ignores_docstrings_comments_and_formatting(tmp_path):
    before = fingerprints(make_pkg(tmp_path / "a", PKG))
    edited = dict(PKG)
    edited["engine.py"] = PKG["engine.py"].replace(
        '"""Docstring."""', '"""Another text."""  # note'
    )
    edited["engine.py"] = edited["engine.py"].replace(
        "np.arange(n) * FACTOR", "np.arange( n )*FACTOR"
    )
    assert fingerprints(make_pkg(tmp_path / "b", edited)) == before


def test_fingerprint_follows_what_a_function_uses(tmp_path):
    before = fingerprints(make_pkg(tmp_path / "a", PKG))
    # a change in the imported simulator changes run_cell only
    sim = dict(PKG, **{"engine.py": PKG["engine.py"].replace("FACTOR = 2", "FACTOR = 3")})
    after = fingerprints(make_pkg(tmp_path / "b", sim))
    assert after["swarmcore.experiments:run_cell"] != before["swarmcore.experiments:run_cell"]
    assert (
        after["swarmcore.experiments:assemble_table"]
        == before["swarmcore.experiments:assemble_table"]
    )
    assert after["swarmcore.experiments:figure"] == before["swarmcore.experiments:figure"]
    # a function nobody selected changes nothing
    unused = dict(PKG, **{"engine.py": PKG["engine.py"].replace("return 1", "return 2")})
    assert fingerprints(make_pkg(tmp_path / "c", unused)) == before
    # a helper in the same module counts for the function that calls it
    helper = dict(
        PKG,
        **{
            "experiments.py": PKG["experiments.py"].replace(
                "def helper(x):\n    return x", "def helper(x):\n    return -x"
            )
        },
    )
    after = fingerprints(make_pkg(tmp_path / "d", helper))
    assert after["swarmcore.experiments:run_cell"] != before["swarmcore.experiments:run_cell"]
    assert (
        after["swarmcore.experiments:assemble_table"]
        == before["swarmcore.experiments:assemble_table"]
    )
    # a module imported whole counts whole
    plots = dict(PKG, **{"plots.py": PKG["plots.py"].replace("return x", "return 2 * x")})
    after = fingerprints(make_pkg(tmp_path / "e", plots))
    assert after["swarmcore.experiments:figure"] != before["swarmcore.experiments:figure"]
    assert after["swarmcore.experiments:run_cell"] == before["swarmcore.experiments:run_cell"]


def test_fingerprint_lists_third_party_versions_and_extra_files(tmp_path):
    root = make_pkg(tmp_path, PKG)
    fp = store.CodeFingerprinter(root)
    doc = fp.describe(["swarmcore.experiments:run_cell"])
    assert "numpy" in doc["packages"] and doc["python"].count(".") == 1
    script = tmp_path / "adapter.py"
    script.write_text("x = 1\n")
    a = fp.fingerprint(["swarmcore.experiments:run_cell"], [script])
    script.write_text('"""doc"""\nx = 1  # comment\n')
    assert fp.fingerprint(["swarmcore.experiments:run_cell"], [script]) == a
    script.write_text("x = 2\n")
    assert fp.fingerprint(["swarmcore.experiments:run_cell"], [script]) != a


def test_real_stages_fingerprint_the_code_they_run():
    fp = store.CodeFingerprinter(REPO / "src")
    cell = fp.describe(["swarmcore.experiments:run_cell"])["modules"]
    assert any(m.startswith("swarmcore.engine") for m in cell)
    assert any(m.startswith("swarmcore.strategies.pfsms") for m in cell)
    table = fp.describe(["swarmcore.experiments:assemble_table"])["modules"]
    assert not any(m.startswith(("swarmcore.engine", "swarmcore.plots")) for m in table)
    plot = fp.describe(["swarmcore.plots:sweep_figure"])["modules"]
    assert not any(m.startswith("swarmcore.engine") for m in plot)


# -- provenance -------------------------------------------------------------------------------


def test_provenance_record_has_every_field_and_tolerates_no_git(tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_text("x\n1\n")
    out = tmp_path / "out.csv"
    out.write_text("y\n2\n")
    path = store.write_provenance(
        tmp_path / "provenance.json",
        rule="cell",
        key="k" * 64,
        params={"b": 1, "a": 2},
        seeds={"seed": 0},
        code="c",
        inputs=[inp],
        outputs=[out],
        started=store.now(),
        wall_seconds=1.23456,
        threads=2,
        cwd=tmp_path,
    )
    rec = json.loads(path.read_text())
    for field in (
        "rule",
        "key",
        "params",
        "seeds",
        "code",
        "git",
        "packages",
        "inputs",
        "outputs",
        "wall_seconds",
        "host",
        "started_utc",
        "python",
        "threads",
    ):
        assert field in rec, field
    assert rec["git"] == {"commit": None, "dirty": None}
    assert rec["inputs"] == {str(inp): store.sha256_file(inp)}
    assert rec["code"]["swarmcore_fingerprint"] and rec["code"]["stage_fingerprint"] == "c"
    assert rec["packages"]["numpy"] and rec["wall_seconds"] == 1.235


# -- the plan ---------------------------------------------------------------------------------


def test_plan_of_the_smoke_config_shares_cells_between_sweeps():
    p = experiments.plan(load_config("smoke.yaml"), repo=REPO)
    # population 2 + obstacles 2 + targets 2 + collect 2, the (50, 10, 10) world thrice
    assert len(p.store.keys("cell")) == 6
    assert set(p.tables) == {"table4", "table5", "table6", "fig9", "fig12", "fig15"}
    assert "table3" in p.pending and "table4" not in p.pending
    assert all(f.startswith("results/") for f in p.files("all"))
    with pytest.raises(experiments.PendingStageError, match="not exist yet"):
        p.files("fig5")
    again = experiments.plan(load_config("smoke.yaml"), repo=REPO)
    assert [a.key for a in again.store] == [a.key for a in p.store]


def test_default_config_runs_1000_episodes_per_cell_and_the_papers_settings():
    cfg = load_config()
    p = experiments.plan(cfg, repo=REPO)
    cells = [p.store.get("cell", k).params for k in p.store.keys("cell")]
    assert all(c["maps"] * c["runs_per_map"] == 1000 for c in cells)
    assert cfg["sweeps"]["population"] == list(range(25, 201, 25))
    assert cfg["sweeps"]["targets"] == cfg["sweeps"]["collect"] == [1, 5, 10, 15, 20, 30, 40, 50]
    # per strategy: 8 populations x 2 environments + 8 target counts + 8 collection times
    # - 2 shared cells
    assert len(cells) == len(cfg["strategies"]) * (8 * 4 - 2)
    assert {c["strategy"] for c in cells} == set(cfg["strategies"])
    assert load_config("paper.yaml") == cfg  # the paper's scale is the default for these stages


def test_plan_changes_only_what_a_key_reaches():
    cfg = load_config("smoke.yaml")
    base = experiments.plan(cfg, repo=REPO)
    pop = copy.deepcopy(cfg)
    pop["sweeps"]["population"] = [50, 75]
    changed = experiments.plan(pop, repo=REPO)
    for name in ("table4", "fig9"):
        assert changed.tables[name].key != base.tables[name].key
    for name in ("table5", "table6", "fig12", "fig15"):
        assert changed.tables[name].key == base.tables[name].key
    for name in ("fig2", "fig8", "fig10", "fig15"):
        assert changed.figures[name].key == base.figures[name].key
    workers = dict(cfg, workers=7)
    assert [a.key for a in experiments.plan(workers, repo=REPO).store] == [
        a.key for a in base.store
    ]


def test_plan_rejects_unknown_strategies_and_parameters():
    cfg = load_config("smoke.yaml")
    with pytest.raises(experiments.ConfigError, match="strategies: 'nosuch'"):
        experiments.plan(dict(cfg, strategies=["nosuch"]), repo=REPO)
    with pytest.raises(experiments.ConfigError, match="strategy_params: .*'bogus'"):
        experiments.plan(dict(cfg, strategy_params={"pfsms": {"bogus": 1}}), repo=REPO)
    with pytest.raises(experiments.ConfigError, match="not in strategies"):
        experiments.plan(dict(cfg, strategy_params={"rpso": {"w": 1.0}}), repo=REPO)


def test_learned_strategies_wait_for_their_stage():
    p = experiments.plan(dict(load_config("smoke.yaml"), strategies=["pfsms", "rns"]), repo=REPO)
    assert p.cell_pending and all("train stage" in m for m in p.cell_pending.values())


# -- tables -----------------------------------------------------------------------------------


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
    df = experiments.assemble_table(
        spec, cells, REPO / "config/paper_values/table4.csv", tmp_path / "t.csv"
    )
    row = df[df["value"] == 50].iloc[0]
    assert row["mI"] == 148.0 and row["paper_mI"] == 148.4 and row["diff_mI"] == pytest.approx(-0.4)
    assert row["episodes"] == 2 and row["censored"] == 0
    assert (tmp_path / "t.csv").read_text() == df.to_csv(index=False)


def test_slopes_reproduce_the_papers_figures_12_and_15(tmp_path):
    """The paper's slopes are (last - first) / (range) of Tables 5 and 6: feed them in as ours."""
    for table, fig in (("table5.csv", "fig12.csv"), ("table6.csv", "fig15.csv")):
        paper = pd.read_csv(REPO / "config/paper_values" / table)
        paper.to_csv(tmp_path / "ours.csv", index=False)
        out = experiments.slope_table(
            tmp_path / "ours.csv", REPO / "config/paper_values" / fig, tmp_path / "s.csv"
        )
        assert len(out) == 7
        assert (out["slope"] - out["paper_slope"]).abs().max() <= 0.006


def test_a_job_refuses_to_run_code_other_than_its_key_names(tmp_path):
    shutil.copytree(
        REPO / "src/swarmcore",
        tmp_path / "src/swarmcore",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    shutil.copytree(
        REPO / "workflow/scripts",
        tmp_path / "workflow/scripts",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    planned = experiments.stage_fingerprints(tmp_path)["sweep_table"]
    experiments.check_code("sweep_table", planned, tmp_path, "since planning")
    f = tmp_path / "src/swarmcore/experiments.py"
    f.write_text(f.read_text().replace('"censored": int(', '"censored": 0 + int(', 1))
    with pytest.raises(
        experiments.CodeChangedError, match="rule sweep_table changed since planning"
    ):
        experiments.check_code("sweep_table", planned, tmp_path, "since planning")
