"""TFS, Triangle Formation Search (Li & Tan, ICSI 2016, the paper's ref. [32]).

Paper §2: the swarm is divided into three-robot teams as far as possible, each roughly an
equilateral triangle of a leader and two members; the leader chooses the direction and the
members follow and keep the formation; an initial diffusion stage adds exploration; a
triangulation of the three members' fitness estimates the gradient. §5.1 only says "the
same parameters as in [32]", which we do not have; the values below are the calibrated
reconstruction of docs/world.md §4.2 and every one is a parameter.

Per team (leader L, followers), per iteration:

0. Target rules, per team: a member that perceives a target within r_t collects it
   (PROCESSING, stays); the others of a team that knows a target all head straight for it
   (PROCESSING). The team's target is the first one perceived by a member (leader first,
   then the followers in order), else the first one reported to a member by a neighbour.
1. Diffusion (state DIFFUSION, the leader keeps its heading): the initial stage, iterations
   1..``diffusion_iters``, with the leader of team k of n_t heading 2 pi k / n_t +
   U(-jitter, jitter); and, after each target of the team has vanished, a new stage of
   ``rediffusion_iters`` iterations with the leader heading into the least crowded of its
   four sectors (Table 1 dims 8-11, :func:`common.least_crowded_heading`).
2. Search (state SEARCH): g = triangulation (docs/world.md §2.3,
   :func:`common.triangulate`) of the leader's and the two core followers' positions and
   fitness; heading <- unit(inertia heading + g); with no gradient the heading stays.
3. Border: before moving, a heading component that would take the leader off the map is
   reflected (a reflection after the move made teams slide along walls and stall).
4. The leader moves the full speed V. Follower r (1, 2, ...) aims at its slot behind the
   leader's new position: ``row * side * sqrt(3)/2`` behind along the heading and
   ``+side/2`` (odd r) or ``-side/2`` (even r) to its left, row = 1 for r = 1, 2, row 2 for
   r = 3, 4 (the N mod 3 extra followers of the last team stack further back); it moves
   towards the slot at min(V, distance), the slot clipped to the map.

Choices where the paper is silent:

* teams are fixed: robots 3k, 3k+1, 3k+2 form team k (neighbours in the start grid), 3k
  leads; the N mod 3 leftovers join the last team as extra followers; with N < 3 one team;
* team members share their positions, fitness and target reports whatever their distance
  (a team is a unit; in formation its members stay within 2 side lengths, inside the
  communication radius 20, except briefly after a target);
* the re-diffusion after a target (step 1) is ours. Without it, the teams that climbed one
  field met at its target and left it together along the same line, recruited each other
  through target reports and swept the map as one cluster: 200 episodes gave mI 312/246/
  213/197 at N = 25/50/100/200 (paper 317/212/164/141). With 30 iterations of re-diffusion
  327/215/166/146; with 10, 305/203/-/151 (100 episodes). The teams keep their members;
  the followers return to their slots;
* side 10, inertia 0.3, a 30-iteration diffusion stage with jitter 0.2 rad (the calibrated
  reconstruction of docs/world.md §4.2); followers are capped at the world's speed
  V like every robot (slowing the leader to let followers keep up was worse there);
* a team of fewer than 3 robots triangulates with the leader's best and worst history
  records in place of the missing followers.

Memory (E, N), used at the leaders' indices only: ``head`` the leader's heading, ``left``
the iterations of diffusion left, ``busy`` whether the team had a target last iteration.
Random numbers: stream slot 8 of each leader at iteration 1 (the diffusion jitter), slots 9
and 10 at a re-diffusion (angle within the sector, tie between sectors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numba as nb
import numpy as np

from ..rng import robot_stream, uniform, uniform_at
from ..sensing import (
    F_DOWN,
    F_FOUND,
    F_HBEST_F,
    F_HBEST_X,
    F_HBEST_Y,
    F_HWORST_F,
    F_HWORST_X,
    F_HWORST_Y,
    F_LEFT,
    F_RIGHT,
    F_TGT_X,
    F_TGT_Y,
    F_UP,
    F_VX,
    F_VY,
)
from ..states import DIFFUSION, PROCESSING, SEARCH
from .base import Step, Strategy
from .common import (
    COLLECT,
    TWO_PI,
    fast_atan2,
    least_crowded_heading,
    target_rule,
    triangulate,
    wrap_heading,
)

DEFAULTS: dict[str, Any] = {
    "side": 10.0,
    "diffusion_iters": 30,
    "rediffusion_iters": 30,
    "jitter": 0.2,
    "inertia": 0.3,
}

SLOT_JITTER = 8
SLOT_REDIFFUSE = 9  # and 10
SQRT3_2 = math.sqrt(3.0) / 2.0


@nb.njit(inline="always", cache=True)
def n_teams(n_rob):
    """Number of teams: N // 3, at least 1."""
    return max(1, n_rob // 3)


@nb.njit(inline="always", cache=True)
def team_bounds(k, n_rob):
    """Robots [lo, hi) of team k; lo is the leader."""
    nt = n_teams(n_rob)
    lo = 3 * k
    hi = n_rob if k == nt - 1 else lo + 3
    return lo, hi


@nb.njit(inline="always", cache=True)
def follower_slot(px, py, hx, hy, rank, side):
    """Slot of follower ``rank`` (1, 2, ...) behind a leader at (px, py) with unit heading (hx, hy).

    Rank 1 and 2 complete the equilateral triangle of side ``side``; ranks 3, 4 form the next
    row back, and so on. Odd ranks sit to the leader's left, even ranks to its right.
    """
    row = (rank + 1) // 2
    back = row * side * SQRT3_2
    lat = 0.5 * side if rank % 2 == 1 else -0.5 * side
    # left normal of the heading: (-hy, hx)
    return px - back * hx - lat * hy, py - back * hy + lat * hx


@nb.njit(inline="always", cache=True)
def reflect_heading(x, y, h, step, size):
    """``h`` with each component reversed that would take a step of ``step`` off the map."""
    cx = math.cos(h)
    cy = math.sin(h)
    nx = x + step * cx
    ny = y + step * cy
    if nx < 0.0 or nx > size:
        cx = -cx
    if ny < 0.0 or ny > size:
        cy = -cy
    return wrap_heading(fast_atan2(cy, cx))


@nb.njit(cache=True)
def decide_all(
    feat, x, y, fit, seen, tx, ty, keys, active, it, head, left, busy,
    side, diffusion_iters, rediffusion_iters, jitter, inertia, target_radius, speed, size,
    out_heading, out_state, out_speed,
):  # fmt: skip
    """TFS for every team of every live episode (see the module docstring)."""
    n_ep, n_rob = fit.shape
    nt = n_teams(n_rob)
    for e in range(n_ep):
        if not active[e]:
            continue
        xe = x[e]
        ye = y[e]
        fe = fit[e]
        for k in range(nt):
            lo, hi = team_bounds(k, n_rob)
            # 0. The team's target: perceived by a member first, else reported to one.
            has_t = False
            ttx = 0.0
            tty = 0.0
            for m in range(lo, hi):
                if seen[e, m] >= 0:
                    has_t = True
                    ttx = tx[e, seen[e, m]]
                    tty = ty[e, seen[e, m]]
                    break
            if not has_t:
                for m in range(lo, hi):
                    if feat[e, m, F_FOUND] != 0.0:
                        has_t = True
                        ttx = xe[m] + feat[e, m, F_TGT_X]
                        tty = ye[m] + feat[e, m, F_TGT_Y]
                        break
            if has_t:
                busy[e, lo] = 1
                for m in range(lo, hi):
                    f = feat[e, m]
                    mode, hd = target_rule(
                        f[F_FOUND], f[F_TGT_X], f[F_TGT_Y], f[F_VX], f[F_VY], target_radius
                    )
                    out_state[e, m] = PROCESSING
                    out_speed[e, m] = speed
                    if mode == COLLECT:
                        out_heading[e, m] = hd
                    else:
                        out_heading[e, m] = wrap_heading(fast_atan2(tty - ye[m], ttx - xe[m]))
                continue
            # 1-2. The leader's heading.
            if it == 1:
                r = uniform(keys[e], it, lo, SLOT_JITTER)
                head[e, lo] = wrap_heading(TWO_PI * k / nt + (2.0 * r - 1.0) * jitter)
                left[e, lo] = diffusion_iters
            elif busy[e, lo]:
                busy[e, lo] = 0
                if rediffusion_iters > 0:
                    fl = feat[e, lo]
                    base = robot_stream(keys[e], it, lo)
                    head[e, lo] = least_crowded_heading(
                        fl[F_UP],
                        fl[F_DOWN],
                        fl[F_LEFT],
                        fl[F_RIGHT],
                        uniform_at(base, SLOT_REDIFFUSE),
                        uniform_at(base, SLOT_REDIFFUSE + 1),
                    )
                    left[e, lo] = rediffusion_iters
            h = head[e, lo]
            if left[e, lo] > 0:
                left[e, lo] -= 1
                st = DIFFUSION
            else:
                st = SEARCH
                fl = feat[e, lo]
                if hi - lo >= 3:
                    gx, gy, ok = triangulate(
                        0.0, 0.0, fe[lo],
                        xe[lo + 1] - xe[lo], ye[lo + 1] - ye[lo], fe[lo + 1],
                        xe[lo + 2] - xe[lo], ye[lo + 2] - ye[lo], fe[lo + 2],
                    )  # fmt: skip
                elif hi - lo == 2:
                    gx, gy, ok = triangulate(
                        0.0, 0.0, fe[lo],
                        xe[lo + 1] - xe[lo], ye[lo + 1] - ye[lo], fe[lo + 1],
                        fl[F_HWORST_X], fl[F_HWORST_Y], fl[F_HWORST_F],
                    )  # fmt: skip
                else:
                    gx, gy, ok = triangulate(
                        0.0, 0.0, fe[lo],
                        fl[F_HBEST_X], fl[F_HBEST_Y], fl[F_HBEST_F],
                        fl[F_HWORST_X], fl[F_HWORST_Y], fl[F_HWORST_F],
                    )  # fmt: skip
                if ok:
                    dx = inertia * math.cos(h) + gx
                    dy = inertia * math.sin(h) + gy
                    if dx * dx + dy * dy > 1e-18:
                        h = fast_atan2(dy, dx)
            # 3. Border: reflect before moving.
            h = reflect_heading(xe[lo], ye[lo], h, speed, size)
            head[e, lo] = h
            out_heading[e, lo] = h
            out_state[e, lo] = st
            out_speed[e, lo] = speed
            # 4. Followers aim at their slots behind the leader's next position.
            hx = math.cos(h)
            hy = math.sin(h)
            px = xe[lo] + speed * hx
            py = ye[lo] + speed * hy
            for m in range(lo + 1, hi):
                sx, sy = follower_slot(px, py, hx, hy, m - lo, side)
                sx = min(max(sx, 0.0), size)
                sy = min(max(sy, 0.0), size)
                dx = sx - xe[m]
                dy = sy - ye[m]
                d = math.sqrt(dx * dx + dy * dy)
                out_state[e, m] = st
                if d < 1e-12:
                    out_heading[e, m] = h
                    out_speed[e, m] = 0.0
                else:
                    out_heading[e, m] = wrap_heading(fast_atan2(dy, dx))
                    out_speed[e, m] = min(speed, d)


@dataclass
class TFS(Strategy):
    """Triangle Formation Search (see the module docstring)."""

    name: ClassVar[str] = "tfs"
    defaults: ClassVar[dict[str, Any]] = dict(DEFAULTS)
    initial_state: ClassVar[int] = DIFFUSION

    def init_memory(self, n_ep: int, n_rob: int) -> dict[str, np.ndarray]:
        return {
            "head": np.zeros((n_ep, n_rob)),
            "left": np.zeros((n_ep, n_rob), dtype=np.int64),
            "busy": np.zeros((n_ep, n_rob), dtype=np.int8),
        }

    def decide(self, step: Step) -> None:
        p = self.params
        wd = step.world
        decide_all(
            step.feat, step.x, step.y, step.fit, step.seen, step.tx, step.ty, step.keys,
            step.active, step.it, step.memory["head"], step.memory["left"], step.memory["busy"],
            float(p["side"]), int(p["diffusion_iters"]), int(p["rediffusion_iters"]),
            float(p["jitter"]), float(p["inertia"]),
            wd.target_radius, wd.speed, wd.size, step.heading, step.next_state, step.speed,
        )  # fmt: skip
