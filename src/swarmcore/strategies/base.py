"""What a strategy is: :class:`Step`, the arrays it reads and fills at one iteration, and
:class:`Strategy`, the interface every strategy implements. The engine and the strategies
both import this module, and it imports neither.

Every iteration the engine senses (the 30 features of Table 1), asks the strategy to fill,
for every robot of every live episode, the next heading, the next state and the speed, and
then acts (moves the robots, collects targets).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..errors import UnknownStrategyError
from ..states import DIFFUSION
from ..world import World


@dataclass
class Step:
    """What a strategy sees and fills at one iteration (arrays: leading axis = live episodes)."""

    world: World
    it: int
    feat: np.ndarray  # (E, N, 30) float64, Table 1
    fit: np.ndarray  # (E, N) fitness at each robot
    seen: np.ndarray  # (E, N) index of the target a robot perceives, -1 if none
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    state: np.ndarray
    keys: np.ndarray  # (E,) random-stream keys
    active: np.ndarray  # (E,) bool
    tx: np.ndarray
    ty: np.ndarray
    alive: np.ndarray
    memory: dict[str, np.ndarray]
    heading: np.ndarray  # out (E, N)
    next_state: np.ndarray  # out (E, N) int8
    speed: np.ndarray  # out (E, N)
    episode: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))  # batch rows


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
