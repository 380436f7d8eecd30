"""The paper's figures from our tables, with the paper's values drawn beside ours.

Drawn with seaborn, in its "whitegrid" style, "paper" context and "colorblind" palette. Ours:
solid or dashed lines with filled markers and the 95% interval of each mI as an error bar
(clustered by map, :func:`swarmcore.stats.mean_interval`); the paper's: the same strategy's
marker, hollow, on a faint dotted line. Every strategy has its own marker and dash pattern
too, and the strategies' points are set a little apart along x, so that the figures read in
grey scale and no interval hides another. All text is set in DejaVu Serif (it ships with
matplotlib, so every host draws the same glyphs): in a sans-serif face the paper's "mI" reads
as "ml"; a serif capital I does not. Each figure is written as PNG and PDF, byte-for-byte the
same on every run (``SOURCE_DATE_EPOCH`` fixes the PDF's date). docs/design.md §5.7.

Importing seaborn costs a figure job 0.5-1 s more than matplotlib and pandas alone, nearly
all of it scipy.stats (docs/design.md §5.7); a dozen jobs a build pay it.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

os.environ.setdefault("SOURCE_DATE_EPOCH", "0")  # reproducible PDF metadata

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import seaborn as sns  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from .io import atomic_write  # noqa: E402
from .metrics import LABELS, PAPER_ORDER, order  # noqa: E402

#: One colour per strategy, in the paper's order: seaborn's "colorblind" palette.
PALETTE = tuple(sns.color_palette("colorblind").as_hex())
#: The face of every text; a serif capital I is not a lower-case l (see the module's docstring).
FONT = "DejaVu Serif"
#: seaborn's look, with our font; applied per figure (plt.rc_context), never globally.
STYLE = {
    **sns.axes_style("whitegrid"),
    **sns.plotting_context("paper"),
    "font.family": "serif",
    "font.serif": [FONT],
    "mathtext.fontset": "dejavuserif",
    "legend.fontsize": 7.5,
    "axes.titlesize": 9.0,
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
    "rnsd": "*",
}
DASHES = {
    "rpso": (4, 2),
    "arpso": (6, 2, 1, 2),
    "iges": (2, 2),
    "tfs": (8, 3),
    "pfsms": (),
    "rns": (3, 1, 1, 1),
    "rnse": (5, 1),
    "rnsd": (1, 1),
}
DPI = 150
#: The y label of every mI axis: the name written out, the symbol after it.
MI_LABEL = "mean iterations, mI"
#: How far apart the strategies' points are set along x, as a share of the x range.
DODGE = 0.007
#: Colour of the reference lines (the bound, zero, marks).
GREY = "#555555"


def _style(strategy: str) -> dict:
    k = PAPER_ORDER.index(strategy) if strategy in PAPER_ORDER else len(PAPER_ORDER)
    if k >= 7:  # the palette's eighth colour is the grey of the reference lines
        k += 1
    return {
        "color": PALETTE[k % len(PALETTE)],
        "marker": MARKERS.get(strategy, "o"),
        "dashes": DASHES.get(strategy, ()),
    }


def _label(strategy: str) -> str:
    return LABELS.get(strategy, strategy)


@contextmanager
def _figure(
    png: str | os.PathLike,
    pdf: str | os.PathLike,
    figsize: tuple[float, float],
    grid: tuple[int, int] = (1, 1),
) -> Iterator[tuple[plt.Figure, Any]]:
    """A figure in :data:`STYLE`, laid out and written as PNG and PDF when the block ends;
    one axes, or an array of them for another ``grid`` (rows, columns)."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(*grid, figsize=figsize)
        try:
            yield fig, ax
            fig.tight_layout()
            atomic_write(
                png, lambda p: fig.savefig(p, dpi=DPI, format="png", metadata={"Software": None})
            )
            atomic_write(
                pdf,
                lambda p: fig.savefig(
                    p, format="pdf", metadata={"Creator": None, "Producer": None}
                ),
            )
        finally:
            plt.close(fig)


def _dodge(values: Sequence[float], k: int, n: int) -> float:
    """The x offset of the k-th of n strategies: centred on the setting, DODGE of the range."""
    span = (max(values) - min(values)) or 1.0
    return DODGE * span * (k - (n - 1) / 2)


def _legend(ax: plt.Axes, strategies: Sequence[str], paper_label: str | None, ours: str) -> None:
    handles = []
    for s in strategies:
        st = _style(s)
        h = Line2D([], [], color=st["color"], marker=st["marker"], label=_label(s))
        if st["dashes"]:
            h.set_dashes(st["dashes"])
        handles.append(h)
    handles.append(Line2D([], [], color="black", marker="o", label=ours))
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
    # beside the axes, not on them: no curve or interval lies under the legend
    ax.legend(handles=handles, frameon=True, loc="upper left", bbox_to_anchor=(1.01, 1.0))


def _line(ax: plt.Axes, x: np.ndarray, y: np.ndarray, dashes: tuple = (), **kws) -> Line2D:
    """One strategy's curve through seaborn's lineplot (no estimate: one y per x); ``dashes``
    is set on the line afterwards, as lineplot maps dashes only through ``style``."""
    sns.lineplot(x=x, y=y, ax=ax, errorbar=None, legend=False, **kws)
    line = ax.lines[-1]
    if dashes:
        line.set_dashes(dashes)
    return line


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

    mI comes with the 95% interval of the table's ``mI_low`` and ``mI_high`` (an
    :func:`swarmcore.tables.assemble_table`) as error bars; the paper gives none, and dI has
    none here. The paper's values come from the table's ``paper_<metric>`` column, or, for a
    sweep the paper has no table of (Fig. 9), from ``reference`` (a paper-values CSV) under
    ``reference_label``. With ``bound``, beyond the paper, the lower bound of
    :func:`swarmcore.stats.travel_time_bound` at each setting (Figs. 6 and 10).
    """
    if metric not in ("mI", "dI"):
        raise ValueError(f"metric must be mI or dI, not {metric!r}")
    df = pd.read_csv(table)
    if metric == "mI" and not {"mI_low", "mI_high"} <= set(df.columns):
        raise ValueError(
            f"{table}: no mI_low / mI_high columns to draw the intervals from (a sweep table "
            "of swarmcore.tables.assemble_table has them)"
        )
    if bound and "grid_spacing" not in df.columns:
        raise ValueError(f"{table}: no grid_spacing column to compute the lower bound from")
    ref = pd.read_csv(reference) if reference is not None else None
    strategies = order(df["strategy"].unique())
    values = sorted(df["value"].unique())
    with _figure(png, pdf, (7.4, 4.2)) as (_, ax):
        drew_paper = False
        for k, s in enumerate(strategies):
            st = _style(s)
            off = _dodge(values, k, len(strategies))
            d = df[df["strategy"] == s].sort_values("value")
            if ref is not None:
                pv = ref[(ref["strategy"] == s) & ref["value"].isin(d["value"])]
                pv = pv.sort_values("value")
                px, py = pv["value"], pv[metric]
            else:
                px, py = d["value"], d[f"paper_{metric}"]
            if py.notna().any():
                _line(
                    ax, px.to_numpy(float) + off, py.to_numpy(float), color=st["color"],
                    marker=st["marker"], markerfacecolor="none", markeredgecolor=st["color"],
                    linestyle=":", alpha=0.55, linewidth=1.0, markersize=6,
                )  # fmt: skip
                drew_paper = True
            x, y = d["value"].to_numpy(float) + off, d[metric].to_numpy(float)
            if metric == "mI":
                # intervals first, so that lines and markers lie on top of them
                lo, hi = d["mI_low"].to_numpy(float), d["mI_high"].to_numpy(float)
                ax.errorbar(
                    x, y, yerr=[y - lo, hi - y], fmt="none", ecolor=st["color"],
                    elinewidth=0.9, capsize=2.5, capthick=0.9, alpha=0.9,
                )  # fmt: skip
            # a dark rim keeps a light colour's filled marker visible in grey scale
            _line(
                ax, x, y, st["dashes"], color=st["color"], marker=st["marker"],
                linewidth=1.6, markersize=5, markeredgecolor="#333333", markeredgewidth=0.5,
            )  # fmt: skip
        if bound:
            from .stats import travel_time_bound

            w = df.drop_duplicates("value").sort_values("value")
            lb = [
                travel_time_bound(r.robots, r.targets, r.collect, grid_spacing=r.grid_spacing)
                for r in w.itertuples()
            ]
            _line(
                ax, w["value"].to_numpy(float), np.array(lb), color=GREY,
                linestyle=(0, (1, 1)), linewidth=1.2,
            )  # fmt: skip
            ax.annotate(
                "lower bound (travel + collection)", (w["value"].iloc[-1], lb[-1]),
                xytext=(0, -10), textcoords="offset points", ha="right", fontsize=7,
                color=GREY,
            )  # fmt: skip
        ax.set_xticks(values)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(MI_LABEL if metric == "mI" else "std of iterations, dI")
        ax.set_title(title)
        paper_label = (reference_label or "paper") if drew_paper else None
        ours = "ours, 95% interval over maps" if metric == "mI" else "ours"
        _legend(ax, strategies, paper_label, ours)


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
    strategies = order(df["strategy"].unique())
    values = sorted(df["value"].unique())
    with _figure(png, pdf, (6.0, 4.2)) as (_, ax):
        for i, s in enumerate(strategies):
            st = _style(s)
            d = df[df["strategy"] == s].sort_values("value")
            k = i - (len(strategies) - 1) / 2
            if xscale == "log":
                x = d["value"] * (1.0 + 0.025 * k)
            else:
                x = d["value"] + 0.01 * k * ((values[-1] - values[0]) or 1)
            ax.errorbar(
                x, d["rel"], yerr=[d["rel"] - d["rel_low"], d["rel_high"] - d["rel"]],
                fmt="none", ecolor=st["color"], elinewidth=1.0, capsize=2,
            )  # fmt: skip
            _line(
                ax, x.to_numpy(float), d["rel"].to_numpy(float), st["dashes"],
                color=st["color"], marker=st["marker"], markersize=4, linewidth=1.2,
                label=_label(s),
            )  # fmt: skip
        ax.axhline(0.0, color=GREY, linewidth=0.8)
        if mark is not None:
            ax.axvline(mark, color=GREY, linestyle=":", linewidth=1.0)
            if mark_label:
                ax.annotate(
                    mark_label, (mark, 0.0), xycoords=("data", "axes fraction"),
                    xytext=(3, 4), textcoords="offset points", fontsize=7, color=GREY,
                )  # fmt: skip
        if xscale == "log":
            ax.set_xscale("log")
            ax.minorticks_off()
        ax.set_xticks(values)
        ax.set_xticklabels([f"{v:g}" for v in values])
        ax.set_xlabel(xlabel)
        ax.set_ylabel("change in mean iterations mI, % of the obstacle-free mI")
        ax.set_title(title)
        ax.legend(loc="upper left")


def _bar_label(ax: plt.Axes, x: float, end: float, value: float, alpha: float = 1.0) -> None:
    """``value`` written just beyond ``end`` (a bar's or its interval's far end), on the side
    the bar grows to."""
    up = value >= 0
    ax.annotate(
        f"{value:.2f}", (x, end), xytext=(0, 2 if up else -2), textcoords="offset points",
        ha="center", va="bottom" if up else "top", fontsize=7, alpha=alpha,
    )  # fmt: skip


def slope_figure(
    slopes: str | os.PathLike,
    png: str | os.PathLike,
    pdf: str | os.PathLike,
    *,
    title: str,
    xlabel: str = "strategy",
) -> None:
    """Bars of the extra mI per added unit (Figs. 12, 15): ours filled, with the 95% interval
    of ``slope_low`` and ``slope_high`` (:func:`swarmcore.tables.slope_table`) as an error bar;
    the paper's hatched beside it, without one (it gives none)."""
    df = pd.read_csv(slopes)
    if not {"slope_low", "slope_high"} <= set(df.columns):
        raise ValueError(
            f"{slopes}: no slope_low / slope_high columns to draw the intervals from (a slopes "
            "table of swarmcore.tables.slope_table has them)"
        )
    strategies = order(df["strategy"].unique())
    rows = df.set_index("strategy").loc[strategies]
    labels = [_label(s) for s in strategies]
    long = pd.concat(
        [
            pd.DataFrame({"label": labels, "slope": rows["slope"].to_numpy(), "source": "ours"}),
            pd.DataFrame(
                {"label": labels, "slope": rows["paper_slope"].to_numpy(), "source": "paper"}
            ),
        ],
        ignore_index=True,
    ).dropna(subset=["slope"])
    sources = [h for h in ("ours", "paper") if (long["source"] == h).any()]
    with _figure(png, pdf, (6.0, 4.0)) as (_, ax):
        sns.barplot(
            data=long, x="label", y="slope", hue="source", order=labels, hue_order=sources,
            errorbar=None, legend=False, edgecolor="black", linewidth=0.8, ax=ax,
        )  # fmt: skip
        # seaborn colours by source; give each bar its strategy's colour (the other figures'),
        # and tell ours from the paper's by fill and hatching, which survive grey scale
        # (a copy: the error bars drawn below join ax.containers)
        for source, bars in zip(sources, list(ax.containers), strict=True):
            for bar in bars.patches:
                i = round(bar.get_x() + bar.get_width() / 2)
                r = rows.iloc[i]
                centre, color = bar.get_x() + bar.get_width() / 2, _style(strategies[i])["color"]
                bar.set_facecolor(color)
                if source == "paper":
                    bar.set_alpha(0.35)
                    bar.set_hatch("///")
                    _bar_label(ax, centre, r["paper_slope"], r["paper_slope"], alpha=0.7)
                    continue
                end = r["slope"]
                if pd.notna(r["slope_low"]):
                    ax.errorbar(
                        centre, r["slope"],
                        yerr=[[r["slope"] - r["slope_low"]], [r["slope_high"] - r["slope"]]],
                        fmt="none", ecolor="black", elinewidth=1.0, capsize=3,
                    )  # fmt: skip
                    end = r["slope_high"] if r["slope"] >= 0 else r["slope_low"]
                _bar_label(ax, centre, end, r["slope"])
        handles = [Patch(facecolor="0.45", edgecolor="black", label="ours, 95% interval")]
        if "paper" in sources:
            handles.append(
                Patch(facecolor="0.45", alpha=0.35, hatch="///", edgecolor="black", label="paper")
            )
        ax.legend(handles=handles)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("extra mean iterations (mI) per added unit")
        ax.set_title(title)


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
    maps with its 95% interval (clustered by map), per optimiser (``spec['optimisers']``, in
    the order of ``histories``); the paper's start (159), recorded end (152) and actual RNSE
    (155) as faint lines. ``table`` gets the curves' data (one row per optimiser and
    generation)."""
    names = list(spec["optimisers"])
    if len(names) != len(histories):
        raise ValueError(f"{len(names)} optimisers but {len(histories)} histories")
    frames = []
    for name, path in zip(names, histories, strict=True):
        d = pd.read_csv(path)
        d.insert(0, "optimiser", name)
        frames.append(d)
    df = pd.concat(frames, ignore_index=True)
    styles = {"gfwa": (PALETTE[0], "o", ()), "sep-cma": (PALETTE[3], "s", (4, 2))}
    # the optimisers' fresh markers side by side at a generation (they share its evaluations)
    dodge = 0.012 * float(df["evaluations"].max())
    with _figure(png, pdf, (6.6, 5.0)) as (_, ax):
        for i, name in enumerate(names):
            d = df[df["optimiser"] == name]
            color, marker, dashes = styles.get(name, (PALETTE[2], "D", (2, 2)))
            label = OPTIMISER_LABELS.get(name, name)
            line = ax.step(
                d["evaluations"], d["best"], where="post", color=color, linewidth=1.5,
                label=f"{label}: recorded best (fitness maps)",
            )[0]  # fmt: skip
            if dashes:
                line.set_dashes(dashes)
            f = d.dropna(subset=["fresh_mI"])
            ax.errorbar(
                f["evaluations"] + (i - (len(names) - 1) / 2) * dodge, f["fresh_mI"],
                yerr=[f["fresh_mI"] - f["fresh_ci_low"], f["fresh_ci_high"] - f["fresh_mI"]],
                linestyle="none", marker=marker, color=color, markerfacecolor="white",
                markersize=6, capsize=3, elinewidth=1.0,
                label=f"{label}: incumbent on fresh maps, 95% interval",
            )  # fmt: skip
        for key, ls, text in (("start", ":", "paper: RNS 159"),
                              ("recorded_end", "--", "paper: recorded best 152"),
                              ("actual", "-.", "paper: RNSE actual 155")):  # fmt: skip
            ax.axhline(PAPER_FIG5[key], color=PALETTE[7], linestyle=ls, linewidth=0.9, label=text)
        ax.set_xlabel("evaluations")
        ax.set_ylabel(MI_LABEL)
        ax.set_title(spec.get("title", "Fig. 5"))
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2, fontsize=7.5)
    atomic_write(table, lambda p: df.to_csv(p, index=False))
    return df


def dagger_figure(
    spec: dict, rounds: str | os.PathLike, png: str | os.PathLike, pdf: str | os.PathLike,
    table: str | os.PathLike,
) -> pd.DataFrame:  # fmt: skip
    """Beyond the paper: DAgger's rounds (swarmcore.dagger), one point per network (0 = RNS):
    its disagreement with PFSMS on its own states (heading, state; on the evaluation
    episodes, and on the visit it made for the next round), its validation error on PFSMS's
    states, and mI with its 95% interval beside PFSMS's on the same episodes and the
    travel-time lower bound. ``table`` gets the rounds as drawn."""
    df = pd.read_csv(rounds)
    x = df["network"]
    color, other = PALETTE[0], PALETTE[3]
    with _figure(png, pdf, (9.0, 6.2), grid=(2, 2)) as (fig, axes):
        (a_head, a_state), (a_vali, a_mi) = axes
        for ax, col, ylabel, scale in (
            (a_head, "heading_error", "heading difference to PFSMS (rad)", 1.0),
            (a_state, "state_error", "states unlike PFSMS's (%)", 100.0),
        ):
            ax.plot(x, df[col] * scale, marker="o", color=color,
                    label="on the evaluation episodes")  # fmt: skip
            ax.plot(x, df[f"visit_{col}"] * scale, marker="s", color=other, linestyle="--",
                    label="on the next round's visit (training maps)")  # fmt: skip
            ax.set_ylabel(ylabel)
            ax.set_ylim(bottom=0)
            ax.legend(loc="best")
        a_vali.plot(x, df["validation_error"], marker="o", color=color)
        a_vali.set_ylabel("validation error (PFSMS's states)")
        err = [df["mI"] - df["ci_low"], df["ci_high"] - df["mI"]]
        a_mi.errorbar(x, df["mI"], yerr=err, marker="o", color=color, capsize=3,
                      label="network (95% interval)")  # fmt: skip
        p = df.iloc[0]
        a_mi.axhspan(p["pfsms_ci_low"], p["pfsms_ci_high"], color=PALETTE[2], alpha=0.2,
                     label=f"PFSMS {p['pfsms_mI']:.1f} (95% interval)")  # fmt: skip
        a_mi.axhline(p["pfsms_mI"], color=PALETTE[2], linewidth=1.0)
        a_mi.axhline(p["bound"], color=GREY, linestyle=":", linewidth=1.0,
                     label=f"lower bound (travel + collection) {p['bound']:.1f}")  # fmt: skip
        a_mi.set_ylabel(MI_LABEL)
        a_mi.legend(loc="best")
        for ax in (a_head, a_state, a_vali, a_mi):
            ax.set_xlabel("network (0: RNS; r: after round r)")
            ax.set_xticks(list(x))
        fig.suptitle(spec.get("title", "DAgger"))
    atomic_write(table, lambda p: df.to_csv(p, index=False))
    return df
