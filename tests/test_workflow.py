"""The Snakemake workflow: schema, dry runs of every target, rerun behaviour, a real smoke run.

Everything runs on temporary copies of the repository (Snakefile, workflow/, config/,
profiles/, src/): the real tree, its results/ and its .snakemake/ are never touched. The
smoke build (`snakemake all --configfile config/smoke.yaml`) runs once per session, twice
over: the second time after deleting results/, to show that the tables come back identical.
"""

from __future__ import annotations

import ast
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from swarmcore import codeprint
from swarmcore.plan import Plan, plan, registry

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
COPIED = ("Snakefile", "workflow", "config", "profiles", "src", "reference", "README.md")
CONFIGS = {"default": [], "smoke": ["config/smoke.yaml"], "paper": ["config/paper.yaml"]}
SMOKE_LIMIT_S = 180
SMOKE = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
READY = [t.name for t in registry.TARGETS]
#: The targets of the paper, the ones `all` builds (not those beyond the paper).
PAPER = [t for t in registry.TARGETS if not t.beyond]
#: The published tables and figures of `all`.
TABLES = sorted({i.name for t in PAPER for i in t.items if i.table})
FIGURES = sorted({i.name for t in PAPER for i in t.items if i.figure})


def smoke_plan() -> Plan:
    return plan_of(SMOKE)


def plan_of(over: dict | None = None) -> Plan:
    """The plan of config.yaml updated by ``over`` (nested keys merged, as Snakemake does)."""
    from swarmcore.plan.reference import merge_overlay

    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    merge_overlay(cfg, dict(over or {}))
    return plan(cfg, repo=REPO)


def copy_repo(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", ".snakemake", "results")
    for name in COPIED:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dest / name, symlinks=True, ignore=ignore)
        else:
            shutil.copy2(src, dest / name)
    return dest


def smk(
    cwd: Path, *args: str, configs: list[str] = (), timeout: int = 600
) -> subprocess.CompletedProcess:
    """Run Snakemake in ``cwd``; targets and options first, config files last."""
    cmd = [str(SNAKEMAKE), "--cores", "2", *args]
    if configs:
        cmd += ["--configfile", *configs]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def output(r: subprocess.CompletedProcess) -> str:
    return r.stdout + r.stderr


def job_counts(r: subprocess.CompletedProcess) -> dict[str, int]:
    """The 'Job stats' table of a dry run, {} when there is nothing to be done."""
    text = output(r)
    assert r.returncode == 0, text[-3000:]
    if "Nothing to be done" in text:
        return {}
    block = text.split("Job stats:", 1)[1]
    counts = {}
    for line in block.splitlines()[3:]:
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if not m:
            break
        counts[m.group(1)] = int(m.group(2))
    counts.pop("total", None)
    return counts


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> Path:
    """An unbuilt copy for dry runs."""
    return copy_repo(tmp_path_factory.mktemp("fresh") / "repo")


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict:
    """A copy built with the smoke config, then rebuilt from nothing (results/ deleted)."""
    repo = copy_repo(tmp_path_factory.mktemp("built") / "repo")
    t0 = time.monotonic()
    r = smk(repo, "all", configs=["config/smoke.yaml"])
    seconds = time.monotonic() - t0
    assert r.returncode == 0, output(r)[-5000:]
    first = {
        p.relative_to(repo).as_posix(): p.read_bytes()
        for p in sorted((repo / "results").glob("*/*.*"))
    }
    shutil.rmtree(repo / "results")
    r2 = smk(repo, "all", configs=["config/smoke.yaml"])
    assert r2.returncode == 0, output(r2)[-5000:]
    second = {
        p.relative_to(repo).as_posix(): p.read_bytes()
        for p in sorted((repo / "results").glob("*/*.*"))
    }
    return {"repo": repo, "seconds": seconds, "first": first, "second": second}


# -- the schema -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args,message",
    [
        (
            ["--config", "mapz=3"],
            r"Additional properties are not allowed \('mapz' was unexpected\)",
        ),
        (["--config", "maps=0"], r"0 is less than the minimum of 1"),
        (["--config", "workers=1000"], r"1000 is greater than the maximum of 256"),
        (
            ["--config", "strategies=[pfsms,nosuch]"],
            r"strategies: 'nosuch' is not a swarmcore strategy",
        ),
        (["--config", "grid_spacing=nan"], r"grid_spacing: nan is not a finite number"),
    ],
)
def test_config_errors_stop_before_any_job(fresh, args, message):
    r = smk(fresh, "-n", "all", *args)
    assert r.returncode != 0
    assert re.search(message, output(r)), output(r)[-2000:]
    assert not (fresh / "results").exists()


def test_a_bad_file_of_the_papers_values_stops_the_parse_in_one_line(fresh):
    table = fresh / "config/paper_values/table4.csv"
    original = table.read_text()
    try:
        table.write_text(original + original.splitlines()[1] + "\n")  # a duplicated row
        r = smk(fresh, "-n", "all")
    finally:
        table.write_text(original)
    assert r.returncode != 0
    assert "config/paper_values/table4.csv, line 58: rpso at population 25 again" in output(r)
    assert "Traceback" not in output(r)
    assert not (fresh / "results").exists()


@pytest.mark.parametrize(
    "text,message",
    [
        ("sweeps:\n  populaton: [25, 50]\n", "'populaton' was unexpected"),
        # 5000 robots 50 apart would start 3500 wide, on a map of 1000
        (
            "defaults: {robots: 5000, targets: 10, collect: 10}\ngrid_spacing: 50\n",
            "defaults: grid_spacing=50.0: the start grid of robots=5000 is 3500 wide",
        ),
    ],
)
def test_a_bad_config_file_stops_the_parse(fresh, tmp_path, text, message):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    r = smk(fresh, "-n", "all", configs=[str(bad)])
    assert r.returncode != 0
    assert message in output(r)
    assert "Traceback" not in output(r)
    assert not (fresh / "results").exists()


def test_every_key_of_the_schema_has_a_description_and_a_range():
    import yaml

    schema = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())

    def walk(node: dict, path: str) -> None:
        if node.get("type") == "object" and "properties" in node:
            assert node.get("additionalProperties") is False, path
            for k, sub in node["properties"].items():
                assert sub.get("description"), f"{path}.{k} has no description"
                walk(sub, f"{path}.{k}")

    walk(schema, "config")
    text = (REPO / "workflow/schemas/config.schema.yaml").read_text()
    for key in ("seed", "maps", "runs_per_map", "max_iters", "workers", "obstacles", "robots"):
        assert re.search(rf"{key}:\n(?:.*\n)*?\s+maximum:", text), key


# -- dry runs of every target -----------------------------------------------------------------


@pytest.mark.parametrize("config", sorted(CONFIGS))
def test_dry_run_of_every_target(fresh, config):
    counts = job_counts(smk(fresh, "-n", *READY, configs=CONFIGS[config]))
    assert counts["cell"] >= 1 and counts["publish_figure"] >= 1


def test_all_plans_every_target_of_the_paper(fresh):
    counts = job_counts(smk(fresh, "-n", "all"))
    assert counts["all"] == 1
    files = plan_of().files("all")
    assert counts["publish_table"] == sum(f.endswith(".csv") for f in files) > len(TABLES)
    # Tables 3-6, and beyond the paper the change that Fig. 9's obstacles cause
    assert counts["publish_markdown"] == sum(f.endswith(".md") for f in files) == 5
    assert counts["publish_figure"] == len(FIGURES) == sum(f.endswith(".png") for f in files)
    assert counts["train"] == 4 * 2 and counts["evolve"] == 2 and counts["dataset"] == 1
    assert counts["publish_report"] == 1


def test_the_learning_chain_goes_first(fresh):
    """Priorities (workflow/rules/common.smk): the chain data set -> the selected type's
    trainings -> their Table-3 cells -> RNS -> GFWA -> RNSE's cells before everything else.
    --verbose: Snakemake's own job blocks (with priorities) instead of the one-line messages."""
    text = output(smk(fresh, "-n", "--verbose", "all"))
    jobs = []  # (rule, key, priority) of every job of the dry run
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", text):
        m = re.match(r"(?:local)?rule (\w+):", block)
        key = re.search(r"wildcards: key=(\w+)", block)
        if m and key:
            prio = re.search(r"priority: (\d+)", block)
            jobs.append((m.group(1), key.group(1), int(prio.group(1)) if prio else 0))
    st = plan_of().store

    def kind(rule: str, key: str) -> str:
        a = st.get(rule, key)
        if rule == "train":
            return "chain train" if a.params["net_type"] == "ReLU_NoSAE" else "other train"
        if rule == "ensemble":
            chain = any(m.startswith("ReLU_NoSAE/") for m in a.params["networks"])
            return "chain ensemble" if chain else "other ensemble"
        if rule == "evolve":
            return f"evolve {a.params['optimiser']}"
        if rule != "cell":
            return rule
        w = a.inputs.get("weights")
        if w is None:
            return "hand cell"
        if w.rule == "train":
            return "chain table3" if w.params["net_type"] == "ReLU_NoSAE" else "other table3"
        return {"evolve": "rnse cell", "select": "rns cell"}[w.rule]

    prio: dict[str, set[int]] = {}
    for rule, key, p in jobs:
        prio.setdefault(kind(rule, key), set()).add(p)
    assert all(len(v) == 1 for v in prio.values()), prio
    p = {k: v.pop() for k, v in prio.items()}
    chain = ["dataset", "chain ensemble", "chain train", "chain table3", "select", "evolve gfwa"]
    chain.append("rnse cell")
    assert [p[k] for k in chain] == sorted((p[k] for k in chain), reverse=True)
    rest = ["other ensemble", "other train", "other table3", "evolve sep-cma", "rns cell"]
    rest.append("hand cell")
    assert min(p[k] for k in chain) > max(p[k] for k in rest)
    assert [p[k] for k in rest] == sorted((p[k] for k in rest), reverse=True)
    assert p["hand cell"] < p["rns cell"]


def test_every_job_names_what_it_computes(fresh):
    """Each store job prints one line (its `message:`): rule, key, what it computes and the
    paper's items it is for; --verbose gives Snakemake's blocks back."""
    text = output(smk(fresh, "-n", "all", configs=["config/smoke.yaml"]))
    lines = re.findall(r"^Job \d+: (\w+) ([0-9a-f]{16}): (.+)$", text, flags=re.M)
    counts = job_counts(smk(fresh, "-n", "all", configs=["config/smoke.yaml"]))
    store_rules = {r for r in counts if r not in {"all"} and not r.startswith("publish_")}
    assert {r for r, _, _ in lines} == store_rules
    assert len(lines) == sum(counts[r] for r in store_rules)
    assert not re.search(r"^rule cell:", text, flags=re.M)
    cells = [what for rule, _, what in lines if rule == "cell"]
    assert (
        "pfsms, 50 robots, 10 targets, 10 collection times, 20 episodes (Tables 4, 5, 6; Fig. 9)"
        in cells
    )
    assert (
        "pfsms, 100 robots, 10 targets, 10 collection times, 20 episodes (Table 4; Fig. 9)" in cells
    )
    assert sum(w.startswith("network ") and w.endswith("(Table 3)") for w in cells) == 2
    verbose = output(smk(fresh, "-n", "--verbose", "all", configs=["config/smoke.yaml"]))
    assert re.search(r"^rule cell:\n", verbose, flags=re.M)
    assert not re.search(r"^Job \d+:", verbose, flags=re.M)


def test_the_report_folder_holds_every_provenance_record_it_links_to(fresh):
    """rule publish_report copies each record the report links to (swarmcore.report
    .provenance_link) into results/report/, so that the folder can be moved."""
    from swarmcore.report import provenance_link

    text = output(smk(fresh, "-n", "report", configs=["config/smoke.yaml"]))
    block = re.search(r"^(?:local)?rule publish_report:\n(.*?)\n\n", text, flags=re.M | re.S)
    outputs = set(re.search(r"output: (.*)", block.group(1)).group(1).split(", "))
    report = smoke_plan().report
    links = {f"results/report/{provenance_link(n)}" for n in report.params["names"]["provenance"]}
    assert links and outputs == links | {
        "results/report/index.html",
        "results/report/index.provenance.json",
    }


# -- a real smoke run, and what reruns ----------------------------------------------------------


def test_smoke_all_runs_in_time_and_publishes_every_ready_target(built):
    assert built["seconds"] <= SMOKE_LIMIT_S, f"smoke all took {built['seconds']:.0f} s"
    repo = built["repo"]
    for name in TABLES:
        assert (repo / f"results/tables/{name}.csv").is_file()
        assert (repo / f"results/tables/{name}.provenance.json").is_file()
    for f in smoke_plan().files("all"):
        assert (repo / f).is_file(), f
    html = (repo / "results/report/index.html").read_text()
    assert "claims, one by one" in html and "Table 4" in html and "provenance" in html
    for name in FIGURES:
        for ext in ("png", "pdf", "provenance.json"):
            assert (repo / f"results/figures/{name}.{ext}").is_file(), (name, ext)
    table4 = (repo / "results/tables/table4.csv").read_text().splitlines()
    assert table4[0].startswith("strategy,setting,value,")
    pfsms = [row for row in table4[1:] if row.startswith("pfsms,")]
    assert len(pfsms) == 2 and all(",20,0," in row for row in pfsms)  # 20 episodes, none censored
    assert {row.split(",")[0] for row in table4[1:]} == set(SMOKE["strategies"])
    table3 = (repo / "results/tables/table3.csv").read_text().splitlines()
    assert len(table3) == 1 + len(SMOKE["train"]["types"]) and "paper_mI" in table3[0]
    # every stored artefact has its provenance record beside it
    for folder in (repo / "results/store").glob("*/*"):
        assert (folder / "provenance.json").is_file(), folder
    # stored and published files have the mode a plain open gives, not a temporary file's 0600
    umask = os.umask(0)
    os.umask(umask)
    for f in [*(repo / "results/store").glob("*/*/*"), *(repo / "results").glob("*/*.*")]:
        if f.is_file() and "/logs/" not in f.as_posix():
            assert f.stat().st_mode & 0o777 == 0o666 & ~umask, f


def test_snakemake_report_after_a_smoke_build(built, tmp_path):
    """`snakemake --report` with the build's config file: every published table and figure
    of the paper, named as published and labelled by its item, and the HTML report."""
    out = tmp_path / "snakemake.html"
    r = smk(built["repo"], "--report", str(out), configs=["config/smoke.yaml"])
    assert r.returncode == 0, output(r)[-3000:]
    page = out.read_text()
    for name in FIGURES:
        assert f'"results/figures/{name}.png"' in page, name
    for name in TABLES:
        assert f'"results/tables/{name}.csv"' in page, name
    assert '"results/report/index.html"' in page
    labels = [json.loads(m) for m in re.findall(r'"labels": (\{[^{}]*\})', page)]
    assert {"item": "Fig. 6", "title": "mI with various population sizes (10 targets)"} in labels
    assert {lab["item"] for lab in labels} >= {"Table 3", "Table 4", "Fig. 2", "Fig. 15"}
    assert "not comparable with the paper" in page  # the captions' scale note


def test_the_published_report_works_after_its_folder_is_moved(built, tmp_path):
    from swarmcore.report import provenance_link

    html = built["repo"] / "results/report/index.html"
    moved = shutil.copytree(html.parent, tmp_path / "elsewhere")
    page = (moved / "index.html").read_text()
    assert 'id="below-default-scale"' in page  # a smoke build: its banner
    links = re.findall(r'(?:href|src)="([^"]+)"', page)
    local = [u for u in links if not re.match(r"[a-z][a-z0-9+.-]*:|#", u)]
    names = smoke_plan().report.params["names"]["provenance"]  # every table and figure
    assert set(local) == {provenance_link(n) for n in names}  # each linked from the page
    assert all((moved / u).is_file() for u in local), [
        u for u in local if not (moved / u).is_file()
    ]


def test_nothing_to_be_done_after_a_build(built):
    assert job_counts(smk(built["repo"], "-n", "all", configs=["config/smoke.yaml"])) == {}


def test_deleting_results_rebuilds_identical_tables_and_figures(built):
    tables = [k for k in built["first"] if k.startswith("results/tables/") and k.endswith(".csv")]
    assert set(tables) == {f for f in smoke_plan().files("all") if f.endswith(".csv")}
    for k in tables:
        assert built["first"][k] == built["second"][k], k
    figures = [
        k for k in built["first"] if k.startswith("results/figures/") and not k.endswith(".json")
    ]
    assert figures and all(built["first"][k] == built["second"][k] for k in figures)


def test_corrupted_and_edited_results_are_found_removed_and_rebuilt_identical(built, tmp_path):
    """A truncated cell, a truncated weights file and a hand-edited published table: a build
    stops at the jobs that would read them, `store verify` names each (exit 1), `--repair`
    removes them and what was made from them, and the next build gives every table and figure
    byte for byte as the clean build."""
    repo = tmp_path / "repo"
    shutil.copytree(built["repo"], repo, symlinks=True)
    swarmcore = [sys.executable, "-m", "swarmcore", "store", "verify"]
    cell = next(iter(sorted((repo / "results/store/cell").glob("*/episodes.csv"))))
    cell.write_text("\n".join(cell.read_text().splitlines()[:5]) + "\n")
    weights = next(iter(sorted((repo / "results/store/train").glob("*/weights.pt"))))
    weights.write_bytes(weights.read_bytes()[:1000])
    (repo / "results/tables/table5.csv").write_text("strategy,mI\npfsms,1.0\n")
    # the truncated files are newer than what was made from them, so Snakemake reruns those
    # jobs: each refuses its input instead of publishing a table made from it
    table4 = (repo / "results/tables/table4.csv").read_bytes()
    r = smk(repo, "all", configs=["config/smoke.yaml"])
    assert r.returncode != 0
    assert f"{cell.relative_to(repo).as_posix()} is not the file its record lists" in output(r)
    assert (repo / "results/tables/table4.csv").read_bytes() == table4
    r = subprocess.run(swarmcore, cwd=repo, capture_output=True, text=True)
    assert r.returncode == 1, r.stdout + r.stderr
    for f in (cell, weights, repo / "results/tables/table5.csv"):
        assert f"differs: {f.relative_to(repo).as_posix()}" in r.stdout
    r = subprocess.run([*swarmcore, "--repair"], cwd=repo, capture_output=True, text=True)
    assert "removed:" in r.stdout and not cell.exists() and not weights.exists()
    r = smk(repo, "all", configs=["config/smoke.yaml"])
    assert r.returncode == 0, output(r)[-3000:]
    r = subprocess.run(swarmcore, cwd=repo, capture_output=True, text=True)
    assert r.returncode == 0 and "all match their records" in r.stdout, r.stdout
    for name, content in built["second"].items():
        if name.startswith(("results/tables/", "results/figures/")) and "provenance" not in name:
            assert (repo / name).read_bytes() == content, name


def test_deleted_artefacts_are_rebuilt_by_a_plain_run(built, tmp_path):
    """A deleted weights file behind existing cells, a deleted cell behind an existing table
    and a whole folder: `snakemake all` rebuilds them (before, it found nothing to do), the
    jobs made from them rerun, and every table and figure comes back byte for byte."""
    import json

    repo = tmp_path / "repo"
    shutil.copytree(built["repo"], repo, symlinks=True)
    store = repo / "results/store"

    def net_type(folder: Path) -> str:
        return json.loads((folder / "provenance.json").read_text())["params"]["net_type"]

    selected = yaml.safe_load((REPO / "config/config.yaml").read_text())["select"]
    other = next(f for f in sorted((store / "train").iterdir()) if net_type(f) != selected)
    weights = other / "weights.pt"
    cell = sorted((store / "cell").glob("*/episodes.csv"))[0]
    slopes = sorted((store / "slopes").iterdir())[0]
    before = {f: f.read_bytes() for f in (weights, cell, slopes / "slopes.csv")}
    weights.unlink()
    cell.unlink()
    shutil.rmtree(slopes)
    counts = job_counts(smk(repo, "-n", "all", configs=["config/smoke.yaml"]))
    assert counts.get("train") == 1 and counts.get("slopes", 0) >= 1, counts
    r = smk(repo, "all", configs=["config/smoke.yaml"])
    assert r.returncode == 0, output(r)[-3000:]
    for f, content in before.items():
        assert f.read_bytes() == content, f
    for name, content in built["second"].items():
        if name.startswith(("results/tables/", "results/figures/")) and "provenance" not in name:
            assert (repo / name).read_bytes() == content, name
    assert job_counts(smk(repo, "-n", "all", configs=["config/smoke.yaml"])) == {}


def test_changing_the_population_list_reruns_only_population_sweeps(built, tmp_path):
    override = tmp_path / "pop.yaml"
    override.write_text("sweeps:\n  population: [50, 75]\n")  # smoke: [50, 100]
    counts = job_counts(
        smk(built["repo"], "-n", "all", configs=["config/smoke.yaml", str(override)])
    )
    # one new population, with and without obstacles, per strategy; Table 4 and Fig. 9's table;
    # the change that Fig. 9's obstacles cause; Figs. 6, 7, 9; Table 4 and that change in
    # Markdown; the verdict against the reference build, which compares the tables; the
    # report, which shows them all
    assert counts == {
        "verdict": 1,
        "cell": 2 * len(SMOKE["strategies"]),
        "sweep_table": 2,
        "obstacle_effect": 1,
        "publish_table": 3,
        "sweep_figure": 3,
        "publish_figure": 3,
        "markdown": 2,
        "publish_markdown": 2,
        "report_notebook": 1,
        "publish_report": 1,
        "all": 1,
    }


def test_the_obstacle_count_target_beyond_the_paper_builds_alone(built, tmp_path):
    repo = built["repo"]
    override = tmp_path / "counts.yaml"
    override.write_text("sweeps:\n  obstacle_count: [100, 300]\n")
    configs = ["config/smoke.yaml", str(override)]
    # the obstacle-free twins and the 100-obstacle cell are those `all` built (50 robots, 10
    # targets); only 300 obstacles is new, per strategy
    counts = job_counts(smk(repo, "-n", "obstacle_count", configs=configs))
    assert counts == {
        "cell": len(SMOKE["strategies"]),
        "sweep_table": 1,
        "obstacle_effect": 1,
        "effect_figure": 1,
        "markdown": 1,
        "publish_table": 2,
        "publish_markdown": 1,
        "publish_figure": 1,
        "obstacle_count": 1,
    }
    r = smk(repo, "obstacle_count", configs=configs)
    assert r.returncode == 0, output(r)[-3000:]
    effect = (repo / "results/tables/obstacle_count_effect.csv").read_text().splitlines()
    assert effect[0].startswith("strategy,setting,value,") and len(effect) == 1 + 2 * len(
        SMOKE["strategies"]
    )
    assert (repo / "results/figures/obstacle_count.pdf").is_file()
    md = (repo / "results/tables/obstacle_count_effect.md").read_text()
    assert "| 300 | " in md and "mean" not in md  # no mean over obstacle counts
    assert job_counts(smk(repo, "-n", "all", configs=configs)) == {}  # nor in the report


def test_the_heldout_target_beyond_the_paper_runs_table4s_populations_on_other_maps(built):
    repo, configs = built["repo"], ["config/smoke.yaml"]
    # of heldout.strategies only those the smoke configures (pfsms), at both populations; no
    # rank-sum tests without RNS or RNSE
    counts = job_counts(smk(repo, "-n", "heldout", configs=configs))
    assert counts == {
        "cell": len(SMOKE["sweeps"]["population"]),
        "sweep_table": 1,
        "sweep_figure": 1,
        "markdown": 1,
        "publish_table": 1,
        "publish_markdown": 1,
        "publish_figure": 1,
        "heldout": 1,
    }
    r = smk(repo, "heldout", configs=configs)
    assert r.returncode == 0, output(r)[-3000:]
    held = pd.read_csv(repo / "results/tables/heldout.csv").set_index(["strategy", "value"])
    table4 = pd.read_csv(repo / "results/tables/table4.csv").set_index(["strategy", "value"])
    assert list(held.index) == list(table4.index)
    # the same worlds on other maps: no population gives Table 4's episodes again
    assert (held["mI"] != table4["mI"]).all()
    assert (repo / "results/figures/heldout.png").is_file()
    md = (repo / "results/tables/heldout.md").read_text()
    assert "held-out maps" in md and "the paper's" not in md  # no paper's values to compare
    assert "Ours (the paper's, difference in %)" in (repo / "results/tables/table4.md").read_text()
    assert job_counts(smk(repo, "-n", "all", configs=configs)) == {}


def test_the_obstacle_rule_targets_beyond_the_paper_build_alone(built, tmp_path):
    repo = built["repo"]
    override = tmp_path / "rule.yaml"
    override.write_text("sweeps:\n  obstacle_push: [1.5, 4]\n  obstacle_lookahead: [1, 3]\n")
    configs = ["config/smoke.yaml", str(override)]
    # the default push's and look-ahead's cells and their twins are Fig. 9's and Table 4's,
    # which `all` built; only the push of 4 and the look-ahead of 3 are new, per strategy
    targets = ("obstacle_push", "obstacle_lookahead")
    counts = job_counts(smk(repo, "-n", *targets, configs=configs))
    assert counts == {
        "cell": 2 * len(SMOKE["strategies"]),
        "sweep_table": 2,
        "obstacle_effect": 2,
        "effect_figure": 2,
        "markdown": 2,
        "publish_table": 4,
        "publish_markdown": 2,
        "publish_figure": 2,
        "obstacle_push": 1,
        "obstacle_lookahead": 1,
    }
    r = smk(repo, *targets, configs=configs)
    assert r.returncode == 0, output(r)[-3000:]
    fig9 = pd.read_csv(repo / "results/tables/fig9_effect.csv")
    at50 = fig9[fig9["robots"] == 50].set_index("strategy")["diff"].to_dict()
    for target, default, other in (("obstacle_push", 1.5, 4.0), ("obstacle_lookahead", 1.0, 3.0)):
        effect = pd.read_csv(repo / f"results/tables/{target}_effect.csv")
        assert sorted(effect["value"].unique()) == [default, other]
        assert len(effect) == 2 * len(SMOKE["strategies"])
        rows = effect[effect["value"] == default].set_index("strategy")["diff"]
        assert rows.to_dict() == at50  # the same cells, the same pairs
        assert (repo / f"results/figures/{target}.png").is_file()
        md = (repo / f"results/tables/{target}_effect.md").read_text()
        assert f"| {other:g} | " in md and "mean" not in md
    assert job_counts(smk(repo, "-n", "all", configs=configs)) == {}


def test_the_dagger_target_beyond_the_paper_builds_on_rns_and_rnsd_joins_the_sweeps(
    built, tmp_path
):
    repo = built["repo"]
    configs = ["config/smoke.yaml"]
    # RNS and the data set are those `all` built: the DAgger run and its figure only
    counts = job_counts(smk(repo, "-n", "dagger", configs=configs))
    assert counts == {
        "dagger_run": 1, "dagger_figure": 1, "publish_table": 1, "publish_figure": 1,
        "dagger": 1,
    }  # fmt: skip
    r = smk(repo, "dagger", configs=configs)
    assert r.returncode == 0, output(r)[-3000:]
    rounds = pd.read_csv(repo / "results/tables/dagger.csv")
    assert list(rounds["network"]) == list(range(SMOKE["dagger"]["rounds"] + 1))
    assert (repo / "results/figures/dagger.png").is_file()
    assert job_counts(smk(repo, "-n", "all", configs=configs)) == {}  # nor in the report
    # with rnsd among the strategies its cells read the run just made, which stays
    with_rnsd = tmp_path / "rnsd.yaml"
    with_rnsd.write_text("strategies: [pfsms, rnsd]\n")
    counts = job_counts(smk(repo, "-n", "table4", configs=[*configs, str(with_rnsd)]))
    assert "dagger_run" not in counts and counts["cell"] == len(SMOKE["sweeps"]["population"])
    # built in a copy (the other tests read `built` as the smoke config left it): RNSD's
    # column in Table 4, its rank-sum tests, and DAgger's rounds drawn in the report
    copy = tmp_path / "with_rnsd"
    shutil.copytree(repo, copy, symlinks=True)
    r = smk(copy, "table4", "report", configs=[*configs, str(with_rnsd)])
    assert r.returncode == 0, output(r)[-3000:]
    table4 = pd.read_csv(copy / "results/tables/table4.csv")
    assert set(table4["strategy"]) == {"pfsms", "rnsd"}
    tests = pd.read_csv(copy / "results/tables/wilcoxon_population.csv")
    assert set(tests["strategy"]) == {"rnsd"} and set(tests["other"]) == {"pfsms"}
    report = (copy / "results/report/index.html").read_text()
    assert "beyond the paper: dagger" in report


def test_an_unrelated_key_reruns_nothing(built, tmp_path):
    repo = built["repo"]
    assert (
        job_counts(smk(repo, "-n", "all", "--config", "workers=2", configs=["config/smoke.yaml"]))
        == {}
    )
    override = tmp_path / "collect.yaml"
    override.write_text("sweeps:\n  collect: [1, 10, 30]\n")  # smoke: [1, 10]
    configs = ["config/smoke.yaml", str(override)]
    assert job_counts(smk(repo, "-n", "table4", "fig6", "fig7", configs=configs)) == {}
    assert job_counts(smk(repo, "-n", "fig13", configs=configs))["cell"] == len(SMOKE["strategies"])


def insert_into_function(path: Path, function: str, line: str) -> None:
    """Add ``line`` as the first statement after the docstring of a top-level ``function``."""
    text = path.read_text()
    node = next(
        n for n in ast.parse(text).body if isinstance(n, ast.FunctionDef) and n.name == function
    )
    first = node.body[0]
    after = first.end_lineno if isinstance(first, ast.Expr) else first.lineno - 1
    indent = " " * first.col_offset
    lines = text.splitlines(keepends=True)
    lines.insert(after, f"{indent}{line}\n")
    path.write_text("".join(lines))


def test_editing_the_simulator_reruns_the_simulations_only(built):
    repo = built["repo"]
    engine = repo / "src/swarmcore/engine.py"
    original = engine.read_text()
    fp_before = codeprint.CodeFingerprinter(repo / "src").fingerprint(["swarmcore.cells:run_cell"])
    try:
        # a docstring or comment is not a code change
        engine.write_text(
            original.replace('"""The engine', '"""The (edited) engine', 1) + "# a comment\n"
        )
        assert job_counts(smk(repo, "-n", "all", configs=["config/smoke.yaml"])) == {}
        # a statement is: in the batch runner every simulation goes through (the cells, the
        # data set's recorder, the evolution's fitness)
        engine.write_text(original)
        insert_into_function(engine, "run_batch", "_edited = True")
        fp_after = codeprint.CodeFingerprinter(repo / "src").fingerprint(
            ["swarmcore.cells:run_cell"]
        )
        assert fp_after != fp_before
        counts = job_counts(smk(repo, "-n", "all", configs=["config/smoke.yaml"]))
    finally:
        engine.write_text(original)
    # every simulation: the sweeps' distinct cells, Table 3's evaluations, and the data set
    # (PFSMS episodes) with everything trained on it
    networks = len(SMOKE["train"]["types"]) * SMOKE["train"]["networks"]
    assert counts["cell"] == 6 * len(SMOKE["strategies"]) + networks
    assert counts["dataset"] == 1 and counts["train"] == networks
    assert counts["evolve"] == len(SMOKE["evolve"]["optimisers"])
    assert counts["sweep_table"] == 4 and counts["slopes"] == 2
    assert "world_figure" not in counts  # Figs. 2 and 8 do not run the engine
    assert job_counts(smk(repo, "-n", "all", configs=["config/smoke.yaml"])) == {}


def test_editing_a_plot_reruns_the_plots_only(built):
    repo = built["repo"]
    plots = repo / "src/swarmcore/plots.py"
    original = plots.read_text()
    try:
        insert_into_function(plots, "slope_figure", "_edited = True")
        counts = job_counts(smk(repo, "-n", "all", configs=["config/smoke.yaml"]))
    finally:
        plots.write_text(original)
    # Figs. 12 and 15, and the report that shows them
    assert counts == {
        "slope_figure": 2,
        "publish_figure": 2,
        "report_notebook": 1,
        "publish_report": 1,
        "all": 1,
    }


# -- formatting and lint ----------------------------------------------------------------------


def test_snakefmt_clean():
    snakefmt = Path(sys.executable).with_name("snakefmt")
    r = subprocess.run(
        [str(snakefmt), "--check", "Snakefile", "workflow"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, output(r)


def test_lint_reports_only_the_accepted_warning(fresh):
    r = smk(fresh, "--lint")
    titles = set(re.findall(r"^\s+\* (.+?):$", output(r), flags=re.M))
    assert titles <= {"Specify a conda environment or container for each rule."}, titles
