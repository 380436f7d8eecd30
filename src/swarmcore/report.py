"""The report beside the paper (docs/design.md §5.6): the paper's claims checked one by one.

:func:`claims` reads our published tables and returns one row per claim of the paper: what
the paper says, what we measured, and whether it is reproduced. :func:`build` runs the
report notebook (``workflow/notebooks/report.ipynb``) with papermill and renders it to HTML;
the notebook shows every table and figure and calls :func:`claims`, :func:`claim_table`,
:func:`stage_tables` and :func:`scale_banner`.

The report is published as ``results/report/index.html`` with the provenance record of every
table and figure copied beside it, under ``results/report/provenance/``
(:func:`provenance_link`); its links are relative and its images embedded, so the folder
still works when it is moved or zipped.
"""

from __future__ import annotations

import html
import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from .io import atomic_write
from .metrics import LABELS
from .tables import pooled_effect

#: §5.2: the paper's ordering at 50 robots and 10 targets, best first.
PAPER_ORDERING = ("pfsms", "tfs", "iges", "arpso", "rpso")
#: The folder beside the published report that holds the provenance records it links to.
PROVENANCE_DIR = "provenance"
#: A claim's verdict as the report prints it.
VERDICTS = {True: "reproduced", False: "not reproduced", None: "not measured"}


def provenance_link(name: str) -> str:
    """The link from the published report to a table's or figure's provenance record: a
    path relative to the report's folder, where the publishing rule copies the record."""
    return f"{PROVENANCE_DIR}/{name}.json"


def _label(s: str) -> str:
    return LABELS.get(s, s)


def _cell(t: pd.DataFrame, strategy: str, value: int) -> pd.Series | None:
    d = t[(t["strategy"] == strategy) & (t["value"] == value)]
    return None if d.empty else d.iloc[0]


def _se_difference(a: pd.Series, b: pd.Series) -> float | None:
    """Standard error of the difference of two Table-3 rows' mI, from their dI and episode
    counts (None for a table without the ``episodes`` column)."""
    if "episodes" not in a or "episodes" not in b:
        return None
    return math.sqrt(a["dI"] ** 2 / a["episodes"] + b["dI"] ** 2 / b["episodes"])


def claims(tables: Mapping[str, str | os.PathLike]) -> pd.DataFrame:
    """The paper's claims against our tables (``tables``: published name -> CSV path).

    Columns: claim, paper (what it reports), ours (what we measured), reproduced (True,
    False, or None where our run lacks what the claim needs).
    """
    t = {k: pd.read_csv(v) for k, v in tables.items() if Path(v).is_file()}
    rows: list[dict[str, Any]] = []

    def add(claim: str, paper: str, ours: str, ok: bool | None) -> None:
        rows.append({"claim": claim, "paper": paper, "ours": ours, "reproduced": ok})

    if "table4" in t:
        t4 = t["table4"]
        have = [s for s in PAPER_ORDERING if _cell(t4, s, 50) is not None]
        mi = {s: float(_cell(t4, s, 50)["mI"]) for s in have}
        ours = sorted(have, key=mi.get)
        add(
            "Ordering at 50 robots, 10 targets (Table 4)",
            " < ".join(_label(s) for s in PAPER_ORDERING),
            " < ".join(f"{_label(s)} {mi[s]:.1f}" for s in ours),
            ours == [s for s in PAPER_ORDERING if s in have] if len(have) > 1 else None,
        )
        for s in sorted(set(t4["strategy"])):
            d = t4[t4["strategy"] == s].sort_values("value")
            falls = bool((d["mI"].diff().dropna() < 0).all())
            add(
                f"{_label(s)}: mI falls as the population grows (Table 4)",
                "falls at every step",
                ", ".join(f"{v}: {m:.1f}" for v, m in zip(d["value"], d["mI"], strict=True)),
                falls,
            )
        for name, lo, hi in (("pfsms", 0.10, 0.10), ("rpso", 0.20, 0.20), ("arpso", 0.2, 0.2),
                             ("iges", 0.2, 0.2), ("tfs", 0.2, 0.2)):  # fmt: skip
            d = t4[(t4["strategy"] == name) & t4["paper_mI"].notna()]
            if d.empty:
                continue
            worst = float(d["rel_mI"].abs().max())
            add(
                f"{_label(name)}: every cell of Table 4 within {lo:.0%} of the paper",
                f"{len(d)} cells",
                f"largest deviation {worst:.1f}%, mean absolute {d['rel_mI'].abs().mean():.1f}%",
                worst <= 100 * hi,
            )
    if "table4" in t and {"rnse", "pfsms"} <= set(t["table4"]["strategy"]):
        t4 = t["table4"]
        rel = []
        for v in sorted(t4["value"].unique()):
            a, b = _cell(t4, "rnse", v), _cell(t4, "pfsms", v)
            if a is not None and b is not None:
                rel.append((v, 100 * (a["mI"] - b["mI"]) / b["mI"]))
        add(
            "RNSE close to PFSMS at every population (Table 4; the paper: within about 5%)",
            "RNSE 154.6 vs PFSMS 148.4 at 50 robots (+4.2%)",
            ", ".join(f"{v}: {r:+.1f}%" for v, r in rel),
            all(abs(r) <= 5.0 for _, r in rel) if rel else None,
        )
    if "wilcoxon_population" in t:
        w = t["wilcoxon_population"]
        d = w[(w["value"] == 50) & (w["strategy"] == "rns") & (w["other"] == "rnse")]
        if not d.empty:
            r = d.iloc[0]
            add(
                "RNSE better than RNS at 50 robots, significantly (rank-sum, 95%)",
                "155 vs 159, significant",
                f"RNSE {r['other_mI']:.1f} vs RNS {r['mI']:.1f}, p = {r['p']:.3g}",
                bool(r["other_mI"] < r["mI"] and r["p"] < 0.05),
            )
    for fig, what in (("fig12", "target"), ("fig15", "collection time")):
        if fig not in t:
            continue
        s = t[fig].dropna(subset=["paper_slope"])
        ours = list(s.sort_values("slope")["strategy"])
        paper = list(s.sort_values("paper_slope")["strategy"])
        add(
            f"Ranking of the extra mI per added {what} ({fig.replace('fig', 'Fig. ')})",
            " < ".join(f"{_label(x)} {v:.2f}" for x, v in
                       zip(paper, s.set_index("strategy").loc[paper, "paper_slope"], strict=True)),
            " < ".join(f"{_label(x)} {v:.2f}" for x, v in
                       zip(ours, s.set_index("strategy").loc[ours, "slope"], strict=True)),
            ours[0] == paper[0] if ours else None,
        )  # fmt: skip
    if "table3" in t:
        t3 = t["table3"].set_index("network")
        for act, paper in (("ReLU", "vali 0.39 vs 0.42; mI 182.7 vs 164.2"),
                           ("SeLU", "vali 0.37 vs 0.38; mI 166.5 vs 163.2")):  # fmt: skip
            if not {f"{act}_SAE", f"{act}_NoSAE"} <= set(t3.index):
                continue
            a, b = t3.loc[f"{act}_SAE"], t3.loc[f"{act}_NoSAE"]
            # "Not mI": pre-training does not make the search faster, i.e. the SAE type's mI
            # is not lower than the other's by more than two standard errors of the
            # difference of the two means over their episodes (a z-test at about 95%; episode
            # noise only, the spread between a type's networks is not in it).
            se = _se_difference(a, b)
            add(
                f"SAE lowers the validation error but not mI ({act}, Table 3)",
                paper,
                f"vali {a['vali_error']:.4f} vs {b['vali_error']:.4f}; "
                f"mI {a['mI']:.1f} vs {b['mI']:.1f}"
                + (f" (standard error of the difference {se:.1f})" if se is not None else ""),
                bool(a["vali_error"] < b["vali_error"] and a["mI"] >= b["mI"] - 2.0 * (se or 0.0)),
            )
        if {"SeLU_NoSAE", "ReLU_NoSAE"} <= set(t3.index):
            a, b = t3.loc["SeLU_NoSAE"], t3.loc["ReLU_NoSAE"]
            rel = 100 * (a["mI"] - b["mI"]) / b["mI"]
            add(
                "ReLU_NoSAE and SeLU_NoSAE simulate alike (Table 3)",
                "mI 164.2 vs 163.2",
                f"mI {b['mI']:.1f} vs {a['mI']:.1f} ({rel:+.1f}%)",
                abs(rel) <= 5.0,
            )
    if "fig9_effect" in t:
        # Episode by episode (experiments.obstacle_effect_table), over every population: a
        # strategy is "a little above" when the 95% interval of its mean change lies above 0.
        pooled = pooled_effect(t["fig9_effect"])
        add(
            "With 100 obstacles, mI a little above the obstacle-free value (Fig. 9 against "
            "Table 4, every population)",
            "a little above for every strategy",
            "; ".join(
                f"{_label(r.strategy)} {r.rel:+.2f}% [{r.rel_low:+.2f}, {r.rel_high:+.2f}]"
                for r in pooled.itertuples()
            ),
            bool((pooled["rel_low"] > 0).all()) if len(pooled) else None,
        )
    return pd.DataFrame(rows, columns=["claim", "paper", "ours", "reproduced"])


def claim_table(c: pd.DataFrame, judged: bool) -> pd.DataFrame:
    """The claims as the report shows them: claim, paper, ours and, when ``judged``, the
    verdict. Below the default scale nothing is judged (the numbers are not the paper's
    scale), so the verdict column is left out rather than filled."""
    out = c[["claim", "paper", "ours"]].copy()
    if judged:
        out["verdict"] = [VERDICTS[None if pd.isna(r) else bool(r)] for r in c["reproduced"]]
    return out


def _cell_text(v: Any) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def html_table(df: pd.DataFrame, table_id: str | None = None) -> str:
    """``df`` as an HTML table: a heading on every column (a blank or unnamed column name is
    an error) and no index column (a report table's index is a row number, which would be
    a column without a heading). Numbers are right-aligned, text left-aligned: the
    notebook's stylesheet would right-align everything."""
    names = [str(c) for c in df.columns]
    blank = [i for i, n in enumerate(names) if not n.strip() or n.startswith("Unnamed")]
    if blank:
        raise ValueError(f"report table: column(s) {blank} have no heading: {names}")

    def numeric(col: pd.Series) -> bool:
        return pd.api.types.is_numeric_dtype(col) and not pd.api.types.is_bool_dtype(col)

    align = ["right" if numeric(df.iloc[:, i]) else "left" for i in range(df.shape[1])]
    head = "".join(
        f'<th style="text-align: {a}">{html.escape(n)}</th>'
        for n, a in zip(names, align, strict=True)
    )
    rows = "".join(
        "<tr>"
        + "".join(
            f'<td style="text-align: {a}">{html.escape(_cell_text(v))}</td>'
            for v, a in zip(row, align, strict=True)
        )
        + "</tr>"
        for row in df.itertuples(index=False, name=None)
    )
    ident = f' id="{html.escape(table_id)}"' if table_id else ""
    return (
        f'<table{ident} class="report-table"><thead><tr>{head}</tr></thead>'
        f"<tbody>{rows}</tbody></table>"
    )


def scale_banner(below: Sequence[str]) -> str:
    """HTML for the top of the report when the build is below the default scale (``below``:
    :attr:`swarmcore.plan.Plan.below_default`); empty at the default scale or above."""
    if not below:
        return ""
    items = "".join(f"<li>{html.escape(b)}</li>" for b in below)
    return (
        '<div id="below-default-scale" style="border: 3px solid #b45309; background: #fff7ed; '
        'padding: 0.6em 1em; margin: 1em 0;">'
        "<p><strong>Below the default scale: these numbers are not comparable with the "
        "paper's.</strong> This build asks for less than the default config "
        "(<code>config/config.yaml</code>), so no claim of the paper is judged here; the "
        "claims below show the numbers only.</p>"
        f"<ul>{items}</ul></div>"
    )


#: A Markdown link or image whose target is a path, not a URL or an anchor.
_RELATIVE_LINK = re.compile(r"(!?)\[([^\]]*)\]\((?![a-z][a-z0-9+.-]*:|#)([^)\s]+)\)")


def readme_section(text: str, heading: str) -> str:
    """The section of the README under ``## heading`` (to the next ``## ``), with each link
    to a file of the repository turned into its text and path (the repository's paths read
    as code): the published report lies in ``results/report/``, where such a link would
    lead nowhere, nor after the folder is moved."""
    start = text.find(f"## {heading}")
    if start < 0:
        return f"(README has no section {heading!r})"
    section = text[start:]
    end = section.find("\n## ", 3)
    section = section if end < 0 else section[:end]

    def unlink(m: re.Match[str]) -> str:
        image, label, path = m.groups()
        if image or label.strip("`") != path:
            return f"{label} (`{path}`)"
        return f"`{path}`"

    return _RELATIVE_LINK.sub(unlink, section)


def _records(extra: Mapping[str, str | os.PathLike], rule: str) -> list[dict[str, Any]]:
    """The JSON summaries of one rule among the report's stage summaries (named
    ``<rule>: <what>`` by the planner), in name order."""
    return [
        json.loads(Path(path).read_text())
        for name, path in sorted(extra.items())
        if name.partition(":")[0] == rule
    ]


def stage_tables(extra: Mapping[str, str | os.PathLike]) -> list[tuple[str, pd.DataFrame]]:
    """Stages 1 and 2 as (caption, table) pairs: the candidates RNS was chosen from (the
    ``select`` summaries) and each evolution of RNS's last layer (the ``evolve`` ones)."""
    out: list[tuple[str, pd.DataFrame]] = []
    for rec in _records(extra, "select"):
        rows = [
            {
                "network": f"{rec['network']}/{c['seed']}",
                "validation error": float(f"{float(c['vali_error']):.4g}"),
                "mI": round(float(c["mI"]), 1),
                "dI": round(float(c["dI"]), 1),
                "chosen as RNS": "yes" if c["seed"] == rec["chosen_seed"] else "no",
            }
            for c in rec.get("candidates", [])
        ]
        caption = (
            f"Stage 1 (§4.2.4): RNS is the {rec['network']} network with the lowest simulated "
            f"mI, seed {rec['chosen_seed']} (mI {rec['chosen_mI']:.1f})."
        )
        out.append((caption, pd.DataFrame(rows)))
    runs = _records(extra, "evolve")
    if runs:
        columns = {
            "optimiser": "optimiser",
            "generations": "generations",
            "evaluations": "evaluations",
            "recorded_start": "fitness at the start",
            "recorded_best": "best fitness",
            "fresh_start_mI": "mI on fresh maps, start",
            "fresh_final_mI": "mI on fresh maps, end",
            "message": "stopped because",
        }
        frame = pd.DataFrame(runs)
        frame = frame[[c for c in columns if c in frame]].rename(columns=columns)
        caption = (
            "Stage 2 (§4.3): RNS's last layer evolved into RNSE (the first optimiser's run); "
            "fitness is the mean iterations over the fixed fitness episodes, mI is re-measured "
            "on the sweeps' maps."
        )
        out.append((caption, frame))
    return out


def build(
    notebook: str | os.PathLike,
    parameters: Mapping[str, Any],
    executed: str | os.PathLike,
    html: str | os.PathLike,
) -> None:
    """Run ``notebook`` with papermill (``parameters`` injected), save it, render it to HTML."""
    import nbformat
    import papermill
    from nbconvert import HTMLExporter

    params = json.loads(json.dumps(dict(parameters)))  # plain JSON values only
    nb = papermill.execute_notebook(
        os.fspath(notebook),
        None,
        parameters=params,
        kernel_name="python3",
        progress_bar=False,
        cwd=os.getcwd(),
    )
    # papermill gives the cell it injects a random id, which the HTML carries; a fixed one
    # makes the report's bytes a function of its inputs alone
    for cell in nb.cells:
        if "injected-parameters" in cell.get("metadata", {}).get("tags", []):
            cell["id"] = "injected-parameters"
    atomic_write(executed, lambda p: nbformat.write(nb, os.fspath(p)))
    body, _ = HTMLExporter(exclude_input=True, embed_images=True).from_notebook_node(nb)
    atomic_write(html, lambda p: p.write_text(body))
