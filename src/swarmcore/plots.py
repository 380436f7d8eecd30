"""The paper's figures from our tables, with the paper's values drawn beside ours.

Matplotlib only, in seaborn's "whitegrid" look. Ours: solid lines with filled markers. The
paper's: the same strategy's marker, hollow, on a faint dotted line. Every strategy has its
own marker and dash pattern too, so the figures read in grey-scale. Each figure is written as
PNG and PDF, byte-for-byte the same on every run (``SOURCE_DATE_EPOCH`` fixes the PDF's date).
"""

from __future__ import annotations

import os
from collections.abc import Sequence

os.environ.setdefault("SOURCE_DATE_EPOCH", "0")  # reproducible PDF metadata

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from .io import atomic_write  # noqa: E402
from .metrics import (
    LABELS,
    PAPER_ORDER,
    order,  # noqa: E402
)

#: seaborn's "colorblind" palette (written out: importing seaborn costs each job ~2 s of scipy).
PALETTE = (
    "#0173b2",
    "#de8f05",
    "#029e73",
    "#d55e00",
    "#cc78bc",
    "#ca9161",
    "#fbafe4",
    "#949494",
    "#ece133",
    "#56b4e9",
)
#: seaborn's "whitegrid" look, in the "paper" context.
STYLE = {
    "axes.facecolor": "white",
    "axes.edgecolor": "#cccccc",
    "axes.grid": True,
    "axes.axisbelow": True,
    "grid.color": "#dddddd",
    "axes.spines.top": True,
    "font.size": 8.8,
    "axes.labelsize": 8.8,
    "axes.titlesize": 9.6,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "legend.fontsize": 8,
    "xtick.bottom": False,
    "ytick.left": False,
}
#: Per strategy: marker and dash pattern (grey-scale safe).
MARKERS = {
    "rpso": "v",
    "arpso": "^",
    "iges": "s",
    "tfs": "D",
    "pfsms": "o",
    "rns": "P",
    "rnse": "X",
}
DASHES = {
    "rpso": (4, 2),
    "arpso": (6, 2, 1, 2),
    "iges": (2, 2),
    "tfs": (8, 3),
    "pfsms": (),
    "rns": (3, 1, 1, 1),
    "rnse": (5, 1),
}
DPI = 150


def _style(strategy: str) -> dict:
    k = PAPER_ORDER.index(strategy) if strategy in PAPER_ORDER else len(PAPER_ORDER)
    palette = PALETTE
    return {
        "color": palette[k % 10],
        "marker": MARKERS.get(strategy, "o"),
        "dashes": DASHES.get(strategy, ()),
    }


def _label(strategy: str) -> str:
    return LABELS.get(strategy, strategy)


def _save(fig: plt.Figure, png: str | os.PathLike, pdf: str | os.PathLike) -> None:
    atomic_write(png, lambda p: fig.savefig(p, dpi=DPI, format="png", metadata={"Software": None}))
    atomic_write(
        pdf, lambda p: fig.savefig(p, format="pdf", metadata={"Creator": None, "Producer": None})
    )
    plt.close(fig)


def _legend(ax: plt.Axes, strategies: Sequence[str], paper_label: str | None) -> None:
    handles = []
    for s in strategies:
        st = _style(s)
        h = Line2D([], [], color=st["color"], marker=st["marker"], label=_label(s))
        if st["dashes"]:
            h.set_dashes(st["dashes"])
        handles.append(h)
    handles.append(Line2D([], [], color="black", marker="o", label="ours"))
    if paper_label:
        handles.append(
            Line2D(
                [],
                [],
                color="black",
                marker="o",
                markerfacecolor="none",
                linestyle=":",
                alpha=0.6,
                label=paper_label,
            )
        )
    ax.legend(handles=handles, fontsize=7, frameon=True, loc="best")


def sweep_figure(
    table: str | os.PathLike,
    png: str | os.PathLike,
    pdf: str | os.PathLike,
    *,
    metric: str,
    title: str,
    xlabel: str,
    reference: str | os.PathLike | None = None,
    reference_label: str | None = None,
    bound: bool = False,
) -> None:
    """mI or dI (``metric``) of every strategy against the swept setting (Figs. 6, 7, 9-11, 13, 14).

    The paper's values come from the table's ``paper_<metric>`` column, or, for a sweep the
    paper has no table of (Fig. 9), from ``reference`` (a paper-values CSV) under
    ``reference_label``. With ``bound``, beyond the paper, the travel-time lower bound of
    :func:`swarmcore.stats.travel_time_bound` at each setting (Figs. 6 and 10).
    """
    if metric not in ("mI", "dI"):
        raise ValueError(f"metric must be mI or dI, not {metric!r}")
    df = pd.read_csv(table)
    ref = pd.read_csv(reference) if reference is not None else None
    plt.rcParams.update(STYLE)
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    strategies = order(df["strategy"].unique())
    drew_paper = False
    for s in strategies:
        st = _style(s)
        d = df[df["strategy"] == s].sort_values("value")
        if ref is not None:
            pv = ref[(ref["strategy"] == s) & ref["value"].isin(d["value"])].sort_values("value")
            px, py = pv["value"], pv[metric]
        else:
            px, py = d["value"], d[f"paper_{metric}"]
        if py.notna().any():
            ax.plot(
                px,
                py,
                color=st["color"],
                marker=st["marker"],
                markerfacecolor="none",
                linestyle=":",
                alpha=0.55,
                linewidth=1.0,
                markersize=6,
            )
            drew_paper = True
        line = ax.plot(
            d["value"],
            d[metric],
            color=st["color"],
            marker=st["marker"],
            linewidth=1.6,
            markersize=5,
        )[0]
        if st["dashes"]:
            line.set_dashes(st["dashes"])
    if bound:
        from .stats import travel_time_bound

        w = df.drop_duplicates("value").sort_values("value")
        lb = [travel_time_bound(r.robots, r.targets, r.collect) for r in w.itertuples()]
        ax.plot(w["value"], lb, color="#555555", linestyle=(0, (1, 1)), linewidth=1.2)
        ax.annotate(
            "lower bound (travel time)", (w["value"].iloc[-1], lb[-1]), xytext=(0, -10),
            textcoords="offset points", ha="right", fontsize=7, color="#555555",
        )  # fmt: skip
    ax.set_xticks(sorted(df["value"].unique()))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"{metric} (iterations)" if metric == "mI" else f"{metric} (std of iterations)")
    ax.set_title(title, fontsize=9)
    paper_label = (reference_label or "paper") if drew_paper else None
    _legend(ax, strategies, paper_label)
    fig.tight_layout()
    _save(fig, png, pdf)


def effect_figure(
    effect: str | os.PathLike,
    png: str | os.PathLike,
    pdf: str | os.PathLike,
    *,
    title: str,
    xlabel: str,
    xscale: str = "linear",
    mark: float | None = None,
    mark_label: str | None = None,
) -> None:
    """Beyond the paper: the change in mI that obstacles cause, in % of the obstacle-free mI,
    with the 95% interval of the paired difference, against the setting (an
    :func:`swarmcore.tables.obstacle_effect_table`). ``xscale`` ``log`` spreads obstacle
    counts over decades; the settings are offset a little per strategy so that the intervals
    do not hide each other. ``mark``: a setting to draw a vertical line at (``mark_label``)."""
    if xscale not in ("linear", "log"):
        raise ValueError(f"xscale must be linear or log, not {xscale!r}")
    df = pd.read_csv(effect)
    plt.rcParams.update(STYLE)
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    strategies = order(df["strategy"].unique())
    values = sorted(df["value"].unique())
    for i, s in enumerate(strategies):
        st = _style(s)
        d = df[df["strategy"] == s].sort_values("value")
        k = i - (len(strategies) - 1) / 2
        if xscale == "log":
            x = d["value"] * (1.0 + 0.025 * k)
        else:
            x = d["value"] + 0.01 * k * ((values[-1] - values[0]) or 1)
        line = ax.errorbar(
            x, d["rel"], yerr=[d["rel"] - d["rel_low"], d["rel_high"] - d["rel"]],
            color=st["color"], marker=st["marker"], markersize=4, linewidth=1.2, capsize=2,
            label=_label(s),
        )[0]  # fmt: skip
        if st["dashes"]:
            line.set_dashes(st["dashes"])
    ax.axhline(0.0, color="#555555", linewidth=0.8)
    if mark is not None:
        ax.axvline(mark, color="#555555", linestyle=":", linewidth=1.0)
        if mark_label:
            ax.annotate(
                mark_label, (mark, 0.0), xycoords=("data", "axes fraction"), xytext=(3, 4),
                textcoords="offset points", fontsize=7, color="#555555",
            )  # fmt: skip
    if xscale == "log":
        ax.set_xscale("log")
        ax.minorticks_off()
    ax.set_xticks(values)
    ax.set_xticklabels([f"{v:g}" for v in values])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("change in mI (% of the obstacle-free mI)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, frameon=True, loc="upper left")
    fig.tight_layout()
    _save(fig, png, pdf)


def slope_figure(
    slopes: str | os.PathLike,
    png: str | os.PathLike,
    pdf: str | os.PathLike,
    *,
    title: str,
    xlabel: str = "strategy",
) -> None:
    """Bars of the extra mI per added unit (Figs. 12, 15): ours filled, the paper's hatched."""
    df = pd.read_csv(slopes)
    plt.rcParams.update(STYLE)
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    strategies = order(df["strategy"].unique())
    width = 0.38
    for i, s in enumerate(strategies):
        st = _style(s)
        r = df[df["strategy"] == s].iloc[0]
        ax.bar(
            i - width / 2,
            r["slope"],
            width,
            color=st["color"],
            edgecolor="black",
            label="ours" if i == 0 else None,
        )
        ax.text(
            i - width / 2, r["slope"], f"{r['slope']:.2f}", ha="center", va="bottom", fontsize=7
        )
        if pd.notna(r["paper_slope"]):
            ax.bar(
                i + width / 2,
                r["paper_slope"],
                width,
                color=st["color"],
                alpha=0.35,
                hatch="///",
                edgecolor="black",
                label="paper" if i == 0 else None,
            )
            ax.text(
                i + width / 2,
                r["paper_slope"],
                f"{r['paper_slope']:.2f}",
                ha="center",
                va="bottom",
                fontsize=7,
                alpha=0.7,
            )
    ax.set_xticks(range(len(strategies)), [_label(s) for s in strategies])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("extra mI per added unit")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, png, pdf)


def world_figure(
    png: str | os.PathLike,
    pdf: str | os.PathLike,
    *,
    robots: int,
    targets: int,
    obstacles: int,
    seed: int,
    map_index: int,
) -> None:
    """The start of an episode (Fig. 2; Fig. 8 with obstacles), drawn by `render.render_world`."""
    from .render import render_world
    from .world import World

    world = World(robots=robots, targets=targets, obstacles=obstacles)
    render_world(world, seed=seed, map_index=map_index, out=png)
    render_world(world, seed=seed, map_index=map_index, out=pdf)


#: The paper's Fig. 5 (§4.3.3): the recorded mI went from 159 to 152; re-measured, RNSE is ~155.
PAPER_FIG5 = {"start": 159.0, "recorded_end": 152.0, "actual": 155.0}
OPTIMISER_LABELS = {"gfwa": "GFWA", "sep-cma": "sep-CMA-ES"}


def evolution_figure(
    spec: dict,
    histories: Sequence[str | os.PathLike],
    png: str | os.PathLike,
    pdf: str | os.PathLike,
    table: str | os.PathLike,
) -> pd.DataFrame:
    """Fig. 5: the recorded best mI against evaluations, and the incumbent re-measured on fresh
    maps, per optimiser (``spec['optimisers']``, in the order of ``histories``); the paper's
    start (159), recorded end (152) and actual RNSE (155) as faint lines. ``table`` gets the
    curves' data (one row per optimiser and generation)."""
    names = list(spec["optimisers"])
    if len(names) != len(histories):
        raise ValueError(f"{len(names)} optimisers but {len(histories)} histories")
    frames = []
    for name, path in zip(names, histories, strict=True):
        d = pd.read_csv(path)
        d.insert(0, "optimiser", name)
        frames.append(d)
    df = pd.concat(frames, ignore_index=True)
    plt.rcParams.update(STYLE)
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    styles = {"gfwa": ("#0173b2", "o", ()), "sep-cma": ("#d55e00", "s", (4, 2))}
    for name in names:
        d = df[df["optimiser"] == name]
        color, marker, dashes = styles.get(name, ("#029e73", "D", (2, 2)))
        label = OPTIMISER_LABELS.get(name, name)
        line = ax.step(
            d["evaluations"], d["best"], where="post", color=color, linewidth=1.5,
            label=f"{label}: recorded best (fitness maps)",
        )[0]  # fmt: skip
        if dashes:
            line.set_dashes(dashes)
        f = d.dropna(subset=["fresh_mI"])
        ax.plot(
            f["evaluations"], f["fresh_mI"], linestyle="none", marker=marker, color=color,
            markerfacecolor="white", markersize=6, label=f"{label}: incumbent on fresh maps",
        )  # fmt: skip
    for key, ls, text in (("start", ":", "paper: RNS 159"),
                          ("recorded_end", "--", "paper: recorded best 152"),
                          ("actual", "-.", "paper: RNSE actual 155")):  # fmt: skip
        ax.axhline(PAPER_FIG5[key], color="#949494", linestyle=ls, linewidth=0.9, label=text)
    ax.set_xlabel("evaluations")
    ax.set_ylabel("mI (iterations)")
    ax.set_title(spec.get("title", "Fig. 5"), fontsize=9)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    _save(fig, png, pdf)
    atomic_write(table, lambda p: df.to_csv(p, index=False))
    return df
