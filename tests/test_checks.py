"""The workflow's inputs checked when it is parsed (swarmcore.plan.checks): the paper's
values, file by file and line by line, with a message that names both."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from conftest import REPO

from swarmcore.errors import ConfigError
from swarmcore.plan.checks import PAPER_VALUES, check_config, check_paper_values


@pytest.fixture
def values(tmp_path: Path) -> Path:
    shutil.copytree(REPO / PAPER_VALUES, tmp_path / PAPER_VALUES)
    return tmp_path


def _edit(repo: Path, name: str, edit) -> None:
    path = repo / PAPER_VALUES / name
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(edit(lines)))


def test_the_published_values_pass():
    check_paper_values(REPO)


def _row(lines: list[str], start: str) -> int:
    return next(i for i, line in enumerate(lines) if line.startswith(start))


CASES = {
    # a deleted row would leave blank paper columns in Table 4
    "deleted row": (
        "table4.csv",
        lambda ls: [x for x in ls if not x.startswith("pfsms,population,100,")],
        r"table4\.csv: no row for pfsms at population 100",
    ),
    # a duplicated row would duplicate a row of the published table
    "duplicated row": (
        "table5.csv",
        lambda ls: ls + [ls[3]],
        r"table5\.csv, line 58: rpso at targets 10 again \(first on line 4\)",
    ),
    "garbage": (
        "table6.csv",
        lambda ls: ["\x00\x01 not, a, csv\n", "@@@\n"],
        r"table6\.csv, line 1: the header",
    ),
    "empty file": ("fig12.csv", lambda ls: [], r"fig12\.csv, line 1: the header must be"),
    "renamed header": (
        "table4.csv",
        lambda ls: [ls[0].replace("mI", "mean_it"), *ls[1:]],
        r"table4\.csv, line 1: the header must be strategy,setting,value,mI,dI",
    ),
    "non-numeric value": (
        "table4.csv",
        lambda ls: [*ls[:2], ls[2].replace(",295.4,", ",n/a,"), *ls[3:]],
        r"table4\.csv, line 3: mI must be a finite number >= 0, got 'n/a'",
    ),
    "infinite value": (
        "table3.csv",
        lambda ls: [*ls[:1], ls[1].replace("0.23", "inf", 1), *ls[2:]],
        r"table3\.csv, line 2: train_error must be a finite number >= 0, got 'inf'",
    ),
    "unknown strategy": (
        "table6.csv",
        lambda ls: [*ls[:1], ls[1].replace("rpso", "rpos", 1), *ls[2:]],
        r"table6\.csv, line 2: strategy 'rpos' is not one of rpso, arpso",
    ),
    "a setting the paper does not print": (
        "table4.csv",
        lambda ls: [*ls[:1], ls[1].replace(",25,", ",26,", 1), *ls[2:]],
        r"table4\.csv, line 2: value '26' is not one of 25, 50",
    ),
    "a row of another table": (
        "table5.csv",
        lambda ls: [*ls[:1], ls[1].replace("targets", "collect", 1), *ls[2:]],
        r"table5\.csv, line 2: setting 'collect' is not one of targets",
    ),
    "too few fields": (
        "fig15.csv",
        lambda ls: [*ls[:1], "rpso,collect\n", *ls[2:]],
        r"fig15\.csv, line 2: 2 fields, expected 3",
    ),
    "missing slope": (
        "fig12.csv",
        lambda ls: [x for x in ls if not x.startswith("rnse,")],
        r"fig12\.csv: no row for rnse",
    ),
    "network of the wrong activation": (
        "table3.csv",
        lambda ls: [*ls[:1], ls[1].replace(",selu,", ",relu,", 1), *ls[2:]],
        r"table3\.csv, line 2: activation 'relu' is not one of selu",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_bad_file_of_the_papers_values_names_the_file_and_line(values, case):
    name, edit, message = CASES[case]
    _edit(values, name, edit)
    with pytest.raises(ConfigError, match=message) as err:
        check_paper_values(values)
    assert "\n" not in str(err.value) and len(str(err.value)) < 200


def test_a_missing_file_is_named(values):
    (values / PAPER_VALUES / "table5.csv").unlink()
    with pytest.raises(ConfigError, match=r"config/paper_values/table5\.csv: cannot be read"):
        check_paper_values(values)


# -- the config against its schema -----------------------------------------------------------

SCHEMA = REPO / "workflow/schemas/config.schema.yaml"


def _config() -> dict:
    import yaml

    return yaml.safe_load((REPO / "config/config.yaml").read_text())


def test_every_schema_entry_has_a_value():
    """An unquoted comma in a one-line mapping ({..., description: a, b}) ends the
    description there and makes the rest a key without a value: the schema then says less
    than it was written to, silently."""
    empty = []

    def walk(node, path):
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(
            node, list) else ()  # fmt: skip
        for k, v in items:
            if v is None:
                empty.append(".".join(map(str, [*path, k])))
            walk(v, [*path, k])

    walk(yaml.safe_load(SCHEMA.read_text()), [])
    assert empty == []


def test_the_default_config_passes():
    check_config(_config(), SCHEMA)


@pytest.mark.parametrize(
    "edit,message",
    [
        (lambda c: c.update(grid_spacing=float("nan")), r"^grid_spacing: nan is not a finite"),
        (lambda c: c["evolve"].update(amplitude=float("inf")), r"^evolve.amplitude: inf is not"),
        (
            lambda c: c["sweeps"]["obstacle_push"].append(float("-inf")),
            r"^sweeps.obstacle_push.5: -inf",
        ),
        (
            lambda c: c.update(mapz=3),
            r"^the config: Additional properties are not allowed \('mapz'",
        ),
        (lambda c: c["train"].update(networkz=3), r"^train: Additional properties .*'networkz'"),
        (lambda c: c["train"].update(device="gpu"), r"^train.device: 'gpu' is not one of \['cpu'"),
        (lambda c: c["train"].update(group="pair"), r"^train.group: 'pair' is not one of "),
        (
            lambda c: c["evolve"].update(protocol="racing"),
            r"^evolve.protocol: 'racing' is not one of \['fixed', 'resampled', 'raced'\]$",
        ),
        (
            lambda c: c["evolve"]["race"].update(blocks=0),
            r"^evolve.race.blocks: 0 is less than the minimum of 1$",
        ),
        (
            lambda c: c["dagger"].update(mode="scratch"),
            r"^dagger.mode: 'scratch' is not one of \['finetune', 'retrain'\]$",
        ),
        (
            lambda c: c["dagger"]["evaluation"].update(maps=1),
            r"^dagger.evaluation.maps: 1 is less than the minimum of 2$",
        ),
        (lambda c: c.update(maps=0), r"^maps: 0 is less than the minimum of 1$"),
        (lambda c: c.update(seed="zero"), r"^seed: 'zero' is not of type 'integer'$"),
    ],
)
def test_a_bad_config_value_is_one_short_line_naming_the_key(edit, message):
    config = _config()
    edit(config)
    with pytest.raises(ConfigError, match=message) as err:
        check_config(config, SCHEMA)
    assert "\n" not in str(err.value) and len(str(err.value)) <= 200


def test_the_schema_gives_every_strategy_parameter_a_range_its_default_lies_in():
    import yaml

    from swarmcore.strategies import REGISTRY

    props = yaml.safe_load(SCHEMA.read_text())["properties"]["strategy_params"]["properties"]
    config = _config()
    for name, cls in REGISTRY.items():
        if name == "mlp":  # the workflow runs it as rns / rnse, which take no parameters
            assert name not in props
            continue
        assert set(props[name]["properties"]) == set(cls.defaults), name
        check_config({**config, "strategy_params": {name: dict(cls.defaults)}}, SCHEMA)


@pytest.mark.parametrize(
    "params,message",
    [
        ({"pfsms": {"p_ini": 7}}, r"^strategy_params.pfsms.p_ini: 7 is greater than the maximum"),
        ({"arpso": {"alpha": -0.1}}, r"^strategy_params.arpso.alpha: -0.1 is less than"),
        ({"iges": {"size": 2.5}}, r"^strategy_params.iges.size: 2.5 is not of type 'integer'"),
        ({"tfs": {"side": 0}}, r"^strategy_params.tfs.side: 0 is less than or equal to"),
        ({"pfsms": {"bogus": 1}}, r"^strategy_params.pfsms: .*'bogus' was unexpected"),
        ({"rnse": {"x": 1}}, r"^strategy_params: .*'rnse' was unexpected"),
    ],
)
def test_a_strategy_parameter_out_of_its_range_is_refused(params, message):
    with pytest.raises(ConfigError, match=message):
        check_config({**_config(), "strategy_params": params}, SCHEMA)


# --------------------------------------------------------------------------- config/README.md


def test_the_config_readme_is_what_the_schema_and_configs_give():
    from swarmcore.plan.configdoc import OUT, render

    assert (REPO / OUT).read_text() == render(REPO), (
        "config/README.md is stale: run python -m swarmcore.plan.configdoc"
    )


def test_the_config_readme_follows_an_edit_of_the_schema_or_an_overlay(tmp_path: Path):
    from swarmcore.plan.configdoc import SCALES, SCHEMA, render

    for rel in (SCHEMA, *map(Path, SCALES.values())):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(REPO / rel, tmp_path / rel)
    schema = tmp_path / SCHEMA
    schema.write_text(schema.read_text().replace("Maps per sweep cell", "Maps in one sweep cell"))
    paper = tmp_path / SCALES["paper"]
    paper.write_text(paper.read_text() + "maps: 80\n")
    rows = {r.split(" | ")[0]: r.split(" | ") for r in render(tmp_path).splitlines()}
    load = {s: yaml.safe_load((tmp_path / f).read_text()) for s, f in SCALES.items()}
    maps = rows["| `maps`"]
    assert maps[1:5] == ["integer [1, 10000]", f"`{load['default']['maps']}`",
                         f"`{load['smoke']['maps']}`", "`80`"]  # fmt: skip
    assert maps[5].startswith("Maps in one sweep cell")
    # A key an overlay leaves alone has a blank column; one it sets (nested too), its value.
    assert "runs_per_map" not in load["paper"] and rows["| `runs_per_map`"][4] == ""
    steps = [load[s]["train"]["config"]["max_steps"] for s in ("default", "smoke", "paper")]
    assert rows["| `train.config.max_steps`"][2:5] == [f"`{v}`" for v in steps]
