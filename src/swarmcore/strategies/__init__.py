"""The strategies. Each one is a :class:`Strategy`: it fills, for every robot of every live
episode, the next heading, the next state and the speed; the engine senses and acts.

Add one by subclassing :class:`Strategy` and listing it in :data:`REGISTRY`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from . import pfsms
from .common import DIFFUSION, PROCESSING, SEARCH

if TYPE_CHECKING:
    from ..engine import Step


class UnknownStrategyError(ValueError):
    pass


@dataclass
class Strategy:
    """Base class. ``params`` are the strategy's own parameters (config values)."""

    name: ClassVar[str] = ""
    defaults: ClassVar[dict[str, Any]] = {}
    initial_state: ClassVar[int] = DIFFUSION
    params: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        unknown = sorted(set(self.params) - set(self.defaults))
        if unknown:
            allowed = ", ".join(sorted(self.defaults)) or "none"
            raise UnknownStrategyError(
                f"{self.name}: unknown parameter {unknown[0]!r} (allowed: {allowed})"
            )
        self.params = {**self.defaults, **self.params}

    def init_memory(self, n_ep: int, n_rob: int) -> dict[str, np.ndarray]:
        """Per-robot memory of the strategy's own, leading axis episodes (compacted with them)."""
        return {}

    def decide(self, step: Step) -> None:
        raise NotImplementedError


@dataclass
class PFSMS(Strategy):
    name: ClassVar[str] = "pfsms"
    defaults: ClassVar[dict[str, Any]] = dict(pfsms.DEFAULTS)

    def decide(self, step: Step) -> None:
        p = self.params
        w = step.world
        pfsms.decide_all(
            step.feat, step.active, float(p["p_ini"]), float(p["w"]), float(p["t_b"]),
            w.target_radius, w.speed, step.heading, step.next_state, step.speed,
        )  # fmt: skip


# The comparison strategies subclass Strategy, so they are imported once it exists.
from .arpso import ARPSO  # noqa: E402
from .iges import IGES  # noqa: E402
from .mlp import MLP  # noqa: E402
from .rpso import RPSO  # noqa: E402
from .tfs import TFS  # noqa: E402

REGISTRY: dict[str, type[Strategy]] = {
    "pfsms": PFSMS,
    "rpso": RPSO,
    "arpso": ARPSO,
    "iges": IGES,
    "tfs": TFS,
    "mlp": MLP,
}


def names() -> list[str]:
    return sorted(REGISTRY)


def make(name: str, **params: Any) -> Strategy:
    try:
        cls = REGISTRY[name]
    except KeyError:
        raise UnknownStrategyError(
            f"strategy={name!r} is not known (allowed: {', '.join(names())})"
        ) from None
    return cls(params=params)


__all__ = [
    "Strategy",
    "PFSMS",
    "RPSO",
    "ARPSO",
    "IGES",
    "TFS",
    "REGISTRY",
    "make",
    "names",
    "SEARCH",
    "PROCESSING",
    "DIFFUSION",
]
