"""swarmcore.plots: the obstacle-effect figure, and what the sweep and slope figures draw (the
workflow tests build them too, but only check that they exist)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.collections import LineCollection

from swarmcore import plots, stats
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


# -- the sweep and slope figures: intervals, bound, font, grey scale ---------------------------


def sweep_table(path) -> str:
    """Two strategies over three populations, with intervals and the paper's values."""
    rows = []
    for s, base in (("pfsms", 150.0), ("rpso", 250.0)):
        for v in (25, 50, 100):
            m = base + 5000.0 / v
            rows.append({"strategy": s, "value": v, "robots": v, "targets": 10, "collect": 10,
                         "grid_spacing": 5.0, "mI": m, "dI": 30.0, "mI_low": m - 4.0 - v / 50,
                         "mI_high": m + 5.0, "paper_mI": m + 3.0, "paper_dI": 31.0})  # fmt: skip
    pd.DataFrame(rows).to_csv(path, index=False)
    return str(path)


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plots draw, kept open for the test to read (plots closes them)."""
    figures, close = [], plt.close
    monkeypatch.setattr(plots.plt, "close", figures.append)
    yield figures
    for f in figures:
        close(f)


def _errorbar_segments(ax) -> list[tuple[float, float, float]]:
    """(x, low, high) of every vertical error bar of ``ax``."""
    out = []
    for c in ax.collections:
        if isinstance(c, LineCollection):
            for seg in c.get_segments():
                (x0, y0), (x1, y1) = seg
                if x0 == x1:
                    out.append((float(x0), float(min(y0, y1)), float(max(y0, y1))))
    return sorted(out)


def test_sweep_figure_draws_the_tables_intervals_and_the_bound(tmp_path, drawn):
    table = sweep_table(tmp_path / "t.csv")
    plots.sweep_figure(table, tmp_path / "f.png", tmp_path / "f.pdf", metric="mI", title="T",
                       xlabel="population size", bound=True)  # fmt: skip
    (fig,) = drawn
    ax = fig.axes[0]
    df = pd.read_csv(table)
    bars = _errorbar_segments(ax)
    assert sorted((lo, hi) for _, lo, hi in bars) == sorted(
        zip(df["mI_low"], df["mI_high"], strict=True)
    )
    # each strategy's points sit a little off the setting, never on another strategy's
    span = 100 - 25
    for x, lo, _ in bars:
        v = df.loc[df["mI_low"] == lo, "value"].iloc[0]
        assert 0 < abs(x - v) <= plots.DODGE * span
    assert len({x for x, _, _ in bars}) == len(bars)
    # the bound is travel_time_bound at each population, below every mI
    lb = [stats.travel_time_bound(v, 10, 10) for v in (25, 50, 100)]
    (line,) = [ln for ln in ax.lines if np.allclose(ln.get_ydata(), lb)]
    assert list(line.get_xdata()) == [25, 50, 100]
    assert max(lb) < df["mI_low"].min()
    # grey scale: our two curves differ in marker and in dash pattern, not only in colour
    ours = [ln for ln in ax.lines if ln.get_linewidth() == 1.6]
    assert len(ours) == 2
    assert {ln.get_marker() for ln in ours} == {plots.MARKERS["pfsms"], plots.MARKERS["rpso"]}
    assert {ln.get_linestyle() for ln in ours} == {"-", "--"}  # PFSMS solid, RPSO dashed
    # mI in a face whose capital I is not an l, on every text that names it
    assert "mI" in ax.get_ylabel()
    assert ax.yaxis.label.get_fontname() == ax.title.get_fontname() == plots.FONT
    assert plt.rcParams["font.family"] != ["serif"]  # the style stays with the figure


def test_sweep_figure_is_written_the_same_twice_and_refuses_a_table_without_intervals(tmp_path):
    table = sweep_table(tmp_path / "t.csv")
    out = []
    for k in (1, 2):
        png, pdf = tmp_path / f"{k}.png", tmp_path / f"{k}.pdf"
        plots.sweep_figure(table, png, pdf, metric="mI", title="T", xlabel="x", bound=True)
        out.append((png.read_bytes(), pdf.read_bytes()))
    assert out[0] == out[1]
    pd.read_csv(table).drop(columns=["mI_low", "mI_high"]).to_csv(tmp_path / "bare.csv")
    with pytest.raises(ValueError, match="no mI_low / mI_high"):
        plots.sweep_figure(tmp_path / "bare.csv", tmp_path / "b.png", tmp_path / "b.pdf",
                           metric="mI", title="T", xlabel="x")  # fmt: skip
    assert not (tmp_path / "b.png").exists()
    # dI has no interval: the same table without them draws
    plots.sweep_figure(tmp_path / "bare.csv", tmp_path / "d.png", tmp_path / "d.pdf",
                       metric="dI", title="T", xlabel="x")  # fmt: skip
    assert (tmp_path / "d.png").read_bytes().startswith(b"\x89PNG")


def test_slope_figure_draws_each_slope_with_its_interval(tmp_path, drawn):
    rows = [
        ("pfsms", 3.5, 3.0, 4.1, 3.1),
        ("rpso", 9.0, 7.5, 10.0, 10.2),
        ("rns", 4.0, 3.2, 4.9, None),
    ]
    df = pd.DataFrame(rows, columns=["strategy", "slope", "slope_low", "slope_high", "paper_slope"])
    df.to_csv(tmp_path / "s.csv", index=False)
    plots.slope_figure(tmp_path / "s.csv", tmp_path / "f.png", tmp_path / "f.pdf", title="T")
    (fig,) = drawn
    ax = fig.axes[0]
    bars = _errorbar_segments(ax)
    # in the paper's order: RPSO, PFSMS, RNS; each interval centred on its own bar
    assert [(lo, hi) for _, lo, hi in bars] == [(7.5, 10.0), (3.0, 4.1), (3.2, 4.9)]
    patches = [p for p in ax.patches if p.get_height() > 0]
    ours = {round(p.get_x() + p.get_width() / 2, 6): p for p in patches if not p.get_hatch()}
    assert sorted(ours) == [round(x, 6) for x, _, _ in bars]
    assert [ours[round(x, 6)].get_height() for x, _, _ in bars] == [9.0, 3.5, 4.0]
    paper = sorted((p.get_x(), p.get_height()) for p in patches if p.get_hatch() == "///")
    assert [h for _, h in paper] == [10.2, 3.1]  # none for RNS, which the paper has no slope of
    assert "mI" in ax.get_ylabel() and ax.yaxis.label.get_fontname() == plots.FONT


def test_every_strategy_has_its_own_marker_and_dash_pattern():
    """What keeps the curves apart in grey scale, where their colours are alike."""
    strategies = (*plots.PAPER_ORDER, "rnsd")
    assert len({plots.MARKERS[s] for s in strategies}) == len(strategies)
    assert len({plots.DASHES[s] for s in strategies}) == len(strategies)
    colours = [plots._style(s)["color"] for s in strategies]
    assert len(set(colours)) == len(colours) and plots.PALETTE[7] not in colours


def test_dagger_figure_draws_each_networks_interval_pfsms_and_the_bound(tmp_path, drawn):
    from swarmcore.learning import DAGGER_COLUMNS

    rows = []
    for k, m in enumerate((170.0, 165.0, 160.0)):
        row = dict.fromkeys(DAGGER_COLUMNS, 0.0)
        row.update(network=k, mode="finetune", mI=m, ci_low=m - 6, ci_high=m + 7,
                   heading_error=0.07 - k / 100, state_error=0.002, pfsms_mI=153.0,
                   pfsms_ci_low=148.0, pfsms_ci_high=158.0, bound=105.0,
                   visit_heading_error=np.nan if k == 2 else 0.08,
                   validation_error=0.004)  # fmt: skip
        rows.append(row)
    src = tmp_path / "rounds.csv"
    pd.DataFrame(rows).to_csv(src, index=False)
    df = plots.dagger_figure({"title": "T"}, src, tmp_path / "f.png", tmp_path / "f.pdf",
                             tmp_path / "t.csv")  # fmt: skip
    (fig,) = drawn
    head, state, vali, mi = fig.axes
    assert sorted((lo, hi) for _, lo, hi in _errorbar_segments(mi)) == [
        (154.0, 167.0),
        (159.0, 172.0),
        (164.0, 177.0),
    ]
    levels = {round(float(ln.get_ydata()[0]), 6) for ln in mi.lines if len(ln.get_ydata()) == 2}
    assert {153.0, 105.0} <= levels
    np.testing.assert_allclose(head.lines[0].get_ydata(), [0.07, 0.06, 0.05])
    assert "mI" in mi.get_ylabel() and fig.texts[0].get_text() == "T"
    assert pd.read_csv(tmp_path / "t.csv").equals(df)
