"""A build's published tables against the reference build's, cell by cell (``verify``).

The reference is a copy of every published table's CSV of the paper's targets from one build
of the default config (``reference/default/``, with ``manifest.json`` naming the commit, the
host and the comparable config it was made with; ``python -m swarmcore.plan.reference`` makes
it from a build). A build of the same config on any host should match it to the last digit
(docs/reproducibility.md). Where it does not, each differing cell is listed with its
difference, and a quantity that has a standard error in its table also with the difference's
standard error and a two-sided test (normal approximation), so that a reader can tell a
different last digit from a different result:

* ``X`` with a column ``se_X`` or ``X_se`` (a cell's ``mI`` and its ``se_mI``, clustered by
  map; a slope and ``slope_se``; an obstacle effect ``diff`` and ``diff_se``): the two builds'
  errors combined, sqrt(se_ours^2 + se_ref^2);
* ``mI`` without one (Table 3): ``dI`` / sqrt(``episodes``) per build;
* the columns that follow from a tested one or from the paper's values (its interval and
  error, ``dI``, ``paper_*``, differences and ratios against the paper, p-values, shares of
  changed episodes) are listed but not judged on their own;
* every other number (training errors, censored counts, recorded fitness) differs when it is
  more than 1% away.

The verdict of a table: ``identical`` (every cell equal as written), ``within noise`` (some
cells differ, no tested quantity at p < 0.01 and no judged number by more than 1%), or
``differs``.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .io import atomic_write

#: Where the reference build's tables are, relative to the checkout.
REFERENCE = "reference/default"
#: An mI difference below this two-sided p is a different result.
ALPHA = 0.01
#: Any other cell further than this, relative, is a different result.
RELATIVE = 0.01


def _normal_p(z: float) -> float:
    return math.erfc(abs(z) / math.sqrt(2.0))


def compare_table(name: str, ours: Any, ref: Any) -> list[dict[str, Any]]:
    """Every cell of ``ours`` that is not the reference's (two DataFrames), as rows of the
    verdict's CSV."""
    import pandas as pd

    if list(ours.columns) != list(ref.columns) or len(ours) != len(ref):
        return [{
            "table": name, "row": "", "column": "", "ours": f"{ours.shape}",
            "reference": f"{ref.shape}", "difference": math.nan, "se": math.nan, "p": math.nan,
            "note": "columns or rows differ",
        }]  # fmt: skip
    labels = [c for c in ours.columns if not pd.api.types.is_numeric_dtype(ours[c])]
    out = []
    for i in range(len(ours)):
        a, b = ours.iloc[i], ref.iloc[i]
        row = "/".join(str(a[c]) for c in labels) or str(i)
        if "value" in ours.columns and "value" not in labels:
            row += f"/{a['value']}"
        for c in ours.columns:
            x, y = a[c], b[c]
            if (pd.isna(x) and pd.isna(y)) or x == y:
                continue
            rec = {"table": name, "row": row, "column": c, "ours": x, "reference": y,
                   "difference": math.nan, "se": math.nan, "p": math.nan, "note": ""}  # fmt: skip
            try:
                d = float(x) - float(y)
            except (TypeError, ValueError):
                rec["note"] = "text differs"
                out.append(rec)
                continue
            rec["difference"] = d
            se = _standard_error(c, a, b)
            if se is not None:
                rec["se"] = se
                rec["p"] = _normal_p(d / se) if se > 0 else 0.0
            elif _follows(c, ours.columns):
                rec["note"] = "follows a tested quantity or the paper's values"
            elif float(y) != 0:
                rec["note"] = f"{100.0 * d / abs(float(y)):+.3g}%"
            out.append(rec)
    return out


def _standard_error(column: str, a: Any, b: Any) -> float | None:
    """The standard error of the difference of ``column`` between rows ``a`` (ours) and ``b``
    (the reference's), where the table gives one; None where it does not."""
    for se_col in (f"se_{column}", f"{column}_se"):
        if se_col in a.index:
            try:
                return math.hypot(float(a[se_col]), float(b[se_col]))
            except (TypeError, ValueError):
                return None
    if column == "mI" and {"dI", "episodes"} <= set(a.index):
        return math.sqrt(
            float(a["dI"]) ** 2 / float(a["episodes"]) + float(b["dI"]) ** 2 / float(b["episodes"])
        )
    return None


#: Columns that follow from a tested quantity or from the paper's values, by name.
FOLLOWING = ("dI", "p", "changed", "slope_lstsq", "best_mI")
FOLLOWING_PREFIXES = ("se_", "paper_", "rel_", "diff_", "lstsq_")
FOLLOWING_SUFFIXES = ("_se", "_low", "_high")


def _follows(column: str, columns: Any) -> bool:
    if column in FOLLOWING or column.startswith(FOLLOWING_PREFIXES):
        return True
    if column.endswith(FOLLOWING_SUFFIXES):
        return True
    # A table's comparison with the paper (``diff``, ``rel`` beside ``paper_<x>``) when it has
    # no standard error of its own (those with one are tested above).
    return column in ("diff", "rel") and any(str(c).startswith("paper_") for c in columns)


def _verdict(cells: list[dict[str, Any]]) -> str:
    if not cells:
        return "identical"
    for c in cells:
        if c["note"] in ("columns or rows differ", "text differs"):
            return "differs"
        if not math.isnan(c["p"]):
            if c["p"] < ALPHA:
                return "differs"
        elif not c["note"].startswith("follows"):
            ref = float(c["reference"])
            if ref != 0 and abs(c["difference"]) > RELATIVE * abs(ref):
                return "differs"
    return "within noise"


def verify(
    tables: list[str | os.PathLike],
    names: list[str],
    reference: list[str | os.PathLike],
    config: dict[str, Any],
    out_csv: str | os.PathLike,
    out_md: str | os.PathLike,
) -> dict[str, str]:
    """Compare the published tables (``tables``, CSV paths, published as ``names``) with the
    reference build's files (``reference``: its ``<name>.csv`` files and ``manifest.json``);
    write every differing cell to ``out_csv`` and the verdicts to ``out_md``. Returns the
    verdict per table. A build of another config (:func:`comparable_config`) than the
    reference's is not compared: the verdict says so."""
    import pandas as pd

    ref = {Path(p).name: Path(p) for p in reference}
    if "manifest.json" in ref:
        manifest = json.loads(ref["manifest.json"].read_text())
        same_config = _dumps(config) == _dumps(manifest["config"])
    else:
        manifest = {"commit": "(none)", "host": f"(no {REFERENCE}/manifest.json)"}
        same_config = False
    verdicts: dict[str, str] = {}
    cells: list[dict[str, Any]] = []
    for name, path in zip(names, map(Path, tables), strict=True):
        theirs = ref.get(f"{name}.csv")
        if not same_config:
            verdicts[name] = "not comparable (another config)"
        elif theirs is None:
            verdicts[name] = "no reference"
        elif path.read_bytes() == theirs.read_bytes():
            verdicts[name] = "identical"
        else:
            found = compare_table(name, pd.read_csv(path), pd.read_csv(theirs))
            cells += found
            verdicts[name] = _verdict(found)
    columns = ["table", "row", "column", "ours", "reference", "difference", "se", "p", "note"]
    frame = pd.DataFrame(cells, columns=columns)
    atomic_write(out_csv, lambda p: frame.to_csv(p, index=False))
    remade = "".join(
        f"; {name} remade at {how}" for name, how in manifest.get("remade", {}).items()
    )
    lines = [
        f"Reference: the build of {manifest['commit']} on {manifest['host']}{remade}.",
        "",
    ]
    if not same_config:
        lines += [
            "This build's config is not the reference's (only the default config has one): "
            "nothing is compared.",
            "",
        ]
    lines += ["| table | verdict |", "| --- | --- |"]
    lines += [f"| {t} | {v} |" for t, v in verdicts.items()]
    if cells:
        lines += ["", f"{len(cells)} cells differ (each, with its test, in verify.csv)."]
    atomic_write(out_md, lambda p: p.write_text("\n".join(lines) + "\n"))
    return verdicts


#: Config keys that choose a schedule, not a number (docs/reproducibility.md §1, §3).
SCHEDULE_KEYS = (("workers",), ("train", "threads"), ("train", "group"))
#: Config sections beyond the paper whose results reach a table of the paper only as a
#: strategy of their own in ``strategies`` (rnsd: ``dagger``), which that list then says, or
#: not at all (``heldout``: a sweep of its own).
BEYOND_STAGES = (("dagger",), ("heldout",))


def comparable_config(
    config: Mapping[str, Any], beyond_sweeps: tuple[str, ...] = ()
) -> dict[str, Any]:
    """``config`` without what cannot change a table of the paper: the keys that choose a
    schedule (:data:`SCHEDULE_KEYS`), the stages beyond the paper (:data:`BEYOND_STAGES`), the
    lists of the sweeps beyond the paper (``sweeps.<name>`` for ``beyond_sweeps``) and the
    raced protocol's settings under another protocol (``evolve.race``). Two builds whose
    comparable configs are equal must agree on every table of the paper."""
    c = json.loads(json.dumps(config, default=str))
    evolve = c.get("evolve")
    if isinstance(evolve, dict) and evolve.get("protocol") != "raced":
        evolve.pop("race", None)
    paths = [*SCHEDULE_KEYS, *BEYOND_STAGES, *(("sweeps", name) for name in beyond_sweeps)]
    for path in paths:
        node = c
        for k in path[:-1]:
            node = node.get(k, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict):
            node.pop(path[-1], None)
    return c


def _dumps(config: Mapping[str, Any]) -> str:
    return json.dumps(config, sort_keys=True)


def write_reference(
    results: str | os.PathLike, config: Mapping[str, Any], names: list[str], commit: str,
    out: str | os.PathLike = REFERENCE,
) -> Path:  # fmt: skip
    """Make ``out`` the reference: the published tables ``names`` of the build under
    ``results`` (``<results>/tables/<name>.csv``) and a manifest (commit, host, date, the
    comparable config)."""
    import shutil
    from datetime import UTC, datetime

    from .branches import host_kind

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob("*.csv"):
        old.unlink()
    for name in names:
        shutil.copyfile(Path(results) / "tables" / f"{name}.csv", out / f"{name}.csv")
    manifest = {
        "commit": commit, "host": host_kind(),
        "made": datetime.now(UTC).strftime("%Y-%m-%d"), "config": comparable_config(config),
    }  # fmt: skip
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return out
