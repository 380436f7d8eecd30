"""A-RPSO, Adaptive Robotic PSO (Dadgar et al. 2016, the paper's ref. [35]).

Paper §2 and §5.1: RPSO's velocity update with a per-robot inertia weight that changes
every iteration with the robot's "evolutionary speed" and the "aggregation degree" (Yang et
al. 2007, ref. [36]); the swarm is split into subpopulations by limiting communication to
the sensing radius, and a random component is added. w_ini = 1.0, c1 = 0.6 (cognitive),
c2 = 0.4 (social), alpha = 0.3, beta = 0.7, c3 = 0.1 (random).

    w_i = w_ini - alpha (1 - h_i) + beta s_i        (in [w_ini - alpha, w_ini + beta])
    v <- w_i v + c1 r1 (pbest - x) + c2 r2 (gbest - x) + c3 r3 V u,  move V along v

The formulas of h and s for maximisation, and every choice where the paper is silent, are in
:mod:`swarmcore.strategies.pso` (docs/world.md §6.2). In short: h compares the
robot's best remembered fitness now and one iteration ago; s compares the best and the mean
current fitness of the robot and its neighbours within the communication radius (Yang uses
the whole swarm; the neighbourhood is the paper's subpopulation); both are 1 when the
fitness values they compare are all 0, so a robot outside every field has w = w_ini + beta.
The robot's memory ``pb_prev`` holds its previous best remembered fitness, 0 at the start.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ..states import SEARCH
from . import pso
from .base import Step, Strategy

#: w_ini, c1, c2, alpha, beta, c3: the paper's §5.1 values; random_scale, per_axis: our
#: choices, as for RPSO (see :mod:`swarmcore.strategies.pso`).
DEFAULTS: dict[str, Any] = {
    "w_ini": 1.0,
    "c1": 0.6,
    "c2": 0.4,
    "alpha": 0.3,
    "beta": 0.7,
    "c3": 0.1,
    "random_scale": 5.0,
    "per_axis": True,
}


@dataclass
class ARPSO(Strategy):
    """A-RPSO: RPSO with Yang's adaptive per-robot inertia (see the module docstring)."""

    name: ClassVar[str] = "arpso"
    defaults: ClassVar[dict[str, Any]] = dict(DEFAULTS)
    initial_state: ClassVar[int] = SEARCH

    def init_memory(self, n_ep: int, n_rob: int) -> dict[str, np.ndarray]:
        return {"pb_prev": np.zeros((n_ep, n_rob))}

    def decide(self, step: Step) -> None:
        p = self.params
        wd = step.world
        pso.decide_all(
            step.feat, step.fit, step.x, step.y, step.keys, step.active, step.it,
            0.0, float(p["c1"]), float(p["c2"]), float(p["c3"]),
            float(p["random_scale"]), bool(p["per_axis"]), True,
            float(p["w_ini"]), float(p["alpha"]), float(p["beta"]), step.memory["pb_prev"],
            wd.sense_radius, wd.target_radius, wd.speed,
            step.heading, step.next_state, step.speed,
        )  # fmt: skip
