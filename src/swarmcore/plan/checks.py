"""Config checks that the schema cannot express: they need swarmcore's own knowledge (the
strategies and their parameters, the training recipe, which seeds must differ). Each
raises :class:`~swarmcore.errors.ConfigError` with a message that names the key."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import ConfigError
from ..metrics import LEARNED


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
                "(trained) and 'rnse' (evolved)"
            )
        if name not in REGISTRY:
            known = ", ".join(sorted(set(REGISTRY) - {"mlp"}) + sorted(LEARNED))
            raise ConfigError(f"strategies: {name!r} is not a swarmcore strategy (known: {known})")
        try:
            out[name] = dict(make(name, **(overrides.get(name) or {})).params)
        except ValueError as exc:  # UnknownStrategyError, ParameterError
            raise ConfigError(f"strategy_params: {exc}") from None
    return out


def check_learning(config: Mapping[str, Any]) -> None:
    """The seeds of stages 1 and 2 differ from the sweeps' (a network scored on the maps it
    learnt from would be flattered), the training recipe is one swarmcore can run, and the
    network type RNS is chosen from is trained."""
    from ..errors import ParameterError
    from ..learning import train_config

    if int(config["dataset"]["seed"]) == int(config["seed"]):
        raise ConfigError(
            f"dataset.seed: {config['dataset']['seed']} is also 'seed'; the networks would be "
            "scored on the maps they were trained on (use another seed)"
        )
    if int(config["evolve"]["fitness"]["seed"]) == int(config["seed"]):
        raise ConfigError(
            "evolve.fitness.seed: equal to 'seed'; RNSE would be measured on its fitness maps "
            "(use another seed)"
        )
    tr = config["train"]
    try:
        train_config({"net_type": tr["types"][0], **tr["config"]})
    except (ParameterError, TypeError) as exc:
        raise ConfigError(f"train.config: {exc}") from None
    if config["select"] not in tr["types"]:
        raise ConfigError(f"select: {config['select']!r} is not one of train.types {tr['types']}")
