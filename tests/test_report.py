"""The report: its claims (swarmcore.report.claims) on hand-made tables, the scale it is
judged at, and the real notebook rendered to HTML on hand-made inputs (banner, verdicts,
headed tables, links that survive a move)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
import yaml
from conftest import REPO

from swarmcore.report import claims

TABLE3_COLUMNS = ["network", "vali_error", "mI", "dI", "episodes"]


def table3(tmp_path, rows: list[tuple]) -> dict[str, str]:
    path = tmp_path / "table3.csv"
    pd.DataFrame(rows, columns=TABLE3_COLUMNS).to_csv(path, index=False)
    return {"table3": str(path)}


def verdicts(tables: dict[str, str]) -> dict[str, object]:
    df = claims(tables)
    return dict(zip(df["claim"], df["reproduced"], strict=True))


def test_sae_claim_per_activation_with_the_episode_noise_as_tolerance(tmp_path):
    # ReLU: SAE has the higher validation error -> not reproduced, whatever the mI.
    # SeLU: SAE lowers it and is 1.0 faster, within two standard errors of the difference
    # (sqrt(2 * 50**2 / 2000) = 1.58) -> reproduced.
    got = verdicts(
        table3(
            tmp_path,
            [
                ("ReLU_SAE", 0.0041, 180.0, 40.0, 2000),
                ("ReLU_NoSAE", 0.0039, 170.0, 40.0, 2000),
                ("SeLU_SAE", 0.0038, 215.0, 50.0, 2000),
                ("SeLU_NoSAE", 0.0052, 216.0, 50.0, 2000),
            ],
        )
    )
    assert got["SAE lowers the validation error but not mI (ReLU, Table 3)"] is False
    assert got["SAE lowers the validation error but not mI (SeLU, Table 3)"] is True
    # ReLU_NoSAE 170 against SeLU_NoSAE 216 (+27%) do not simulate alike
    assert got["ReLU_NoSAE and SeLU_NoSAE simulate alike (Table 3)"] is False


def test_sae_claim_fails_when_pre_training_clearly_speeds_the_search(tmp_path):
    # 4.0 faster against a standard error of 1.58: SAE does lower mI -> not reproduced
    got = verdicts(
        table3(
            tmp_path,
            [("SeLU_SAE", 0.0038, 212.0, 50.0, 2000), ("SeLU_NoSAE", 0.0052, 216.0, 50.0, 2000)],
        )
    )
    assert got["SAE lowers the validation error but not mI (SeLU, Table 3)"] is False
    assert not any("ReLU" in c for c in got)  # a type pair missing from the table: no claim


def test_sae_claim_without_episode_counts_compares_the_means(tmp_path):
    path = tmp_path / "table3.csv"
    pd.DataFrame(
        [("ReLU_SAE", 0.0038, 169.0, 40.0), ("ReLU_NoSAE", 0.0039, 170.0, 40.0)],
        columns=TABLE3_COLUMNS[:-1],
    ).to_csv(path, index=False)
    got = verdicts({"table3": str(path)})
    assert got["SAE lowers the validation error but not mI (ReLU, Table 3)"] is False


def effect(tmp_path, rows: list[tuple]) -> dict[str, str]:
    """A hand-made Fig. 9 effect table: (strategy, population, rel, rel_se) per row."""
    path = tmp_path / "fig9_effect.csv"
    frame = pd.DataFrame(rows, columns=["strategy", "value", "rel", "rel_se"])
    frame.to_csv(path, index=False)
    return {"fig9_effect": str(path)}


OBSTACLES = "With 100 obstacles, mI a little above the obstacle-free value (Fig. 9 against "
OBSTACLES += "Table 4, every population)"


def test_obstacle_claim_needs_every_strategy_above_zero_beyond_its_interval(tmp_path):
    # PFSMS: mean of +0.5 and +0.3 = +0.4, half-width 1.96 * hypot(0.1, 0.1) / 2 = 0.139
    above = [("pfsms", 25, 0.5, 0.1), ("pfsms", 50, 0.3, 0.1)]
    assert verdicts(effect(tmp_path, above))[OBSTACLES] is True
    # RPSO: +0.4 on average too, but with a half-width of 1.96 * hypot(0.5, 0.5) / 2 = 0.69
    # the interval holds 0
    noisy = effect(tmp_path, above + [("rpso", 25, 0.5, 0.5), ("rpso", 50, 0.3, 0.5)])
    assert verdicts(noisy)[OBSTACLES] is False
    ours = claims(noisy).set_index("claim").loc[OBSTACLES, "ours"]
    assert ours == "RPSO +0.40% [-0.29, +1.09]; PFSMS +0.40% [+0.26, +0.54]"


def test_the_report_html_is_byte_identical_across_rebuilds(tmp_path):
    """papermill's injected cell gets a random id; the report must not carry it."""
    import nbformat

    from swarmcore.report import build

    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "language": "python",
        "display_name": "Python 3",
    }
    nb.metadata["language_info"] = {"name": "python"}
    nb.cells = [
        nbformat.v4.new_code_cell("x = 1", metadata={"tags": ["parameters"]}),
        nbformat.v4.new_code_cell("print(x * 2)"),
    ]
    for i, cell in enumerate(nb.cells):
        cell["id"] = f"c{i}"
    src = tmp_path / "nb.ipynb"
    nbformat.write(nb, src)
    pages = []
    for k in range(2):
        build(src, {"x": 21}, tmp_path / f"run{k}.ipynb", tmp_path / f"run{k}.html")
        pages.append((tmp_path / f"run{k}.html").read_bytes())
    assert b"42" in pages[0] and b"injected-parameters" in pages[0]
    assert pages[0] == pages[1]


# -- the scale, the claims' verdicts and the tables as the report shows them ----------------


def load_config(*names: str) -> dict:
    """config.yaml updated by the given configs, nested keys merged as Snakemake does."""
    from swarmcore.plan.reference import merge_overlay

    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    for n in names:
        merge_overlay(cfg, yaml.safe_load((REPO / "config" / n).read_text()) or {})
    return cfg


def test_the_smoke_config_is_below_the_default_scale_and_the_paper_config_is_not():
    from swarmcore.plan.scale import below_default, scale_note

    default = load_config()
    smoke = below_default(load_config("smoke.yaml"), default)
    assert "episodes per sweep cell: 20 (default 1,000)" in smoke
    assert "strategies: pfsms (default pfsms, rpso, arpso, iges, tfs, rns, rnse)" in smoke
    assert any(s.startswith("population settings: 50, 100") for s in smoke)
    assert below_default(default, default) == []
    assert below_default(load_config("paper.yaml"), default) == []  # more is never below
    assert scale_note([]) == ""
    assert "not comparable with the paper" in scale_note(smoke)


def test_the_scale_counts_episodes_and_reads_lists_given_on_the_command_line():
    from swarmcore.plan.scale import below_default

    default = load_config()
    # 20 maps x 50 runs is the default's 1000 episodes a cell
    assert below_default({**default, "maps": 20, "runs_per_map": 50}, default) == []
    assert below_default({**default, "maps": 10}, default) == [
        "episodes per sweep cell: 250 (default 1,000)"
    ]
    # --config sweeps gives strings: the same settings are the same scale
    as_text = {k: [str(v) for v in vs] for k, vs in default["sweeps"].items()}
    assert below_default({**default, "sweeps": as_text}, default) == []
    fewer = {**default, "strategies": ["pfsms", "rpso"]}
    assert below_default(fewer, default) == [
        "strategies: pfsms, rpso (default pfsms, rpso, arpso, iges, tfs, rns, rnse)"
    ]


def test_below_the_default_scale_no_claim_gets_a_verdict(tmp_path):
    from swarmcore.report import claim_table

    c = claims(table3(tmp_path, [("ReLU_SAE", 0.0038, 169.0, 40.0, 2000),
                                 ("ReLU_NoSAE", 0.0039, 170.0, 40.0, 2000)]))  # fmt: skip
    judged = claim_table(c, judged=True)
    assert list(judged.columns) == ["claim", "paper", "ours", "verdict"]
    assert set(judged["verdict"]) <= {"reproduced", "not reproduced", "not measured"}
    shown = claim_table(c, judged=False)
    assert list(shown.columns) == ["claim", "paper", "ours"]
    assert not shown.apply(lambda col: col.str.contains("reproduced")).any().any()


def test_html_tables_head_every_column_and_have_no_index():
    from swarmcore.report import html_table

    df = pd.DataFrame({"network": ["a/0", "b/1"], "mI": [150.25, float("nan")]}, index=[7, 9])
    page = html_table(df, "t")
    tables = parse_tables(page)
    assert tables == [(["network", "mI"], [["a/0", "150.25"], ["b/1", ""]])]
    assert 'id="t"' in page and ">7<" not in page  # no index column
    assert '<td style="text-align: right">150.25' in page  # numbers right, text left
    with pytest.raises(ValueError, match="no heading"):
        html_table(pd.DataFrame({"": [1], "x": [2]}))


def test_stage_summaries_become_tables(tmp_path):
    from swarmcore.report import stage_tables

    extra = stage_summaries(tmp_path)
    (c1, t1), (c2, t2) = stage_tables(extra)
    assert "RNS is the ReLU_NoSAE network" in c1 and "seed 1" in c1
    assert list(t1["network"]) == ["ReLU_NoSAE/0", "ReLU_NoSAE/1"]
    assert list(t1["chosen as RNS"]) == ["no", "yes"] and list(t1["dI"]) == [30.1, 28.9]
    assert "Stage 2" in c2
    assert list(t2["optimiser"]) == ["gfwa", "sep-cma"]  # one row per optimiser
    assert "mI on fresh maps, end" in t2.columns and "message" not in t2.columns


def test_readme_links_into_the_repository_become_paths():
    from swarmcore.report import readme_section

    text = (
        "# t\n\n## How we differ from the paper\n\nSee [docs/world.md](docs/world.md), "
        "[the design](docs/design.md#s5), [the paper](https://doi.org/x) and [above](#t).\n"
        "![a figure](docs/img/fig6.png)\n\n## Next\n\nnot shown\n"
    )
    got = readme_section(text, "How we differ from the paper")
    assert got.startswith("## How we differ from the paper") and "not shown" not in got
    assert "See `docs/world.md`, the design (`docs/design.md#s5`)" in got
    assert "[the paper](https://doi.org/x)" in got and "[above](#t)" in got
    assert "a figure (`docs/img/fig6.png`)" in got and "](docs/" not in got


# -- the report notebook itself, at two scales --------------------------------------------


def parse_tables(page: str) -> list[tuple[list[str], list[list[str]]]]:
    """Every table of an HTML page: its header cells and its body rows (th in a body row
    would be an index column, so it is kept as a cell marked ``<th>``)."""
    from html.parser import HTMLParser

    class Tables(HTMLParser):
        def __init__(self) -> None:
            super().__init__()
            self.tables: list[tuple[list[str], list[list[str]]]] = []
            self.part, self.cell = "", None

        def handle_starttag(self, tag, attrs):
            if tag == "table":
                self.tables.append(([], []))
            elif tag in ("thead", "tbody"):
                self.part = tag
            elif tag == "tr" and self.part == "tbody":
                self.tables[-1][1].append([])
            elif tag in ("th", "td"):
                self.cell = "<th>" if tag == "th" and self.part == "tbody" else ""

        def handle_data(self, data):
            if self.cell is not None:
                self.cell += data

        def handle_endtag(self, tag):
            if tag in ("th", "td") and self.cell is not None:
                text = self.cell.strip()
                head, body = self.tables[-1]
                (head if self.part == "thead" else body[-1]).append(text)
                self.cell = None

    p = Tables()
    p.feed(page)
    return p.tables


def stage_summaries(tmp_path) -> dict[str, str]:
    select = {
        "network": "ReLU_NoSAE", "chosen_seed": 1, "chosen_mI": 168.04, "source": "w.pt",
        "candidates": [{"seed": 0, "mI": 171.3, "dI": 30.12, "vali_error": 0.00412},
                       {"seed": 1, "mI": 168.04, "dI": 28.94, "vali_error": 0.00398}],
    }  # fmt: skip
    runs = [
        {"optimiser": opt, "evaluations": 241, "generations": 20, "recorded_start": 160.0,
         "recorded_best": best, "fresh_start_mI": 168.0, "fresh_final_mI": 166.0,
         "message": "budget spent"}
        for opt, best in (("gfwa", 151.5), ("sep-cma", 152.5))
    ]  # fmt: skip
    out = {}
    for name, rec in (("select: ReLU_NoSAE", select), ("evolve: gfwa", runs[0]),
                      ("evolve: sep-cma", runs[1])):  # fmt: skip
        path = tmp_path / f"{name.replace(': ', '-')}.json"
        path.write_text(json.dumps(rec))
        out[name] = str(path)
    return out


def report_inputs(tmp_path) -> dict:
    """Parameters of the report notebook, with tiny hand-made files: Table 4, its Markdown,
    Fig. 6 as a PNG, the stage summaries and a README section that links into the repo."""
    from PIL import Image as PILImage

    table4 = tmp_path / "table4.csv"
    pd.DataFrame(
        [("pfsms", 50, 148.0, 148.4, -0.3), ("rpso", 50, 190.0, 185.0, 2.7),
         ("pfsms", 100, 132.0, 132.6, -0.5), ("rpso", 100, 170.0, 171.0, -0.6)],
        columns=["strategy", "value", "mI", "paper_mI", "rel_mI"],
    ).to_csv(table4, index=False)  # fmt: skip
    md = tmp_path / "table4.md"
    md.write_text("Table 4\n\n| population | PFSMS |\n|---|---|\n| 50 | 148.0 |\n")
    png = tmp_path / "fig6.png"
    PILImage.new("RGB", (4, 3), "white").save(png)
    readme = tmp_path / "README.md"
    readme.write_text("## How we differ from the paper\n\nSee [docs/world.md](docs/world.md).\n")
    return {
        "tables": {"table4": str(table4)},
        "markdown": {"table4": str(md)},
        "figures": {"fig6": str(png)},
        "extra": stage_summaries(tmp_path),
        "readme": str(readme),
        "verdict": "",
        "config": {"maps": 4, "runs_per_map": 5, "strategies": ["pfsms", "rpso"], "seed": 0},
    }


def built_report(tmp_path, below: list[str]) -> Path:
    """The real report notebook run on :func:`report_inputs`, published as the workflow
    publishes it: ``<folder>/index.html`` with every linked provenance record beside it."""
    from swarmcore.report import build, provenance_link

    folder = tmp_path / "report"
    params = report_inputs(tmp_path)
    params["provenance"] = {n: provenance_link(n) for n in ("table4", "fig6")}
    params["below_default"] = below
    for link in params["provenance"].values():  # what rule publish_report copies there
        (folder / link).parent.mkdir(parents=True, exist_ok=True)
        (folder / link).write_text("{}")
    nb = REPO / "workflow/notebooks/report.ipynb"
    build(nb, params, tmp_path / "report.ipynb", folder / "index.html")
    return folder / "index.html"


def test_the_report_below_the_default_scale_has_the_banner_and_judges_nothing(tmp_path):
    page = built_report(tmp_path, ["episodes per sweep cell: 20 (default 1,000)"]).read_text()
    assert 'id="below-default-scale"' in page and "not comparable with the paper" in page
    assert "episodes per sweep cell: 20 (default 1,000)" in page
    at = page.index('id="claims"')
    claims_table = page[at : page.index("</table>", at)]
    assert "Ordering at 50 robots" in claims_table
    assert "reproduced" not in claims_table and "verdict" not in claims_table


def test_the_report_at_the_default_scale_judges_the_claims_without_a_banner(tmp_path):
    page = built_report(tmp_path, []).read_text()
    assert "below-default-scale" not in page and "not comparable" not in page
    tables = parse_tables(page)
    head, rows = next(t for t in tables if t[0][:1] == ["claim"])
    assert head == ["claim", "paper", "ours", "verdict"]
    assert {r[-1] for r in rows} <= {"reproduced", "not reproduced", "not measured"}
    assert "reproduced" in {r[-1] for r in rows}  # PFSMS falls as the population grows


def test_the_report_shows_stages_as_tables_and_heads_every_column(tmp_path):
    page = built_report(tmp_path, []).read_text()
    assert "```" not in page and '"candidates"' not in page  # no raw JSON
    tables = parse_tables(page)
    heads = [t[0] for t in tables]
    assert ["network", "validation error", "mI", "dI", "chosen as RNS"] in heads
    assert any(h[:3] == ["optimiser", "generations", "evaluations"] for h in heads)
    for head, rows in tables:
        assert head and all(h for h in head), head  # every column headed
        for row in rows:
            assert len(row) == len(head) and not any(c.startswith("<th>") for c in row), row


def test_the_reports_links_work_after_the_folder_is_moved_or_zipped(tmp_path):
    import re
    import shutil
    import zipfile

    html = built_report(tmp_path, [])
    moved = shutil.copytree(html.parent, tmp_path / "elsewhere" / "copy")
    archive = shutil.make_archive(str(tmp_path / "zipped"), "zip", html.parent)
    with zipfile.ZipFile(archive) as z:
        z.extractall(tmp_path / "unzipped")
    for where in (moved, tmp_path / "unzipped"):
        page = (where / "index.html").read_text()
        links = re.findall(r'(?:href|src)="([^"]+)"', page)
        local = [u for u in links if not re.match(r"[a-z][a-z0-9+.-]*:|#", u)]
        assert "provenance/table4.json" in local and "provenance/fig6.json" in local
        assert all(not Path(u).is_absolute() and ".." not in Path(u).parts for u in local)
        assert all((where / u).is_file() for u in local), local
    assert "docs/world.md" in page and 'href="docs/' not in page  # README's links unlinked
