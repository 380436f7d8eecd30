"""The artefact store: keys, code fingerprints, provenance, and the plan a config gives."""

from __future__ import annotations

import copy
import json
import math
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from swarmcore import experiments, stats, store
from swarmcore.plan import Plan, plan, registry, stages
from swarmcore.world import World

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


REGISTRY_PKG = {
    "__init__.py": "",
    "strategies/__init__.py": """
        class Strategy:
            pass

        from .fast import Fast
        from .slow import Slow

        REGISTRY = {"fast": Fast, "slow": Slow}

        def make(name):
            return REGISTRY[name]()
    """,
    "strategies/fast.py": """
        from . import Strategy

        class Fast(Strategy):
            step = 2
    """,
    "strategies/slow.py": """
        from . import Strategy

        class Slow(Strategy):
            step = 1
    """,
    "experiments.py": """
        from .strategies import make

        def run_cell(name):
            return make(name).step
    """,
}
REGISTRY_PKG = {name: textwrap.dedent(text) for name, text in REGISTRY_PKG.items()}


def registry_fingerprints(root: Path) -> dict[str, str]:
    fp = store.CodeFingerprinter(root)
    shallow = ["swarmcore.strategies:REGISTRY"]
    return {
        "whole": fp.fingerprint(["swarmcore.experiments:run_cell"]),
        "fast": fp.fingerprint(
            ["swarmcore.experiments:run_cell", "swarmcore.strategies.fast:Fast"], shallow=shallow
        ),
        "slow": fp.fingerprint(
            ["swarmcore.experiments:run_cell", "swarmcore.strategies.slow:Slow"], shallow=shallow
        ),
    }


def test_a_shallow_registry_keys_each_strategy_by_its_own_code(tmp_path):
    before = registry_fingerprints(make_pkg(tmp_path / "a", REGISTRY_PKG))
    assert len(set(before.values())) == 3
    # an edit to one strategy rekeys the stages that run it, and the whole registry's
    slow = dict(REGISTRY_PKG, **{"strategies/slow.py": REGISTRY_PKG["strategies/slow.py"].replace(
        "step = 1", "step = 3")})  # fmt: skip
    after = registry_fingerprints(make_pkg(tmp_path / "b", slow))
    assert after["slow"] != before["slow"] and after["whole"] != before["whole"]
    assert after["fast"] == before["fast"]
    # the base class every strategy uses counts for each
    base = dict(REGISTRY_PKG, **{"strategies/__init__.py": REGISTRY_PKG[
        "strategies/__init__.py"].replace("    pass", "    step = 0")})  # fmt: skip
    after = registry_fingerprints(make_pkg(tmp_path / "c", base))
    assert all(after[k] != before[k] for k in before)
    # the registry's own statement is hashed: pointing a name at another class rekeys
    swap = dict(REGISTRY_PKG, **{"strategies/__init__.py": REGISTRY_PKG[
        "strategies/__init__.py"].replace('"fast": Fast', '"fast": Slow')})  # fmt: skip
    after = registry_fingerprints(make_pkg(tmp_path / "d", swap))
    assert after["fast"] != before["fast"]
    with pytest.raises(ValueError, match="not 'module:name'"):
        store.CodeFingerprinter(tmp_path / "a").describe(["swarmcore.experiments:run_cell"],
                                                         ["swarmcore.strategies"])  # fmt: skip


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


def _record(tmp_path: Path) -> dict:
    return store.provenance_record(
        rule="train", key="k", params={}, seeds={}, code="c", inputs=[], outputs=[],
        started=store.now(), wall_seconds=0.0, cwd=tmp_path,
    )  # fmt: skip


def test_provenance_names_the_cpu_and_torchs_kernel_branch_only_where_torch_ran(
    tmp_path, monkeypatch
):
    # torch's float32 bits depend on the instruction-set branch its kernels take, so a record
    # of a job that used torch says which; a job that did not import torch does not pay for it.
    import sys

    import torch

    monkeypatch.setenv("MKL_CBWR", "COMPATIBLE")
    host = _record(tmp_path)["host"]
    assert host["cpu"] == store.cpu_model()
    assert host["torch_cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert host["MKL_CBWR"] == "COMPATIBLE" and "ATEN_CPU_CAPABILITY" in host
    monkeypatch.delitem(sys.modules, "torch")
    assert "torch_cpu_capability" not in _record(tmp_path)["host"]


def test_cpu_model_reads_cpuinfo_and_falls_back_to_the_platform(tmp_path, monkeypatch):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nvendor_id\t: X\nmodel name\t: Some CPU @ 2.0GHz\n")
    assert store.cpu_model(info) == "Some CPU @ 2.0GHz"
    monkeypatch.setattr(store.platform, "processor", lambda: "x86_64")
    assert store.cpu_model(tmp_path / "missing") == "x86_64"
    info.write_text("processor\t: 0\n")  # no model line (some ARM kernels)
    assert store.cpu_model(info) == "x86_64"


# -- the plan ---------------------------------------------------------------------------------


def test_plan_of_the_smoke_config_shares_cells_between_sweeps():
    cfg = load_config("smoke.yaml")
    p = plan(cfg, repo=REPO)
    # population 2 + obstacles 2 + targets 2 + collect 2, the (50, 10, 10) world thrice, per
    # strategy; beyond the paper, the obstacle counts but 0 and 100 (the (50, 10, 10) world
    # without and with Fig. 9's obstacles) and the pushes but the default (Fig. 9's cell); plus
    # one Table-3 evaluation per network
    networks = len(cfg["train"]["types"]) * cfg["train"]["networks"]
    counts = set(cfg["sweeps"]["obstacle_count"]) - {0, cfg["obstacles"]}
    pushes = set(cfg["sweeps"]["obstacle_push"]) - {World().obstacle_push}
    looks = set(cfg["sweeps"]["obstacle_lookahead"]) - {World().obstacle_lookahead}
    assert len(pushes) == len(cfg["sweeps"]["obstacle_push"]) - 1 and len(looks) == 2
    assert (
        len(p.store.keys("cell"))
        == (6 + len(counts) + len(pushes) + len(looks)) * len(cfg["strategies"]) + networks
    )
    assert len(p.store.keys("train")) == networks
    paper_tables = {"table3", "table4", "table5", "table6", "fig5", "fig9", "fig12", "fig15",
                    "fig9_effect"}  # fmt: skip
    beyond = {t for n in registry.BEYOND_TARGETS for t in (n, f"{n}_effect")}
    assert "obstacle_push_effect" in beyond and "obstacle_lookahead" in beyond
    tables = paper_tables | beyond
    assert set(p.tables) == tables  # no rank-sum tables without RNS or RNSE in the sweeps
    with_rnse = plan(dict(cfg, strategies=["pfsms", "rnse"]), repo=REPO)
    paper_sweeps = [s for s in registry.SWEEPS if s not in registry.BEYOND_SWEEPS]
    assert set(with_rnse.tables) == tables | {f"wilcoxon_{s}" for s in paper_sweeps}
    assert "results/tables/wilcoxon_population.csv" in with_rnse.files("table4")
    assert "results/tables/table3.csv" in p.files("all")
    assert p.files("report") == ["results/report/index.html"]
    assert "results/tables/table4.md" in p.files("table4")
    assert all(f.startswith("results/") for f in p.files("all"))
    assert {"results/tables/fig9_effect.csv", "results/tables/fig9_effect.md"} <= set(
        p.files("fig9")
    )
    # the targets beyond the paper are built when named, not by `all`
    for target in registry.BEYOND_TARGETS:
        extra = p.files(target)
        assert f"results/figures/{target}.png" in extra
        assert f"results/tables/{target}_effect.md" in extra
        assert not set(extra) & set(p.files("all"))
    # the report reads every published table and figure of `all`
    report = p.report.inputs
    assert {o.artefact.key for o in report["tables"]} == {
        a.key for n, a in p.tables.items() if n not in beyond
    }
    assert {o.artefact.key for o in report["figures"]} == {
        a.key for n, a in p.figures.items() if n not in registry.BEYOND_TARGETS
    }
    again = plan(load_config("smoke.yaml"), repo=REPO)
    assert [a.key for a in again.store] == [a.key for a in p.store]


@pytest.mark.parametrize("sweep", ["obstacle_push", "obstacle_lookahead"])
def test_rule_sweeps_share_fig9s_cell_and_pair_with_table4s(sweep):
    cfg = load_config("smoke.yaml")
    p = plan(cfg, repo=REPO)
    default = getattr(World(), sweep)
    cells = p.tables[sweep].inputs["cells"]
    fig9 = {c.key for c in p.tables["fig9"].inputs["cells"]}
    table4 = {c.key for c in p.tables["table4"].inputs["cells"]}
    for c in cells:
        w = c.params["world"]
        assert w["robots"] == cfg["defaults"]["robots"] and w["obstacles"] == cfg["obstacles"]
        # the default is written nowhere: that cell is Fig. 9's at 50 robots
        assert (sweep in w) == (c.key not in fig9)
        assert set(w) - {sweep} == set(p.store.get("cell", next(iter(fig9))).params["world"])
        assert experiments.setting_value(w, sweep) in cfg["sweeps"][sweep]
    assert sum(c.key in fig9 for c in cells) == len(cfg["strategies"])
    assert {type(experiments.setting_value(c.params["world"], sweep)) for c in cells} == {float}
    # each cell's twin without obstacles is Table 4's cell, not one with the field and no
    # obstacles
    paired = p.tables[f"{sweep}_effect"].inputs["cells"]
    free = [c for c in paired if c.params["world"]["obstacles"] == 0]
    assert len(free) == len(cfg["strategies"]) and {c.key for c in free} <= table4
    assert all(sweep not in c.params["world"] for c in free)
    fig = p.figures[sweep].params
    assert fig["mark"] == default and fig["mark_label"] == "our default"
    assert p.figures["obstacle_count"].params["mark"] == cfg["obstacles"]


def test_default_config_runs_1000_episodes_per_cell_and_the_papers_settings():
    cfg = load_config()
    p = plan(cfg, repo=REPO)
    cells = [p.store.get("cell", k).params for k in p.store.keys("cell")]
    assert all(c["maps"] * c["runs_per_map"] == 1000 for c in cells)
    assert cfg["sweeps"]["population"] == list(range(25, 201, 25))
    assert cfg["sweeps"]["targets"] == cfg["sweeps"]["collect"] == [1, 5, 10, 15, 20, 30, 40, 50]
    # per strategy: 8 populations x 2 environments + 8 target counts + 8 collection times
    # - 2 shared cells, + 4 obstacle counts beyond the paper (its 0 and 100 are shared) + 4
    # pushes (the default 1.5 is Fig. 9's) + 2 look-aheads (the default 1 is Fig. 9's); and one
    # evaluation (strategy mlp) per trained network
    sweep_cells = [c for c in cells if c["strategy"] != "mlp"]
    assert cfg["sweeps"]["obstacle_count"] == [0, 100, 300, 1000, 3000, 10000]
    assert cfg["sweeps"]["obstacle_push"] == [0.5, 1.5, 3, 5, 10]
    assert cfg["sweeps"]["obstacle_lookahead"] == [1, 2, 4]
    assert len(sweep_cells) == len(cfg["strategies"]) * (8 * 4 - 2 + 4 + 4 + 2)
    assert {c["strategy"] for c in sweep_cells} == set(cfg["strategies"])
    networks = len(cfg["train"]["types"]) * cfg["train"]["networks"]
    assert len(cells) - len(sweep_cells) == networks >= 2 * 4  # DESIGN.md §6: at least 2 a type
    paper = load_config("paper.yaml")
    assert paper["train"]["networks"] == 10 and paper["train"]["config"]["max_steps"] == 10**6
    assert paper["table3"]["maps"] * paper["table3"]["runs_per_map"] == 3000
    assert {k: v for k, v in paper.items() if k not in ("train", "table3", "evolve")} == {
        k: v for k, v in cfg.items() if k not in ("train", "table3", "evolve")
    }  # the sweeps' scale is the paper's by default


def test_plan_changes_only_what_a_key_reaches():
    cfg = load_config("smoke.yaml")
    base = plan(cfg, repo=REPO)
    pop = copy.deepcopy(cfg)
    pop["sweeps"]["population"] = [50, 75]
    changed = plan(pop, repo=REPO)
    for name in ("table4", "fig9", "fig9_effect"):
        assert changed.tables[name].key != base.tables[name].key
    for name in ("table5", "table6", "fig12", "fig15"):
        assert changed.tables[name].key == base.tables[name].key
    for name in ("fig2", "fig8", "fig10", "fig15"):
        assert changed.figures[name].key == base.figures[name].key
    counts = copy.deepcopy(cfg)
    counts["sweeps"]["obstacle_count"] = [0, 100, 500]
    beyond = plan(counts, repo=REPO)
    for name in ("obstacle_count", "obstacle_count_effect"):
        assert beyond.tables[name].key != base.tables[name].key
    assert beyond.report.key == base.report.key  # not in the report, nor in `all`
    assert beyond.tables["fig9_effect"].key == base.tables["fig9_effect"].key
    pushes = copy.deepcopy(cfg)
    pushes["sweeps"]["obstacle_push"] = [1.5, 2.5]
    other = plan(pushes, repo=REPO)
    for name in ("obstacle_push", "obstacle_push_effect"):
        assert other.tables[name].key != base.tables[name].key
    assert other.report.key == base.report.key
    assert other.tables["obstacle_count_effect"].key == base.tables["obstacle_count_effect"].key
    workers = dict(cfg, workers=7)
    assert [a.key for a in plan(workers, repo=REPO).store] == [a.key for a in base.store]


def _copy_checkout(dst: Path) -> Path:
    """The files a plan reads: the code, the adapters, the notebook, the paper's values."""
    for sub in ("src/swarmcore", "workflow/scripts", "workflow/notebooks", "config/paper_values"):
        shutil.copytree(REPO / sub, dst / sub, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "README.md", dst / "README.md")
    return dst


def _keys(p: Plan) -> dict[str, dict[str, str]]:
    """Per rule: what each artefact is (its strategy or params) -> its key."""
    out: dict[str, dict[str, str]] = {}
    for a in p.store:
        what = json.dumps(a.params, sort_keys=True)
        out.setdefault(a.rule, {})[what] = a.key
    return out


def test_an_edit_to_one_strategy_reruns_only_what_runs_it(tmp_path):
    cfg = load_config("smoke.yaml")
    cfg["strategies"] = ["pfsms", "rpso", "tfs", "rns", "rnse"]
    base = _keys(plan(cfg, repo=REPO))

    def edited(name: str, path: str, old: str, new: str) -> dict[str, dict[str, str]]:
        root = _copy_checkout(tmp_path / name)
        f = root / path
        assert old in f.read_text()
        f.write_text(f.read_text().replace(old, new, 1))
        return _keys(plan(cfg, repo=root))

    def cells_changed(keys: dict[str, dict[str, str]]) -> set[str]:
        return {
            json.loads(what)["strategy"]
            for what, key in keys["cell"].items()
            if base["cell"].get(what) != key
        }

    rpso = edited("rpso", "src/swarmcore/strategies/rpso.py", 'float(p["c3"])',
                  'float(p["c3"]) + 0.0')  # fmt: skip
    assert cells_changed(rpso) == {"rpso"}
    for rule in ("dataset", "train", "evolve"):
        assert rpso[rule] == base[rule], rule
    # the network's inference reruns the learned strategies' cells and the evolution only
    nets = edited("nets", "src/swarmcore/nets.py", "def decide(self", "def decide(self, *_a")
    assert cells_changed(nets) == {"mlp", "rns", "rnse"}
    assert nets["dataset"] == base["dataset"] and nets["train"] == base["train"]
    assert nets["evolve"] != base["evolve"]
    # the target strategy reruns its data set, so every training and everything after them
    pfsms = edited("pfsms", "src/swarmcore/strategies/pfsms.py", "pd = 0.0 if", "pd = 0.0 + 0.0 if")
    assert pfsms["dataset"] != base["dataset"]
    assert all(pfsms["train"][w] != k for w, k in base["train"].items())
    assert cells_changed(pfsms) == {"pfsms", "mlp", "rns", "rnse"}


def test_plan_rejects_unknown_strategies_and_parameters():
    cfg = load_config("smoke.yaml")
    with pytest.raises(experiments.ConfigError, match="strategies: 'nosuch'"):
        plan(dict(cfg, strategies=["nosuch"]), repo=REPO)
    with pytest.raises(experiments.ConfigError, match="strategy_params: .*'bogus'"):
        plan(dict(cfg, strategy_params={"pfsms": {"bogus": 1}}), repo=REPO)
    with pytest.raises(experiments.ConfigError, match="not in strategies"):
        plan(dict(cfg, strategy_params={"rpso": {"w": 1.0}}), repo=REPO)


def test_learned_strategies_read_the_networks_of_their_stage():
    cfg = dict(load_config("smoke.yaml"), strategies=["pfsms", "rns", "rnse"])
    p = plan(cfg, repo=REPO)
    cells = [p.store.get("cell", k) for k in p.store.keys("cell")]
    (rns_select,) = [p.store.get("select", k) for k in p.store.keys("select")]
    evolves = [p.store.get("evolve", k) for k in p.store.keys("evolve")]
    gfwa = next(a for a in evolves if a.params["optimiser"] == cfg["evolve"]["optimisers"][0])
    for c in cells:
        weights = c.inputs.get("weights")
        if c.params["strategy"] == "rns":
            assert weights is rns_select
        elif c.params["strategy"] == "rnse":
            assert weights is gfwa
        elif c.params["strategy"] == "mlp":  # Table 3: one cell per trained network
            assert weights.rule == "train"
        else:
            assert weights is None
    # RNS is chosen among the ReLU_NoSAE networks only, by their simulations
    assert {a.params["net_type"] for a in rns_select.inputs["weights"]} == {"ReLU_NoSAE"}
    assert all(c.params["strategy"] == "mlp" for c in rns_select.inputs["cells"])


def test_learning_config_errors_name_the_key():
    cfg = load_config("smoke.yaml")
    with pytest.raises(experiments.ConfigError, match="dataset.seed"):
        plan(dict(cfg, dataset={**cfg["dataset"], "seed": cfg["seed"]}), repo=REPO)
    bad_fit = {**cfg["evolve"], "fitness": {**cfg["evolve"]["fitness"], "seed": cfg["seed"]}}
    with pytest.raises(experiments.ConfigError, match="evolve.fitness.seed"):
        plan(dict(cfg, evolve=bad_fit), repo=REPO)
    bad_train = {**cfg["train"], "config": {"max_stepz": 5}}
    with pytest.raises(experiments.ConfigError, match="train.config: .*'max_stepz'"):
        plan(dict(cfg, train=bad_train), repo=REPO)
    with pytest.raises(experiments.ConfigError, match="select: 'SeLU_SAE'"):
        plan(
            dict(cfg, train={**cfg["train"], "types": ["ReLU_NoSAE"]}, select="SeLU_SAE"),
            repo=REPO,
        )
    with pytest.raises(experiments.ConfigError, match="'rnse' takes no parameters"):
        plan(
            dict(cfg, strategies=["pfsms", "rnse"], strategy_params={"rnse": {"chunk": 8}}),
            repo=REPO,
        )


# -- tables -----------------------------------------------------------------------------------


def test_cell_episodes_csv_is_byte_for_byte_what_pandas_writes(tmp_path):
    """write_episodes replaces pandas' to_csv in the sweep jobs: same bytes, censored included."""
    g = np.random.default_rng(3)
    n = 300
    maps = np.repeat(np.arange(12), 25)[:n]
    runs = np.tile(np.arange(25), 12)[:n]
    iterations = g.integers(1, 3001, n).astype(np.int64)
    censored = g.random(n) < 0.2
    iterations[censored] = 3000
    experiments.write_episodes(tmp_path / "ours.csv", maps, runs, iterations, censored)
    frame = {"map": maps, "run": runs, "iterations": iterations, "censored": censored}
    pd.DataFrame(frame).to_csv(tmp_path / "pandas.csv", index=False)
    assert censored.any() and not censored.all()
    assert (tmp_path / "ours.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    back = pd.read_csv(tmp_path / "ours.csv")
    assert back["censored"].dtype == bool and back["censored"].sum() == censored.sum()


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


def _episodes(path: Path, maps: list[int], runs: list[int], its: list[int]) -> Path:
    frame = {"map": maps, "run": runs, "iterations": its, "censored": False}
    pd.DataFrame(frame).to_csv(path, index=False)
    return path


def _world(robots: int, obstacles: int) -> dict:
    return {"robots": robots, "targets": 10, "collect": 10, "obstacles": obstacles}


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
    df = experiments.obstacle_effect_table(spec, [obst50, obst25, free25, free50], out)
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
    pooled = experiments.pooled_effect(df).iloc[0]
    assert pooled["settings"] == 2 and pooled["above"] == 1
    assert pooled["rel"] == pytest.approx(50 / 115)
    half = 1.959964 * math.hypot(0.0, 100 * ref.stderr / 115) / 2
    assert pooled["rel_low"] == pytest.approx(50 / 115 - half)
    md = experiments.markdown_table({"kind": "effect", "title": "T"}, out, tmp_path / "e.md")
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
    df = experiments.obstacle_effect_table(spec, [small, large, free], tmp_path / "e.csv")
    assert list(df["value"]) == [World().obstacle_push, 10.0]
    assert list(df["diff"]) == [0.0, 1.5] and list(df["mI_free"]) == [115.0, 115.0]
    md = experiments.markdown_table(
        {"kind": "effect", "title": "T", "pooled": False}, tmp_path / "e.csv", tmp_path / "e.md"
    )
    assert "| 1.5 | +0.00% [" in md and "| 10 | +1.30% [" in md and "mean" not in md


def test_setting_value_reads_worlds_default_for_a_field_left_out():
    assert experiments.setting_value({"robots": 75}, "robots") == 75
    assert type(experiments.setting_value({"robots": np.int64(75)}, "robots")) is int
    assert experiments.setting_value({}, "obstacle_push") == World().obstacle_push
    assert experiments.setting_value({"obstacle_push": 3}, "obstacle_push") == 3
    world = {"obstacles": 100, "obstacle_push": 3.0, "obstacle_lookahead": 2.0, "robots": 5}
    assert experiments.without_obstacles(world) == {"obstacles": 0, "robots": 5}


def test_obstacle_effect_refuses_cells_it_cannot_pair(tmp_path):
    a = _episodes(tmp_path / "a.csv", [0, 0], [0, 1], [100, 110])
    b = _episodes(tmp_path / "b.csv", [0, 1], [0, 0], [100, 110])
    obst = {"strategy": "pfsms", "seed": 0, "world": _world(50, 100)}
    other = {"strategy": "pfsms", "seed": 1, "world": _world(50, 0)}  # another seed: no twin
    spec = {"setting": "population", "world_key": "robots", "cells": [obst, other]}
    with pytest.raises(ValueError, match="no cell of the same strategy"):
        experiments.obstacle_effect_table(spec, [a, a], tmp_path / "e.csv")
    twin = {**other, "seed": 0}
    spec["cells"] = [obst, twin]
    with pytest.raises(ValueError, match="same .map, run. episodes"):
        experiments.obstacle_effect_table(spec, [a, b], tmp_path / "e.csv")
    spec["cells"] = [twin, twin]
    with pytest.raises(ValueError, match="no cell with obstacles"):
        experiments.obstacle_effect_table(spec, [a, a], tmp_path / "e.csv")
    assert not (tmp_path / "e.csv").exists()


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
        # the least-squares slope sits inside its own 95% interval, which is not degenerate
        assert (out["lstsq_ci_low"] < out["slope_lstsq"]).all()
        assert (out["slope_lstsq"] < out["lstsq_ci_high"]).all()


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
    df = experiments.wilcoxon_table(spec, cells, tmp_path / "w.csv")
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
    planned = stages.stage_fingerprints(tmp_path)["sweep_table"]
    stages.check_code("sweep_table", planned, tmp_path, "since planning")
    f = tmp_path / "src/swarmcore/experiments.py"
    f.write_text(f.read_text().replace('"censored": int(', '"censored": 0 + int(', 1))
    with pytest.raises(stages.CodeChangedError, match="rule sweep_table changed since planning"):
        stages.check_code("sweep_table", planned, tmp_path, "since planning")
    # a cell checks the code of its own strategy: an edit to another one does not stop it
    rpso = {"strategy": "rpso"}
    planned = stages.stage_fingerprints(tmp_path, ["cell/rpso"])["cell/rpso"]
    stages.check_code("cell", planned, tmp_path, "since planning", spec=rpso)
    f = tmp_path / "src/swarmcore/strategies/tfs.py"
    f.write_text(
        f.read_text().replace("class TFS(Strategy):", "class TFS(Strategy):\n    x = 1", 1)
    )
    stages.check_code("cell", planned, tmp_path, "since planning", spec=rpso)
    f = tmp_path / "src/swarmcore/strategies/pso.py"
    f.write_text(f.read_text() + "\nSLOT_EXTRA = 14\n")
    with pytest.raises(stages.CodeChangedError, match="rule cell changed"):
        stages.check_code("cell", planned, tmp_path, "since planning", spec=rpso)
    with pytest.raises(experiments.ConfigError, match="names no strategy"):
        stages.check_code("cell", planned, tmp_path, "since planning")
    for bad in ("cell/nosuch", "train/rpso"):
        with pytest.raises(experiments.ConfigError, match="is not a strategy or"):
            stages.stage_fingerprints(tmp_path, [bad])
