"""Published tables as Markdown: ours, then the paper's and the difference in %."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from .io import atomic_write
from .metrics import LABELS, TESTED, order
from .tables import pooled_effect

if TYPE_CHECKING:
    import pandas as pd


def _md(rows: Sequence[Sequence[str]]) -> str:
    head, *body = rows
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines) + "\n"


def _ours_paper(ours: float, paper: float) -> str:
    import pandas as pd

    if pd.isna(paper):
        return f"{ours:.1f}"
    return f"{ours:.1f} ({paper:.1f}, {100.0 * (ours - paper) / paper:+.1f}%)"


def _effect_markdown(df: pd.DataFrame, title: str, *, pooled: bool) -> str:
    """An :func:`obstacle_effect_table` as Markdown: a row per setting, a column per strategy,
    and with ``pooled`` their :func:`pooled_effect` (over populations; not over obstacle
    counts, where a mean of 100 and 10000 obstacles means nothing)."""
    strategies = order(df["strategy"].unique())

    def pct(rel: float, lo: float, hi: float) -> str:
        return f"{rel:+.2f}% [{lo:+.2f}, {hi:+.2f}]"

    rows = [[df["setting"].iloc[0]] + [LABELS.get(s, s) for s in strategies]]
    for v in sorted(df["value"].unique()):
        row = [f"{v:g}"]
        for s in strategies:
            d = df[(df["strategy"] == s) & (df["value"] == v)]
            row.append("" if d.empty else pct(*d[["rel", "rel_low", "rel_high"]].iloc[0]))
        rows.append(row)
    if pooled:
        mean = pooled_effect(df).set_index("strategy")
        rows.append(
            ["mean"] + [pct(*mean.loc[s, ["rel", "rel_low", "rel_high"]]) for s in strategies]
        )
        rows.append(["settings above"] + [f"{mean.loc[s, 'above']} of {mean.loc[s, 'settings']}"
                                          for s in strategies])  # fmt: skip
    obstacles = sorted(int(o) for o in df["obstacles"].unique())
    changed = 100.0 * float(df["changed"].mean())
    return (
        f"{title}\n\nmI with obstacles ({', '.join(map(str, obstacles))}) against the same "
        "episodes without, in % of the obstacle-free mI, with the 95% interval of the paired "
        f"difference. {changed:.0f}% of the episodes changed at all.\n\n" + _md(rows)
    )


def markdown_table(
    spec: Mapping[str, Any],
    table: str | os.PathLike,
    out: str | os.PathLike,
    wilcoxon: str | os.PathLike | None = None,
) -> str:
    """A published table as Markdown: ours, then (the paper's, the difference in %).

    ``spec['kind']``: ``sweep`` (Tables 4-6: one row per setting, a column per strategy, mI
    then dI), ``networks`` (Table 3) or ``effect`` (an :func:`obstacle_effect_table`: the
    change in % with its interval per setting and strategy, and with ``spec['pooled']`` (the
    default) their :func:`pooled_effect`). With
    ``wilcoxon`` (a :func:`wilcoxon_table`), an RNS or RNSE entry is followed by ``= X`` for
    each strategy X from which it does not differ significantly (two-sided rank-sum test,
    p >= 0.05), the way the paper's text reports them.
    """
    import pandas as pd

    df = pd.read_csv(table)
    title = spec.get("title", "")
    if spec["kind"] == "networks":
        rows = [["network", "train_error", "vali_error", "test_error", "mI", "dI", "networks"]]
        for _, r in df.iterrows():
            rows.append(
                [r["network"]]
                + [f"{r[c]:.4f} ({r[f'paper_{c}']:.2f})" for c in
                   ("train_error", "vali_error", "test_error")]
                + [_ours_paper(r["mI"], r["paper_mI"]), _ours_paper(r["dI"], r["paper_dI"])]
                + [str(int(r["networks"]))]
            )  # fmt: skip
        text = (
            f"{title}\n\nOurs (the paper's, difference). Errors: MSE on (heading / pi, state).\n\n"
        )
        atomic_write(out, lambda p: p.write_text(text + _md(rows)))
        return text
    if spec["kind"] == "effect":
        text = _effect_markdown(df, title, pooled=bool(spec.get("pooled", True)))
        atomic_write(out, lambda p: p.write_text(text))
        return text
    same: dict[tuple[str, int], list[str]] = {}
    if wilcoxon is not None:
        w = pd.read_csv(wilcoxon)
        for _, r in w[~w["significant"].astype(bool)].iterrows():
            same.setdefault((r["strategy"], int(r["value"])), []).append(
                LABELS.get(r["other"], r["other"])
            )
            if r["other"] in TESTED:
                same.setdefault((r["other"], int(r["value"])), []).append(LABELS[r["strategy"]])
    strategies = order(df["strategy"].unique())
    # a sweep beyond the paper (target heldout) has no paper's values to set beside ours
    paper = df[["paper_mI", "paper_dI"]].notna().to_numpy().any()
    parts = [f"{title}\n\n" + ("Ours (the paper's, difference in %)." if paper else "Ours.")]
    if wilcoxon is not None:
        parts[0] += " `= X`: no significant difference from X (two-sided rank-sum, 95%)."
    for metric in ("mI", "dI"):
        rows = [[df["setting"].iloc[0]] + [LABELS.get(s, s) for s in strategies]]
        for v in sorted(df["value"].unique()):
            row = [str(v)]
            for s in strategies:
                d = df[(df["strategy"] == s) & (df["value"] == v)]
                if d.empty:
                    row.append("")
                    continue
                r = d.iloc[0]
                cell = _ours_paper(r[metric], r[f"paper_{metric}"])
                if metric == "mI" and same.get((s, int(v))):
                    cell += " " + " ".join(f"= {x}" for x in same[(s, int(v))])
                row.append(cell)
            rows.append(row)
        parts.append(f"**{metric}**\n\n" + _md(rows))
    text = "\n\n".join(parts)
    atomic_write(out, lambda p: p.write_text(text))
    return text
