"""The paper's idealised world (§3.2): map, targets and their ring-shaped fitness fields.

Every default below is our reading of the paper; docs/design.md §3 lists them. All of them are
fields of :class:`World`, so a config can change any one.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numba as nb
import numpy as np

from . import rng
from .errors import ParameterError

#: Labels of the seed tree (see :mod:`swarmcore.rng`): maps, runs.
MAP_LABEL = 0
RUN_LABEL = 1


@dataclass(frozen=True)
class World:
    """Parameters of the world. Lengths in map units, times in iterations."""

    size: float = 1000.0  # side of the square map (§3.2)
    robots: int = 50  # N, population (§3.2: typical 50)
    targets: int = 10  # M, uniform over the map
    collect: int = 10  # units of work a target needs ("collection times")
    sense_radius: float = 20.0  # sensing = communication radius (§3.2)
    target_radius: float = 20.0  # r_t: a target within it is perceived and can be worked on
    ring_width: float = 5.0  # fitness rings are 5 wide (§3.2)
    rings: int = 40  # 40 at the centre down to 1 in the outermost ring
    speed: float = 5.0  # maximum distance per iteration (§3.2)
    memory: int = 10  # history records (position, fitness) kept (§3.2)
    # The start "dot array" of Fig. 2. The paper gives no spacing; docs/design.md §3 suggested 2,
    # but at 2 RPSO and A-RPSO flatten at large populations (from a 200-robot grid 28 wide a
    # robot still has ~136 neighbours at iteration 20, so all follow one best): at 5 their
    # population sweep deviates 5.3% / 4.3% from Table 4 on average instead of 10.1% /
    # 10.4%, PFSMS 0.9% instead of 1.7% (docs/deviations.md).
    grid_spacing: float = 5.0
    max_iters: int = 3000  # iteration cap; episodes that reach it are censored
    obstacles: int = 0  # 1 x 1 obstacle cells at random (Fig. 8-9)
    obstacle_push: float = 1.5  # size of the perpendicular avoidance push (ROBIO 2014 rule)
    # steps ahead the avoidance rule tests for a cell: 1, the step itself (action._avoid)
    obstacle_lookahead: float = 1.0

    def __post_init__(self) -> None:
        checks = {
            "robots": self.robots >= 1,
            "targets": self.targets >= 1,
            "collect": self.collect >= 1,
            "size": self.size > 0,
            "sense_radius": self.sense_radius > 0,
            "target_radius": self.target_radius >= 0,
            "ring_width": self.ring_width > 0,
            "rings": self.rings >= 1,
            "speed": self.speed > 0,
            "memory": self.memory >= 1,
            "grid_spacing": self.grid_spacing >= 0,
            "max_iters": self.max_iters >= 1,
            "obstacles": self.obstacles >= 0,
            "obstacle_push": self.obstacle_push > 0,
            "obstacle_lookahead": self.obstacle_lookahead >= 1,
        }
        for name, ok in checks.items():
            if not ok:
                raise ParameterError(
                    f"{name}={getattr(self, name)!r} is out of range ({_RANGES[name]})"
                )
        # The paper places robots on a grid inside the map (Fig. 2) and obstacles where they
        # do not trap a robot at t = 0; settings that allow neither are refused here, before
        # any simulation, rather than discovered as robots off the map or an endless
        # placement loop in make_map.
        span = (math.ceil(math.sqrt(self.robots)) - 1) * self.grid_spacing
        if span > self.size:
            raise ParameterError(
                f"grid_spacing={self.grid_spacing!r}: the start grid of robots={self.robots} "
                f"is {span:g} wide, more than the map's size={self.size!r}"
            )
        if self.obstacles:
            free = obstacle_room(self)
            if free < MIN_OBSTACLE_ROOM * (self.size - 1.0) ** 2 or self.obstacles > free:
                raise ParameterError(
                    f"obstacles={self.obstacles}: the start grid of robots={self.robots} "
                    f"(grid_spacing={self.grid_spacing!r}) leaves {max(free, 0.0):.0f} free "
                    f"cells of the map's size={self.size!r} to place them in"
                )

    @property
    def influence_radius(self) -> float:
        return self.rings * self.ring_width

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in fields(cls)]


_RANGES = {
    "robots": "an integer >= 1",
    "targets": "an integer >= 1",
    "collect": "an integer >= 1",
    "size": "> 0",
    "sense_radius": "> 0",
    "target_radius": ">= 0",
    "ring_width": "> 0",
    "rings": "an integer >= 1",
    "speed": "> 0",
    "memory": "an integer >= 1",
    "grid_spacing": ">= 0",
    "max_iters": "an integer >= 1",
    "obstacles": "an integer >= 0",
    "obstacle_push": "> 0",
    "obstacle_lookahead": ">= 1 (1: the step itself)",
}


@nb.njit(inline="always", cache=True)
def fitness_at(x, y, tx, ty, alive, ring_width, rings):
    """Integer ring fitness at (x, y): ceil((R - d) / w) for the best uncollected target.

    R = rings * w. 40 in [0, 5), 1 in [195, 200), 0 beyond (§3.2); where fields overlap
    the largest value counts (§3.1).
    """
    big_r = rings * ring_width
    big_r2 = big_r * big_r
    best = 0.0
    for j in range(tx.shape[0]):
        if not alive[j]:
            continue
        dx = x - tx[j]
        dy = y - ty[j]
        d2 = dx * dx + dy * dy
        if d2 < big_r2:
            v = math.ceil((big_r - math.sqrt(d2)) / ring_width)
            if v > best:
                best = v
    return best


#: Obstacles need at least this fraction of the map outside the start grid's margin, so that
#: their rejection sampling in :func:`make_map` ends after a bounded number of draws.
MIN_OBSTACLE_ROOM = 0.01
#: :func:`make_map` gives up after this many times the expected number of draws.
MAX_DRAWS_FACTOR = 100


def _start_box(world: World) -> tuple[np.ndarray, np.ndarray]:
    """The start grid's bounding box widened by a step and a cell: no obstacle cell may
    overlap it (a robot's first move must be free)."""
    gx, gy = start_grid(world)
    margin = world.speed + 1.0
    return np.array([gx.min(), gy.min()]) - margin, np.array([gx.max(), gy.max()]) + margin


def obstacle_room(world: World) -> float:
    """The area, in unit cells, where an obstacle's lower-left corner may fall: the square
    [0, size - 1]^2 of :func:`make_map`'s draws less the start grid's box."""
    side = world.size - 1.0
    if side <= 0:
        return 0.0
    lo, hi = _start_box(world)
    overlap = np.clip(np.minimum(hi, side) - np.maximum(lo - 1.0, 0.0), 0.0, None)
    return float(side * side - overlap[0] * overlap[1])


def start_grid(world: World) -> tuple[np.ndarray, np.ndarray]:
    """The start formation: a square grid of ceil(sqrt(N)) columns centred on the map."""
    n = world.robots
    cols = int(math.ceil(math.sqrt(n)))
    rows = int(math.ceil(n / cols))
    i = np.arange(n)
    cx = (i % cols - (cols - 1) / 2.0) * world.grid_spacing + world.size / 2.0
    cy = (i // cols - (rows - 1) / 2.0) * world.grid_spacing + world.size / 2.0
    return cx.astype(np.float64), cy.astype(np.float64)


@dataclass(frozen=True)
class Map:
    """One map: targets (and obstacle cells) fixed by ``(seed, map index)``."""

    targets: np.ndarray  # (M, 2)
    obstacles: np.ndarray  # (K, 2) lower-left corners of 1 x 1 cells


def make_map(world: World, seed: int, index: int) -> Map:
    """Targets i.i.d. uniform over the map; obstacles uniform, kept off the start grid."""
    g = rng.stream(seed, MAP_LABEL, index)
    targets = g.uniform(0.0, world.size, size=(world.targets, 2))
    obstacles = np.empty((0, 2))
    if world.obstacles:
        lo, hi = _start_box(world)
        # World admits only settings where a draw lands outside the box with probability
        # p >= MIN_OBSTACLE_ROOM; MAX_DRAWS_FACTOR times the expected obstacles / p draws
        # bounds the loop, and is in practice never reached.
        p = obstacle_room(world) / (world.size - 1.0) ** 2
        budget = int(MAX_DRAWS_FACTOR * world.obstacles / p) + MAX_DRAWS_FACTOR
        cells = []
        for _ in range(budget):
            if len(cells) == world.obstacles:
                break
            c = g.uniform(0.0, world.size - 1.0, size=2)
            if np.all(c + 1.0 >= lo) and np.all(c <= hi):
                continue  # a cell on the start formation would trap robots at t = 0
            cells.append(c)
        if len(cells) < world.obstacles:
            raise ParameterError(
                f"obstacles={world.obstacles}: only {len(cells)} placed in {budget} draws"
            )
        obstacles = np.array(cells)
    return Map(targets=targets, obstacles=obstacles)
