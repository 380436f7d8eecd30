"""Whether a config runs below the default scale (``config/config.yaml``).

The default config is the smallest one whose numbers the paper's can be set beside: every
sweep cell has the paper's 1000 episodes, every strategy and every setting of the paper is
in. A config that asks for less anywhere (the smoke config: 20 episodes a cell, one strategy,
two settings a sweep, toy trainings) still builds every table and figure, but its numbers
are not comparable with the paper's, so the report says so and judges no claim of the paper
(:func:`below_default` is what it reads). Asking for more (``config/paper.yaml``) is never
below.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from math import prod
from typing import Any

#: What a config's scale is measured by: a name, and the config paths whose product it is
#: (maps x runs_per_map are episodes: 40 x 25 and 20 x 50 are the same scale).
SCALE_COUNTS: tuple[tuple[str, tuple[tuple[str, ...], ...]], ...] = (
    ("episodes per sweep cell", (("maps",), ("runs_per_map",))),
    ("iteration cap", (("max_iters",),)),
    ("data-set samples", (("dataset", "samples"),)),
    ("first-decision samples", (("dataset", "first_samples"),)),
    ("networks per type", (("train", "networks"),)),
    ("training steps", (("train", "config", "max_steps"),)),
    ("Table 3 episodes per network", (("table3", "maps"), ("table3", "runs_per_map"))),
    ("generations of the evolution", (("evolve", "generations"),)),
    ("fitness episodes", (("evolve", "fitness", "maps"), ("evolve", "fitness", "runs_per_map"))),
    (
        "re-measurement episodes",
        (("evolve", "remeasure", "maps"), ("evolve", "remeasure", "runs_per_map")),
    ),
)
#: Lists a config may shorten: each member of the default's that it lacks is a shortfall.
SCALE_LISTS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("strategies", ("strategies",)),
    ("network types", ("train", "types")),
    ("optimisers", ("evolve", "optimisers")),
    ("population settings", ("sweeps", "population")),
    ("target settings", ("sweeps", "targets")),
    ("collection settings", ("sweeps", "collect")),
)


def _at(config: Mapping[str, Any], path: Sequence[str]) -> Any:
    node: Any = config
    for k in path:
        if not isinstance(node, Mapping) or k not in node:
            return None
        node = node[k]
    return node


def _member(v: Any) -> Any:
    """A list member comparable across YAML and ``--config`` (which gives strings)."""
    try:
        return float(v)
    except (TypeError, ValueError):
        return str(v)


def _show(values: Sequence[Any]) -> str:
    return ", ".join(str(v) for v in values)


def _num(x: float) -> str:
    return f"{int(x):,}" if float(x).is_integer() else f"{x:,}"


def below_default(config: Mapping[str, Any], default: Mapping[str, Any]) -> list[str]:
    """Where ``config`` asks for less than ``default``, one phrase each (empty: not below).

    Counts (:data:`SCALE_COUNTS`) are below when smaller, lists (:data:`SCALE_LISTS`) when
    they lack a member of the default's; a key the default lacks is not compared.
    """
    out = []
    for name, paths in SCALE_COUNTS:
        ours, theirs = [_at(config, p) for p in paths], [_at(default, p) for p in paths]
        if None in theirs or None in ours:
            continue
        if prod(ours) < prod(theirs):
            out.append(f"{name}: {_num(prod(ours))} (default {_num(prod(theirs))})")
    for name, path in SCALE_LISTS:
        ours, theirs = _at(config, path), _at(default, path)
        if theirs is None:
            continue
        have = {_member(v) for v in ours or []}
        missing = [v for v in theirs if _member(v) not in have]
        if missing:
            out.append(f"{name}: {_show(ours or [])} (default {_show(theirs)})")
    return out


def scale_note(below: Sequence[str], shown: int = 2) -> str:
    """One sentence for a caption: empty when ``below`` (:func:`below_default`) is, else
    that the numbers are not comparable with the paper's, with the first ``shown``
    shortfalls (the report lists them all)."""
    if not below:
        return ""
    more = len(below) - shown
    which = "; ".join(below[:shown]) + (f"; and {more} more" if more > 0 else "")
    return f"Below the default scale ({which}): the numbers are not comparable with the paper's."
