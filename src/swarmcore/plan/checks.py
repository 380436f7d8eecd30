"""Checks of the workflow's inputs that the schema cannot express: they need swarmcore's own
knowledge (the strategies and their parameters, the training recipe, which seeds must
differ, what the paper prints). Each raises :class:`~swarmcore.errors.ConfigError` with a
message that names the key, or the file and line."""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import ConfigError, ParameterError, one_line
from ..metrics import LEARNED, PAPER_ORDER
from ..recipe import NET_TYPES


def check_strategies(config: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Each configured strategy's effective parameters (its defaults updated by the config).

    Raises :class:`ConfigError` naming the key for a strategy swarmcore does not know or a
    parameter it does not take.
    """
    from ..strategies import REGISTRY, make

    out = {}
    overrides = config.get("strategy_params") or {}
    for name in sorted(overrides):
        if name not in config["strategies"]:
            raise ConfigError(
                f"strategy_params: {name!r} is not in strategies {config['strategies']}"
            )
    known = ", ".join(sorted(set(REGISTRY) - {"mlp"}) + sorted(LEARNED))
    for name in (config.get("heldout") or {}).get("strategies", []):
        if name == "mlp" or (name not in REGISTRY and name not in LEARNED):
            raise ConfigError(
                f"heldout.strategies: {name!r} is not a swarmcore strategy (known: {known})"
            )
    for name in config["strategies"]:
        if name in LEARNED:
            if overrides.get(name):
                raise ConfigError(
                    f"strategy_params: {name!r} takes no parameters (its network comes from the "
                    f"{LEARNED[name]} stage)"
                )
            out[name] = {}
            continue
        if name == "mlp":
            raise ConfigError(
                "strategies: 'mlp' needs a weights file; the workflow runs its networks as 'rns' "
                "(trained), 'rnse' (evolved) and 'rnsd' (DAgger)"
            )
        if name not in REGISTRY:
            raise ConfigError(f"strategies: {name!r} is not a swarmcore strategy (known: {known})")
        try:
            out[name] = dict(make(name, **(overrides.get(name) or {})).params)
        except ValueError as exc:  # UnknownStrategyError, ParameterError
            raise ConfigError(f"strategy_params: {exc}") from None
    return out


def check_learning(config: Mapping[str, Any]) -> None:
    """The seeds of the maps of stages 1 and 2 and of the held-out sweep differ from the
    sweeps' and from each other, the training recipe is one swarmcore can run, and the
    network type RNS is chosen from is trained; a race has no more challengers than a
    generation has candidates."""
    from ..learning import train_config

    # Each set of maps is drawn from a seed of its own: a network scored on the maps it learnt
    # from, was chosen on or evolved on would be flattered there (docs/evolution.md §3.7).
    uses = {
        "dataset.seed": "the networks would be scored on the maps they were trained on",
        "table3.seed": "RNS would be chosen on the episodes it is published on",
        "evolve.fitness.seed": "RNSE would be measured on its fitness maps",
        "heldout.seed": "the held-out maps would not be held out",
    }
    seen = {"seed": int(config["seed"])}
    for key, why in uses.items():
        node: Any = config
        for k in key.split("."):
            node = node.get(k) if isinstance(node, Mapping) else None
        if node is None:
            continue
        other = next((o for o, v in seen.items() if v == int(node)), None)
        if other is not None:
            raise ConfigError(f"{key}: {node} is also {other!r}; {why} (use another seed)")
        seen[key] = int(node)
    ev = config["evolve"]
    if ev["protocol"] == "raced" and ev["race"]["challengers"] > ev["sparks"] + 1:
        raise ConfigError(
            f"evolve.race.challengers: {ev['race']['challengers']} is more than sparks + 1 = "
            f"{ev['sparks'] + 1}, the candidates a generation has"
        )
    tr = config["train"]
    try:
        train_config({"net_type": tr["types"][0], **tr["config"]})
    except (ParameterError, TypeError) as exc:
        raise ConfigError(f"train.config: {exc}") from None
    if config["select"] not in tr["types"]:
        raise ConfigError(f"select: {config['select']!r} is not one of train.types {tr['types']}")


# -- the paper's values --------------------------------------------------------------------

#: Where the paper's values are, relative to the checkout.
PAPER_VALUES = "config/paper_values"
SWEEP_COLUMNS = ("strategy", "setting", "value", "mI", "dI")
SLOPE_COLUMNS = ("strategy", "setting", "slope")
NETWORK_COLUMNS = (
    "network", "activation", "sae", "train_error", "vali_error", "test_error", "mI", "dI",
)  # fmt: skip


def _number(where: str, row: Mapping[str, str], column: str, *, at_least: float | None) -> float:
    text = row[column]
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v) or (at_least is not None and v < at_least):
        allowed = "a finite number" + ("" if at_least is None else f" >= {at_least:g}")
        raise ConfigError(f"{where}: {column} must be {allowed}, got {text!r}")
    return v


def _one_of(where: str, row: Mapping[str, str], column: str, allowed: tuple) -> str:
    if row[column] not in allowed:
        raise ConfigError(
            f"{where}: {column} {row[column]!r} is not one of {', '.join(map(str, allowed))}"
        )
    return row[column]


def _check_file(
    repo: Path,
    name: str,
    columns: tuple[str, ...],
    check: Any,
    expected: list[str],
) -> None:
    """One file of the paper's values: its header, then per row ``check(where, row)``, which
    returns the row's key (the cell it gives); each key once, every ``expected`` key there."""
    shown = f"{PAPER_VALUES}/{name}"
    try:
        lines = (repo / PAPER_VALUES / name).read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{shown}: cannot be read ({one_line(exc)})") from None
    header = tuple(c.strip() for c in lines[0].split(",")) if lines else ()
    if header != columns:
        raise ConfigError(
            f"{shown}, line 1: the header must be {','.join(columns)}, not {','.join(header)!r}"
        )
    seen: dict[str, int] = {}
    for n, fields in enumerate(csv.reader(lines[1:]), start=2):
        if not "".join(fields).strip():
            continue
        where = f"{shown}, line {n}"
        if len(fields) != len(columns):
            raise ConfigError(f"{where}: {len(fields)} fields, expected {len(columns)}")
        key = check(where, dict(zip(columns, (f.strip() for f in fields), strict=True)))
        if key in seen:
            raise ConfigError(f"{where}: {key} again (first on line {seen[key]})")
        seen[key] = n
    missing = [k for k in expected if k not in seen]
    if missing:
        raise ConfigError(
            f"{shown}: no row for {missing[0]}"
            + (f" (and {len(missing) - 1} more)" if len(missing) > 1 else "")
            + ": the file holds one row per cell the paper prints"
        )


def check_paper_values(repo: str | os.PathLike = ".") -> None:
    """The files of the paper's values hold what the tables and figures read from them: the
    header, one row per cell the paper prints (none missing, none twice), the paper's
    strategies and settings, finite numbers. Raises :class:`ConfigError` naming the file and
    the line."""
    from .registry import SWEEPS, NetworkTable, Slopes, items

    repo = Path(repo)
    for sw in (sw for sw in SWEEPS.values() if sw.paper):
        settings = tuple(str(v) for v in sw.paper_settings)

        def cell(
            where: str, row: Mapping[str, str], sw: Any = sw, settings: tuple = settings
        ) -> str:
            strategy = _one_of(where, row, "strategy", PAPER_ORDER)
            _one_of(where, row, "setting", (sw.setting,))
            value = _one_of(where, row, "value", settings)
            for c in ("mI", "dI"):
                _number(where, row, c, at_least=0)
            return f"{strategy} at {sw.setting} {value}"

        expected = [f"{s} at {sw.setting} {v}" for s in PAPER_ORDER for v in settings]
        _check_file(repo, sw.paper, SWEEP_COLUMNS, cell, expected)
    for item in items(Slopes):
        setting = SWEEPS[item.sweep].setting

        def slope(where: str, row: Mapping[str, str], setting: str = setting) -> str:
            strategy = _one_of(where, row, "strategy", PAPER_ORDER)
            _one_of(where, row, "setting", (setting,))
            _number(where, row, "slope", at_least=None)
            return strategy

        _check_file(repo, f"{item.name}.csv", SLOPE_COLUMNS, slope, list(PAPER_ORDER))
    for item in items(NetworkTable):

        def network(where: str, row: Mapping[str, str]) -> str:
            name = _one_of(where, row, "network", tuple(NET_TYPES))
            activation, sae = NET_TYPES[name]
            _one_of(where, row, "activation", (activation,))
            _one_of(where, row, "sae", ("true" if sae else "false",))
            for c in NETWORK_COLUMNS[3:]:
                _number(where, row, c, at_least=0)
            return name

        _check_file(repo, f"{item.name}.csv", NETWORK_COLUMNS, network, list(NET_TYPES))


# -- the config against its schema -----------------------------------------------------------


def _key(path: Any) -> str:
    return ".".join(str(p) for p in path) or "the config"


def _non_finite(value: Any, path: tuple = ()) -> tuple | None:
    """The path of the first NaN or infinite number in a config, or None."""
    if isinstance(value, float) and not math.isfinite(value):
        return path
    if isinstance(value, Mapping):
        items_ = value.items()
    elif isinstance(value, list | tuple):
        items_ = enumerate(value)
    else:
        return None
    for k, v in items_:
        found = _non_finite(v, (*path, k))
        if found is not None:
            return found
    return None


def check_config(config: Mapping[str, Any], schema: str | os.PathLike) -> None:
    """The config against the workflow's JSON schema, with one short message naming the key
    (a misspelled key, a value out of its range, a wrong type); NaN and infinite numbers,
    which JSON Schema's ranges let through, are refused first."""
    import jsonschema
    import yaml

    bad = _non_finite(config)
    if bad is not None:
        value = config
        for k in bad:
            value = value[k]
        raise ConfigError(f"{_key(bad)}: {value!r} is not a finite number")
    with open(schema) as f:
        doc = yaml.safe_load(f)
    validator = jsonschema.validators.validator_for(doc)(doc)
    error = jsonschema.exceptions.best_match(validator.iter_errors(dict(config)))
    if error is not None:
        message = " ".join(error.message.split())
        if len(message) > 160:
            message = message[:157] + "..."
        raise ConfigError(f"{_key(error.absolute_path)}: {message}")
