"""swarmcore.plots beyond the sweep figures the workflow tests build: the obstacle-effect figure."""

from __future__ import annotations

import pandas as pd
import pytest

from swarmcore.plots import effect_figure


def effect_table(path) -> str:
    rows = [
        (s, v, rel, rel - 0.5, rel + 0.5)
        for s, shift in (("pfsms", 0.0), ("rpso", 1.0))
        for v, rel in ((100, 0.1 + shift), (1000, 2.0 + shift), (10000, 20.0 + shift))
    ]
    pd.DataFrame(rows, columns=["strategy", "value", "rel", "rel_low", "rel_high"]).to_csv(
        path, index=False
    )
    return str(path)


def test_effect_figure_is_written_the_same_twice(tmp_path):
    table = effect_table(tmp_path / "effect.csv")
    out = []
    for k in (1, 2):
        png, pdf = tmp_path / f"{k}.png", tmp_path / f"{k}.pdf"
        effect_figure(
            table, png, pdf, title="T", xlabel="obstacles", xscale="log", mark=100, mark_label="M"
        )
        out.append((png.read_bytes(), pdf.read_bytes()))
    assert out[0] == out[1] and out[0][0].startswith(b"\x89PNG") and out[0][1][:4] == b"%PDF"


def test_effect_figure_rejects_an_unknown_scale(tmp_path):
    table = effect_table(tmp_path / "effect.csv")
    with pytest.raises(ValueError, match="xscale must be linear or log, not 'symlog'"):
        effect_figure(table, tmp_path / "a.png", tmp_path / "a.pdf", title="T", xlabel="x",
                      xscale="symlog")  # fmt: skip
    assert not (tmp_path / "a.png").exists()
