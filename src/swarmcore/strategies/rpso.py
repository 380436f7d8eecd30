"""RPSO, Robotic PSO (Couceiro et al. 2011, the paper's ref. [24]) with a random component.

Paper §2 and §5.1: PSO's velocity update with an obstacle-avoidance term, plus a random
component against local oscillations; w = 3.0, c1 = 1.0 (cognitive), c2 = 2.0 (social),
c3 = 0.1 (random). The update and every choice where the paper is silent are in
:mod:`swarmcore.strategies.pso`; in short (docs/world.md §5.2):

    v <- w v + c1 r1 (pbest - x) + c2 r2 (gbest - x) + c3 r3 V u,  move V along v

with pbest the best of the robot's 10 history records and its position, gbest the best of
the robot and its neighbours within the communication radius (a neighbourhood best, as the
paper's local communication requires), u a random unit vector.

The obstacle term: the paper applies one avoidance rule to every strategy (§5.2, ref. [11]),
so RPSO's own obstacle term is the engine's perpendicular push (:func:`swarmcore.action._avoid`),
applied after the decision, rather than a fourth attraction term in the velocity.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from ..states import SEARCH
from . import pso
from .base import Step, Strategy

#: w, c1, c2, c3: the paper's §5.1 values; random_scale, per_axis: our choices (see
#: :mod:`swarmcore.strategies.pso`).
DEFAULTS: dict[str, Any] = {
    "w": 3.0,
    "c1": 1.0,
    "c2": 2.0,
    "c3": 0.1,
    "random_scale": 5.0,
    "per_axis": True,
}

_NO_MEMORY = pso.dummy_memory(1, 1)  # RPSO's inertia is fixed: no A-RPSO memory to pass


@dataclass
class RPSO(Strategy):
    """RPSO with a neighbourhood best and a random component (see the module docstring)."""

    name: ClassVar[str] = "rpso"
    defaults: ClassVar[dict[str, Any]] = dict(DEFAULTS)
    initial_state: ClassVar[int] = SEARCH

    def decide(self, step: Step) -> None:
        p = self.params
        wd = step.world
        pso.decide_all(
            step.feat, step.fit, step.x, step.y, step.keys, step.active, step.it,
            float(p["w"]), float(p["c1"]), float(p["c2"]), float(p["c3"]),
            float(p["random_scale"]), bool(p["per_axis"]), False, 0.0, 0.0, 0.0,
            _NO_MEMORY, wd.sense_radius, wd.target_radius, wd.speed,
            step.heading, step.next_state, step.speed,
        )  # fmt: skip
