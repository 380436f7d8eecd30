"""The report's claims (swarmcore.report.claims) on hand-made tables."""

from __future__ import annotations

import pandas as pd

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
