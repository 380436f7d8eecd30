"""The plan a config gives: its artefacts, their keys, and the checks of config and code."""

from __future__ import annotations

import copy
import json
import re
import shutil
from pathlib import Path

import pytest
import yaml
from conftest import REPO

from swarmcore import errors, metrics
from swarmcore.metrics import order
from swarmcore.plan import Plan, plan, registry, stages
from swarmcore.world import World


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


def test_plan_of_the_smoke_config_shares_cells_between_sweeps():
    cfg = load_config("smoke.yaml")
    p = plan(cfg, repo=REPO)
    # population 2 + obstacles 2 + targets 2 + collect 2, the (50, 10, 10) world thrice, per
    # strategy; beyond the paper, the obstacle counts but 0 and 100 (the (50, 10, 10) world
    # without and with Fig. 9's obstacles) and the pushes but the default (Fig. 9's cell); plus
    # one Table-3 evaluation per network; and the held-out sweep's populations for its
    # strategies that are configured
    networks = len(cfg["train"]["types"]) * cfg["train"]["networks"]
    held = [s for s in cfg["strategies"] if s in cfg["heldout"]["strategies"]]
    counts = set(cfg["sweeps"]["obstacle_count"]) - {0, cfg["obstacles"]}
    pushes = set(cfg["sweeps"]["obstacle_push"]) - {World().obstacle_push}
    looks = set(cfg["sweeps"]["obstacle_lookahead"]) - {World().obstacle_lookahead}
    assert len(pushes) == len(cfg["sweeps"]["obstacle_push"]) - 1 and len(looks) == 2
    assert len(p.store.keys("cell")) == (6 + len(counts) + len(pushes) + len(looks)) * len(
        cfg["strategies"]
    ) + networks + len(held) * len(cfg["sweeps"]["population"])
    assert len(p.store.keys("train")) == networks
    paper_tables = {"table3", "table4", "table5", "table6", "fig5", "fig9", "fig12", "fig15",
                    "fig9_effect"}  # fmt: skip
    beyond_sweeps = [t.name for t in registry.TARGETS if t.beyond and t.sweeps]
    effects = [n for n in beyond_sweeps if n != "heldout"]
    beyond = {t for n in effects for t in (n, f"{n}_effect")} | {"dagger", "heldout"}
    assert "obstacle_push_effect" in beyond and "obstacle_lookahead" in beyond
    tables = paper_tables | beyond
    assert set(p.tables) == tables  # no rank-sum tables without RNS or RNSE in the sweeps
    with_rnse = plan(dict(cfg, strategies=["pfsms", "rnse"]), repo=REPO)
    paper_sweeps = [s for s in registry.SWEEPS if s not in registry.BEYOND_SWEEPS]
    # the rank-sum tests of every paper sweep, and of the held-out sweep (beyond the paper)
    wilcoxon = {f"wilcoxon_{s}" for s in [*paper_sweeps, "heldout"]}
    assert set(with_rnse.tables) == tables | wilcoxon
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
        own = {"dagger": "dagger.csv", "heldout": "heldout.md"}.get(target, f"{target}_effect.md")
        assert f"results/tables/{own}" in extra
        assert not set(extra) & set(p.files("all"))
    assert set(p.files("dagger")) == {
        "results/tables/dagger.csv",
        "results/figures/dagger.png",
        "results/figures/dagger.pdf",
    }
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
        assert metrics.setting_value(w, sweep) in cfg["sweeps"][sweep]
    assert sum(c.key in fig9 for c in cells) == len(cfg["strategies"])
    assert {type(metrics.setting_value(c.params["world"], sweep)) for c in cells} == {float}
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
    # evaluation (strategy mlp) per trained network; 8 populations on the held-out maps for
    # each of the held-out sweep's strategies
    held = [s for s in cfg["strategies"] if s in cfg["heldout"]["strategies"]]
    assert len([c for c in cells if c["seed"] == cfg["heldout"]["seed"]]) == 8 * len(held)
    cells = [c for c in cells if c["seed"] != cfg["heldout"]["seed"]]
    sweep_cells = [c for c in cells if c["strategy"] != "mlp"]
    assert cfg["sweeps"]["obstacle_count"] == [0, 100, 300, 1000, 3000, 10000]
    assert cfg["sweeps"]["obstacle_push"] == [0.5, 1.5, 3, 5, 10]
    assert cfg["sweeps"]["obstacle_lookahead"] == [1, 2, 4]
    assert len(sweep_cells) == len(cfg["strategies"]) * (8 * 4 - 2 + 4 + 4 + 2)
    assert {c["strategy"] for c in sweep_cells} == set(cfg["strategies"])
    networks = len(cfg["train"]["types"]) * cfg["train"]["networks"]
    # docs/design.md §6: at least 2 a type
    assert len(cells) - len(sweep_cells) == networks >= 2 * 4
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
    """The files a plan reads: the code, the adapters, the notebook, the paper's values and
    the default config."""
    for sub in ("src/swarmcore", "workflow/scripts", "workflow/notebooks", "config/paper_values"):
        shutil.copytree(REPO / sub, dst / sub, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "README.md", dst / "README.md")
    shutil.copy(REPO / "config/config.yaml", dst / "config/config.yaml")  # the default scale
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
    with pytest.raises(errors.ConfigError, match="strategies: 'nosuch'"):
        plan(dict(cfg, strategies=["nosuch"]), repo=REPO)
    with pytest.raises(errors.ConfigError, match="strategy_params: .*'bogus'"):
        plan(dict(cfg, strategy_params={"pfsms": {"bogus": 1}}), repo=REPO)
    with pytest.raises(errors.ConfigError, match="not in strategies"):
        plan(dict(cfg, strategy_params={"rpso": {"w": 1.0}}), repo=REPO)


def test_learned_strategies_read_the_networks_of_their_stage():
    cfg = dict(load_config("smoke.yaml"), strategies=["pfsms", "rns", "rnse", "rnsd"])
    p = plan(cfg, repo=REPO)
    cells = [p.store.get("cell", k) for k in p.store.keys("cell")]
    (rns_select,) = [p.store.get("select", k) for k in p.store.keys("select")]
    evolves = [p.store.get("evolve", k) for k in p.store.keys("evolve")]
    gfwa = next(a for a in evolves if a.params["optimiser"] == cfg["evolve"]["optimisers"][0])
    (dagger,) = [p.store.get("dagger_run", k) for k in p.store.keys("dagger_run")]
    # DAgger starts from RNS, on stage 1's data set, and knows RNS's seed from its selection
    assert dagger.inputs["weights"] is rns_select
    assert (
        dagger.inputs["dataset"]
        is rns_select.inputs["weights"][0].inputs["networks"].artefact.inputs["dataset"]
    )
    assert dagger.inputs["selection"].name == "summary"
    # evaluated on maps of the sweeps' seed that no sweep runs
    assert dagger.params["evaluation"]["seed"] == cfg["seed"]
    assert dagger.params["evaluation"]["first_map"] == cfg["maps"]
    assert dagger.params["recipe"]["net_type"] == cfg["select"]
    assert {"wilcoxon_population", "wilcoxon_targets"} <= set(p.tables)
    # with RNSD in the sweeps the report draws its rounds; without, it does not
    assert p.figures["dagger"].key in {o.artefact.key for o in p.report.inputs["figures"]}
    without = plan(dict(cfg, strategies=["pfsms", "rns"]), repo=REPO)
    assert "dagger" not in without.report.params["names"]["figures"]
    for c in cells:
        weights = c.inputs.get("weights")
        if c.params["strategy"] == "rns":
            assert weights is rns_select
        elif c.params["strategy"] == "rnse":
            assert weights is gfwa
        elif c.params["strategy"] == "rnsd":
            assert weights is dagger
        elif c.params["strategy"] == "mlp":  # Table 3: one cell per trained network
            assert weights.rule == "train"
        else:
            assert weights is None
    # RNS is chosen among the ReLU_NoSAE networks only, by their simulations
    assert {a.params["net_type"] for a in rns_select.inputs["weights"]} == {"ReLU_NoSAE"}
    assert all(c.params["strategy"] == "mlp" for c in rns_select.inputs["cells"])


def test_rns_is_chosen_on_episodes_of_table3s_own_seed_and_no_sweep_cell_shares_them():
    """The selection's simulations (Table 3's cells) are on ``table3.seed``, every sweep cell on
    the sweeps' seed: RNS is never chosen on the episodes it is published on."""
    cfg = dict(load_config("smoke.yaml"), strategies=["pfsms", "rns", "rnse"])
    assert cfg["table3"]["seed"] != cfg["seed"]

    def planned(config):
        p = plan(config, repo=REPO)
        (select,) = [p.store.get("select", k) for k in p.store.keys("select")]
        sweep_cells = {
            p.store.get("cell", k).full_key: p.store.get("cell", k)
            for k in p.store.keys("cell")
            if p.store.get("cell", k).params["strategy"] != "mlp"
        }
        return select, sweep_cells

    select, sweep_cells = planned(cfg)
    assert {c.params["seed"] for c in select.inputs["cells"]} == {cfg["table3"]["seed"]}
    assert {c.seeds["seed"] for c in select.inputs["cells"]} == {cfg["table3"]["seed"]}
    assert {c.params["seed"] for c in sweep_cells.values()} == {
        cfg["seed"],
        cfg["heldout"]["seed"],
    }
    # another seed for Table 3 re-keys the choice of RNS and what reads it, not PFSMS's cells
    other = dict(cfg, table3={**cfg["table3"], "seed": cfg["table3"]["seed"] + 10})
    select2, sweep_cells2 = planned(other)
    assert select2.full_key != select.full_key
    pfsms = {k for k, c in sweep_cells.items() if c.params["strategy"] == "pfsms"}
    assert pfsms and pfsms <= set(sweep_cells2)
    assert not {k for k, c in sweep_cells.items() if c.params["strategy"] == "rns"} & set(
        sweep_cells2
    )


def test_the_heldout_sweep_runs_its_strategies_on_its_seed_and_stays_out_of_verify():
    """Target heldout: Table 4's populations on the maps of ``heldout.seed``, for the
    strategies of both lists; its tables are in neither ``verify`` nor the report, and the
    population list it shares stays in the comparable config."""
    cfg = dict(load_config("smoke.yaml"), strategies=["pfsms", "tfs", "rns", "rnse"])
    cfg["heldout"] = {"seed": 7, "strategies": ["rnse", "pfsms", "rnsd", "rns"]}
    p = plan(cfg, repo=REPO)
    table = p.tables["heldout"]
    cells = table.inputs["cells"]
    assert [c.params["strategy"] for c in cells] == [
        s for s in order(["pfsms", "rns", "rnse"]) for _ in cfg["sweeps"]["population"]
    ]
    assert [c.params["world"]["robots"] for c in cells[:2]] == cfg["sweeps"]["population"]
    assert {c.params["seed"] for c in cells} == {7}
    # Table 4's cells are the sweeps' seed's: none is shared
    assert not {c.full_key for c in cells} & {
        c.full_key for c in p.tables["table4"].inputs["cells"]
    }
    assert "results/tables/wilcoxon_heldout.csv" in p.targets["heldout"]
    assert not {"heldout", "wilcoxon_heldout"} & set(p.verify.params["names"])
    assert not any("heldout" in f for f in p.files("all"))
    config = p.verify.params["config"]
    assert "heldout" not in config and config["sweeps"]["population"] == [50, 100]
    # another held-out seed changes no artefact that verify reads
    again = plan(dict(cfg, heldout={**cfg["heldout"], "seed": 8}), repo=REPO)
    assert again.verify.full_key == p.verify.full_key
    assert again.tables["heldout"].full_key != table.full_key


def test_the_evolution_protocol_sets_the_budget_and_only_resampled_is_named_in_the_spec():
    """Only the protocols beyond the paper are named (and raced's race with it)."""
    cfg = dict(load_config("smoke.yaml"), strategies=["pfsms", "rns", "rnse"])
    ev = cfg["evolve"]
    g, s = ev["generations"], ev["sparks"]

    def evolutions(protocol):
        p = plan(dict(cfg, evolve={**ev, "protocol": protocol}), repo=REPO)
        return [p.store.get("evolve", k) for k in p.store.keys("evolve")]

    (fixed,) = evolutions("fixed")
    (resampled,) = evolutions("resampled")
    # the paper's reading keeps the spec it had before the protocol existed
    assert "protocol" not in fixed.params and fixed.params["budget"] == 1 + g * (s + 1)
    assert resampled.params["protocol"] == "resampled"
    assert resampled.params["budget"] == 2 + g * (s + 3)
    assert resampled.full_key != fixed.full_key
    assert "race" not in resampled.params and "race" not in fixed.params
    (raced,) = evolutions("raced")
    k, b = ev["race"]["challengers"], ev["race"]["blocks"]
    assert raced.params["protocol"] == "raced" and raced.params["race"] == ev["race"]
    assert raced.params["budget"] == 1 + g * (s + 1 + (k + 1) * b) + b


def test_learning_config_errors_name_the_key():
    cfg = load_config("smoke.yaml")
    with pytest.raises(errors.ConfigError, match="dataset.seed"):
        plan(dict(cfg, dataset={**cfg["dataset"], "seed": cfg["seed"]}), repo=REPO)
    bad_fit = {**cfg["evolve"], "fitness": {**cfg["evolve"]["fitness"], "seed": cfg["seed"]}}
    with pytest.raises(errors.ConfigError, match="evolve.fitness.seed"):
        plan(dict(cfg, evolve=bad_fit), repo=REPO)
    # every set of maps has a seed of its own: Table 3's (RNS's choice), the held-out sweep's
    with pytest.raises(errors.ConfigError, match=r"table3.seed: 0 is also 'seed'; RNS would"):
        plan(dict(cfg, table3={**cfg["table3"], "seed": cfg["seed"]}), repo=REPO)
    fit = cfg["evolve"]["fitness"]["seed"]
    with pytest.raises(errors.ConfigError, match=f"heldout.seed: {fit} is also 'evolve.fitness"):
        plan(dict(cfg, heldout={**cfg["heldout"], "seed": fit}), repo=REPO)
    with pytest.raises(errors.ConfigError, match="heldout.strategies: 'rnx' is not a swarmcore"):
        plan(dict(cfg, heldout={**cfg["heldout"], "strategies": ["pfsms", "rnx"]}), repo=REPO)
    many = {**cfg["evolve"], "protocol": "raced", "race": {"challengers": 13, "blocks": 2}}
    with pytest.raises(errors.ConfigError, match=r"evolve.race.challengers: 13 is more than "):
        plan(dict(cfg, evolve={**many, "sparks": 11}), repo=REPO)
    bad_train = {**cfg["train"], "config": {"max_stepz": 5}}
    with pytest.raises(errors.ConfigError, match="train.config: .*'max_stepz'"):
        plan(dict(cfg, train=bad_train), repo=REPO)
    with pytest.raises(errors.ConfigError, match="select: 'SeLU_SAE'"):
        plan(
            dict(cfg, train={**cfg["train"], "types": ["ReLU_NoSAE"]}, select="SeLU_SAE"),
            repo=REPO,
        )
    with pytest.raises(errors.ConfigError, match="'rnse' takes no parameters"):
        plan(
            dict(cfg, strategies=["pfsms", "rnse"], strategy_params={"rnse": {"chunk": 8}}),
            repo=REPO,
        )


def test_a_world_the_config_asks_for_must_exist():
    cfg = load_config("smoke.yaml")
    # 5000 robots 50 apart: 71 columns, 3500 wide on a map of 1000
    big = dict(cfg, grid_spacing=50.0, sweeps={**cfg["sweeps"], "population": [25, 5000]})
    with pytest.raises(errors.ConfigError, match="sweeps.population: 5000: grid_spacing=50.0"):
        plan(big, repo=REPO)
    with pytest.raises(errors.ConfigError, match=r"defaults: grid_spacing=50.0: .* robots=5000"):
        plan(dict(cfg, grid_spacing=50.0, defaults={**cfg["defaults"], "robots": 5000}), repo=REPO)
    first = {**cfg["dataset"], "first_samples": 10, "first_robots": [16, 5000]}
    with pytest.raises(errors.ConfigError, match="dataset.first_robots: 5000: grid_spacing"):
        plan(dict(cfg, grid_spacing=50.0, dataset=first), repo=REPO)
    # 1600 robots 25.6 apart leave no room for the obstacles of the population sweep with them
    crowded = dict(cfg, grid_spacing=25.6, sweeps={**cfg["sweeps"], "population": [25, 1600]})
    with pytest.raises(errors.ConfigError, match="sweeps.population: 1600: obstacles="):
        plan(crowded, repo=REPO)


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
    f = tmp_path / "src/swarmcore/metrics.py"
    f.write_text(f.read_text().replace('"censored": int(', '"censored": 0 + int(', 1))
    with pytest.raises(errors.CodeChangedError, match="rule sweep_table changed since planning"):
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
    with pytest.raises(errors.CodeChangedError, match="rule cell changed"):
        stages.check_code("cell", planned, tmp_path, "since planning", spec=rpso)
    with pytest.raises(errors.ConfigError, match="names no strategy"):
        stages.check_code("cell", planned, tmp_path, "since planning")
    for bad in ("cell/nosuch", "train/rpso"):
        with pytest.raises(errors.ConfigError, match="is not a strategy or"):
            stages.stage_fingerprints(tmp_path, [bad])


def test_lost_names_the_missing_files_behind_complete_artefacts(tmp_path):
    p = plan(load_config("smoke.yaml"), repo=REPO)
    for a in p.store:
        for path in a.output_paths().values():
            (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
            (tmp_path / path).write_text("x")
    assert p.lost("all", tmp_path) == []
    trainings = [p.store.get("train", k) for k in p.store.keys("train")]
    net = next(a for a in trainings if a.params["net_type"] != "ReLU_NoSAE")  # not RNS's type
    (tmp_path / net.path()).unlink()
    assert p.lost("all", tmp_path) == p.lost("table3", tmp_path) == [net.path()]
    assert p.lost("table4", tmp_path) == []  # Table 4 is not made from that network
    # its cells, deleted as well, are lost behind the complete Table 3
    cells = [a for a in p.store if a.inputs.get("weights") is net]
    for a in cells:
        for path in a.output_paths().values():
            (tmp_path / path).unlink()
    lost = p.lost("all", tmp_path)
    assert cells and all(set(a.output_paths().values()) <= set(lost) for a in cells)


def test_every_job_says_what_it_computes():
    """The one line each job prints (its `message:`, swarmcore.plan.describe): the rule and
    key, then what it is and the paper's items it is for."""
    from swarmcore.plan.describe import Catalogue

    p = plan(load_config("smoke.yaml"), repo=REPO)
    cat = Catalogue(p)
    lines = {a.full_key: cat.job(a.rule, a.key) for a in p.store}
    for a in p.store:
        head, _, what = lines[a.full_key].partition(": ")
        assert head == f"{a.rule} {a.key}" and len(what) > 10, lines[a.full_key]
    shared = p.tables["table4"].inputs["cells"][0]  # pfsms, 50 robots, in three sweeps
    assert lines[shared.full_key].endswith(
        ": pfsms, 50 robots, 10 targets, 10 collection times, 20 episodes (Tables 4, 5, 6; Fig. 9)"
    )
    counts = p.tables["obstacle_count"].inputs["cells"]
    beyond = next(c for c in counts if c.params["world"]["obstacles"] == 1000)
    assert lines[beyond.full_key].endswith(", 20 episodes (beyond the paper: obstacle_count)")
    one = next(c for c in p.tables["table5"].inputs["cells"] if c.params["world"]["targets"] == 1)
    assert (
        ": pfsms, 50 robots, 1 target, 10 collection times, 20 episodes (Table 5)"
        in (lines[one.full_key])
    )
    networks = [lines[c.full_key] for c in p.tables["table3"].inputs["cells"]]
    assert sorted(n.split(": ", 1)[1].split(",")[0] for n in networks) == [
        "network ReLU_NoSAE/0",
        "network SeLU_SAE/0",
    ]
    assert all(n.endswith("(Table 3)") for n in networks)
    fig6 = lines[p.figures["fig6"].full_key]
    assert fig6.endswith(": Fig. 6: mI with various population sizes (10 targets)")
    evolve = next(a for a in p.store if a.rule == "evolve")
    assert "by gfwa" in lines[evolve.full_key] and lines[evolve.full_key].endswith("(Fig. 5)")
    assert "fitness episodes, fresh for each measurement, the best raced" in lines[evolve.full_key]


re_item = re.compile(r"(Table|Fig\.) \d+")


def test_every_published_file_of_the_paper_is_labelled_by_its_item():
    from swarmcore.plan.describe import Catalogue

    p = plan(load_config(), repo=REPO)
    cat = Catalogue(p)
    paper = {t.name for t in registry.TARGETS if not t.beyond}
    for kind, names in (("table", p.tables), ("figure", p.figures)):
        for name in names:
            if cat.target_of.get((kind, name)) not in paper:
                continue
            labels = cat.labels(kind, name)
            assert re_item.fullmatch(labels["item"]), (kind, name, labels)
            assert labels["title"] and not labels["title"].startswith(labels["item"]), labels
    assert cat.labels("table", "wilcoxon_population")["item"] == "Table 4"
    assert cat.labels("table", "fig9_effect")["item"] == "Fig. 9"
    assert cat.labels("figure", "fig2") == {
        "item": "Fig. 2",
        "title": "the start of an episode (targets, fitness rings, the robots' grid)",
    }
    assert cat.item("report", "index") == "Report"


def test_the_report_knows_when_the_build_is_below_the_default_scale():
    smoke, default = plan(load_config("smoke.yaml"), repo=REPO), plan(load_config(), repo=REPO)
    assert smoke.below_default and smoke.report.params["below_default"] == smoke.below_default
    assert default.below_default == [] == default.report.params["below_default"]
    assert plan(load_config("paper.yaml"), repo=REPO).below_default == []
