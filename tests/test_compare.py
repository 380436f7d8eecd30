"""verify: a build's tables against the reference build's, cell by cell (swarmcore.compare)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from swarmcore.compare import comparable_config, compare_table, verify, write_reference

ROWS = pd.DataFrame(
    {
        "strategy": ["pfsms", "rns"], "setting": ["population", "population"], "value": [50, 50],
        "episodes": [1000, 1000], "mI": [153.016, 163.822], "dI": [40.0, 50.0],
        "paper_mI": [152.3, 161.1],
    }
)  # fmt: skip


def _with(**cells: float) -> pd.DataFrame:
    df = ROWS.copy()
    for key, v in cells.items():
        row, col = key.split("__")
        df.loc[int(row), col] = v
    return df


def test_identical_tables_have_no_differing_cell():
    assert compare_table("table4", ROWS, ROWS.copy()) == []


def test_an_mi_difference_comes_with_its_standard_error_and_test():
    # 163.822 against 163.0 with dI 50 on 1000 episodes each: se = 50 * sqrt(2/1000)
    cells = compare_table("table4", _with(**{"1__mI": 163.0}), ROWS)
    (c,) = cells
    assert (c["row"], c["column"]) == ("rns/population/50", "mI")
    assert c["difference"] == pytest.approx(163.0 - 163.822)
    assert c["se"] == pytest.approx(50.0 * math.sqrt(2 / 1000))
    z = (163.0 - 163.822) / c["se"]
    assert c["p"] == pytest.approx(math.erfc(abs(z) / math.sqrt(2)))
    assert 0.5 < c["p"] < 0.8


def test_a_cells_clustered_standard_error_is_used_where_the_table_has_one():
    # se_mI (clustered by map) 4.0 and 3.0: se of the difference 5.0, not dI's 50*sqrt(2/1000)
    ref = ROWS.assign(se_mI=[4.0, 3.0], mI_low=[145.0, 157.8], mI_high=[161.0, 169.8])
    ours = ref.copy()
    ours.loc[1, ["mI", "se_mI", "mI_low", "mI_high"]] = [173.0, 4.0, 165.0, 181.0]
    cells = {c["column"]: c for c in compare_table("table4", ours, ref)}
    assert cells["mI"]["se"] == pytest.approx(5.0)
    assert cells["mI"]["p"] == pytest.approx(math.erfc((173.0 - 163.822) / 5.0 / math.sqrt(2)))
    # Its interval and error move with it: listed, not judged on their own.
    for col in ("se_mI", "mI_low", "mI_high"):
        assert cells[col]["note"].startswith("follows") and math.isnan(cells[col]["p"])


def test_a_slope_is_tested_with_its_standard_error_and_its_paper_gap_follows_it():
    ref = pd.DataFrame({"strategy": ["pfsms"], "slope": [4.0], "slope_se": [1.2],
                        "paper_slope": [3.1], "diff": [0.9], "rel": [29.0]})  # fmt: skip
    ours = ref.assign(slope=[4.3], diff=[1.2], rel=[38.7])
    cells = {c["column"]: c for c in compare_table("fig12", ours, ref)}
    assert cells["slope"]["se"] == pytest.approx(1.2 * math.sqrt(2))
    assert cells["diff"]["note"].startswith("follows")
    assert cells["rel"]["note"].startswith("follows")


def test_a_row_count_or_column_change_is_one_finding():
    (c,) = compare_table("t", ROWS.iloc[:1], ROWS)
    assert c["note"] == "columns or rows differ"


def _reference(tmp_path, config):
    ref = tmp_path / "reference"
    ref.mkdir()
    ROWS.to_csv(ref / "table4.csv", index=False)
    manifest = {"commit": "abc1234", "host": "AMD EPYC, family 26, AVX-512", "made": "x",
                "config": comparable_config(config)}  # fmt: skip
    (ref / "manifest.json").write_text(json.dumps(manifest))
    return [ref / "table4.csv", ref / "manifest.json"]


@pytest.mark.parametrize(
    ("ours", "verdict"),
    [
        (ROWS, "identical"),
        (_with(**{"1__mI": 163.5}), "within noise"),  # p ~ 0.9
        (_with(**{"1__mI": 175.0}), "differs"),  # z ~ 5
        (_with(**{"0__episodes": 999}), "within noise"),  # 0.1% off
        (_with(**{"0__episodes": 500}), "differs"),
        (_with(**{"0__strategy": "PFSMS"}), "differs"),
        (_with(**{"1__paper_mI": 170.0}), "within noise"),  # follows the paper's values
    ],
)
def test_the_verdict_of_a_table(tmp_path, ours, verdict):
    config = {"seed": 0, "workers": 1, "train": {"threads": 1, "group": "network", "networks": 2}}
    ref = _reference(tmp_path, config)
    ours.to_csv(tmp_path / "ours.csv", index=False)
    out = verify([tmp_path / "ours.csv"], ["table4"], ref, comparable_config(config),
                 tmp_path / "v.csv", tmp_path / "v.md")  # fmt: skip
    assert out == {"table4": verdict}
    assert f"| table4 | {verdict} |" in (tmp_path / "v.md").read_text()
    assert len(pd.read_csv(tmp_path / "v.csv")) == (0 if verdict == "identical" else 1)


def test_schedule_keys_do_not_make_a_config_another(tmp_path):
    config = {"seed": 0, "workers": 1, "train": {"threads": 1, "group": "network", "networks": 2}}
    ref = _reference(tmp_path, config)
    ROWS.to_csv(tmp_path / "ours.csv", index=False)
    args = ([tmp_path / "ours.csv"], ["table4"], ref)
    outs = (tmp_path / "v.csv", tmp_path / "v.md")
    scheduled = {"seed": 0, "workers": 2, "train": {"threads": 4, "group": "all", "networks": 2}}
    assert verify(*args, comparable_config(scheduled), *outs) == {"table4": "identical"}
    other = {"seed": 0, "workers": 1, "train": {"threads": 1, "group": "network", "networks": 3}}
    verdict = verify(*args, comparable_config(other), *outs)
    assert verdict == {"table4": "not comparable (another config)"}
    assert "nothing is compared" in (tmp_path / "v.md").read_text()
    # no reference at all: said, not an error
    assert verify(*args[:2], [], comparable_config(config), *outs) == {
        "table4": "not comparable (another config)"
    }


def test_the_race_settings_make_a_config_another_only_under_the_raced_protocol(tmp_path):
    config = {"seed": 0, "evolve": {"protocol": "fixed", "race": {"challengers": 3, "blocks": 10}}}
    ref = _reference(tmp_path, config)
    ROWS.to_csv(tmp_path / "ours.csv", index=False)
    args = ([tmp_path / "ours.csv"], ["table4"], ref)
    outs = (tmp_path / "v.csv", tmp_path / "v.md")
    unused = {"seed": 0, "evolve": {"protocol": "fixed", "race": {"challengers": 1, "blocks": 2}}}
    assert verify(*args, comparable_config(unused), *outs) == {"table4": "identical"}
    # under the raced protocol the same change is another config
    raced = {"seed": 0, "evolve": {"protocol": "raced", "race": {"challengers": 3, "blocks": 10}}}
    (tmp_path / "raced").mkdir()
    args = ([tmp_path / "ours.csv"], ["table4"], _reference(tmp_path / "raced", raced))
    assert verify(*args, comparable_config(raced), *outs) == {"table4": "identical"}
    other = {"seed": 0, "evolve": {"protocol": "raced", "race": {"challengers": 1, "blocks": 2}}}
    assert verify(*args, comparable_config(other), *outs) == {
        "table4": "not comparable (another config)"
    }


def test_a_stage_beyond_the_paper_changes_the_config_only_through_its_strategy(tmp_path):
    config = {"seed": 0, "strategies": ["pfsms", "rns"], "dagger": {"rounds": 2}}
    ref = _reference(tmp_path, config)
    ROWS.to_csv(tmp_path / "ours.csv", index=False)
    args = ([tmp_path / "ours.csv"], ["table4"], ref)
    outs = (tmp_path / "v.csv", tmp_path / "v.md")
    other_rounds = {**config, "dagger": {"rounds": 5}}
    assert verify(*args, comparable_config(other_rounds), *outs) == {"table4": "identical"}
    with_rnsd = {**config, "strategies": ["pfsms", "rns", "rnsd"]}
    assert verify(*args, comparable_config(with_rnsd), *outs) == {
        "table4": "not comparable (another config)"
    }


def test_the_verdict_names_a_table_remade_after_the_reference_build(tmp_path):
    config = {"seed": 0}
    ref = _reference(tmp_path, config)
    manifest = json.loads(ref[1].read_text())
    ref[1].write_text(json.dumps({**manifest, "remade": {"table4": "def5678 (rerun)"}}))
    ROWS.to_csv(tmp_path / "ours.csv", index=False)
    verify([tmp_path / "ours.csv"], ["table4"], ref, comparable_config(config),
           tmp_path / "v.csv", tmp_path / "v.md")  # fmt: skip
    first = (tmp_path / "v.md").read_text().splitlines()[0]
    assert first == (
        "Reference: the build of abc1234 on AMD EPYC, family 26, AVX-512; "
        "table4 remade at def5678 (rerun)."
    )


def test_the_committed_reference_is_the_default_configs():
    """``verify`` compares a default build only if the reference was made with the default
    config as it is now: a changed default needs a new reference build (docs/reproducibility.md)."""
    from swarmcore.compare import REFERENCE
    from swarmcore.plan.planner import plan

    root = Path(__file__).resolve().parents[1]
    config = yaml.safe_load((root / "config" / "config.yaml").read_text())
    manifest = json.loads((root / REFERENCE / "manifest.json").read_text())
    assert plan(config).verify.params["config"] == manifest["config"]


def test_write_reference_copies_the_named_tables_and_records_the_config(tmp_path):
    (tmp_path / "results" / "tables").mkdir(parents=True)
    ROWS.to_csv(tmp_path / "results" / "tables" / "table4.csv", index=False)
    ROWS.to_csv(tmp_path / "results" / "tables" / "beyond.csv", index=False)
    out = write_reference(tmp_path / "results", {"workers": 2, "seed": 0}, ["table4"], "abc",
                          tmp_path / "ref")  # fmt: skip
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json", "table4.csv"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"] == {"seed": 0} and manifest["commit"] == "abc"
