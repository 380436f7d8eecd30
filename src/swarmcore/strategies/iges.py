"""IGES, the Improved Group Explosion Strategy (Zheng et al. 2014, the paper's ref. [38]).

Paper §2: GES's groups form from each robot's perception range; IGES "combines four simple
sub-strategies", moves towards the centre of all best members (not a random one of them),
and moves away from the group centre when the group is larger than a threshold or all its
members share one fitness value. §5.1: group size threshold 5.

Per robot i, with its group g = {i} and its neighbours within the sensing radius, c the
centre of g, v the unit previous heading (docs/world.md §3.3, calibrated there):

0. target rules of every strategy (:func:`common.target_rule`): collect within r_t, else go
   to a target a neighbour reports;
1. lone robot (|g| = 1): d = v + H, H = unit(x_hbest - x_hworst) when the robot's 10
   history records differ in fitness, else 0 (it climbs on its own history);
2. large group (|g| > size): d = unit(x_i - c), explode away from the centre;
3. flat group (every member's fitness equal): d = unit(x_i - c), as 2;
4. otherwise: d = unit(c_best - x_i), c_best the centre of the members with the group's
   highest fitness;

then heading = unit(inertia v + d + noise u), u a random unit vector (one of
:data:`common.N_DIRECTIONS`), move at full speed.

Choices where the paper is silent:

* the split into the four cases above is our reading of "four sub-strategies"; the order
  of the tests (lone first, then size, then flat) decides a lone robot (its group is
  trivially flat) and a large group with a gradient (it explodes);
* a zero unit vector (i at the centre c, or i the only best member) falls back to v, as does
  c_best = x_i; H uses the best history record with the most recent of ties and the worst
  with the oldest (the sensing kernel's ties);
* inertia 0.5 and noise 0.05 (the calibrated reconstruction; the paper gives none); both are
  parameters;
* v is the unit last displacement (Table 1 dims 2-3); at the start and after collecting it is
  0 and a random heading stands in for it;
* the group is {i} and the robots within the sensing radius of i (d <= r, the sensing
  kernel's neighbours), so group sizes are per robot, not a partition of the swarm;
* the centres are computed from offsets rounded to multiples of 2**-20 (about 1e-6), which
  makes their vectorised sums exact and independent of the machine
  (:func:`common.neighbour_offset_sum`).

Random numbers: stream slots 8 (the angle of u) and 9 (the stand-in heading when v is 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numba as nb
import numpy as np

from ..rng import robot_stream, uniform_at
from ..sensing import (
    F_FIT,
    F_FOUND,
    F_HBEST_F,
    F_HBEST_X,
    F_HBEST_Y,
    F_HIST_N,
    F_HWORST_F,
    F_HWORST_X,
    F_HWORST_Y,
    F_NB,
    F_NBEST_F,
    F_NWORST_F,
    F_TGT_X,
    F_TGT_Y,
    F_VX,
    F_VY,
)
from ..states import PROCESSING, SEARCH
from .base import Step, Strategy
from .common import (
    COLLECT,
    GO_TO_TARGET,
    TWO_PI,
    heading_of,
    neighbour_offset_sum,
    random_direction,
    target_rule_args,
    wrap_select,
)

#: size: the paper's §5.1 value; inertia and noise: the calibrated reconstruction.
DEFAULTS: dict[str, Any] = {"size": 5, "inertia": 0.5, "noise": 0.05}

SLOT_NOISE = 8
SLOT_HEADING = 9

# The four sub-strategies (returned by :func:`sub_strategy`).
LONE = 1
EXPLODE_LARGE = 2
EXPLODE_FLAT = 3
TO_BEST = 4


@nb.njit(inline="always", cache=True)
def sub_strategy(n_nb, size, f_self, f_nbest, f_nworst):
    """Which of the four sub-strategies a robot uses (its group is itself and n_nb others)."""
    if n_nb == 0:
        return LONE
    if n_nb + 1 > size:
        return EXPLODE_LARGE
    if f_nbest == f_self and f_nworst == f_self:
        return EXPLODE_FLAT
    return TO_BEST


@nb.njit(inline="always", cache=True)
def _unit(x, y):
    n = math.sqrt(x * x + y * y)
    if n < 1e-12:
        return 0.0, 0.0, False
    return x / n, y / n, True


@nb.njit(error_model="numpy", cache=True)
def decide_all(
    feat, x, y, fit, keys, active, it, size, inertia, noise, sense_radius, target_radius,
    speed, out_heading, out_state, out_speed,
):  # fmt: skip
    """IGES for every robot of every live episode (see the module docstring).

    Per episode three loops: the random numbers of every robot, the rules robot by robot
    (which leave each heading as the arguments of :func:`common.heading_of`), then the
    headings; the first and the last have no branches and vectorise.
    """
    n_ep, n_rob = fit.shape
    r2max = sense_radius * sense_radius
    ra = np.empty(n_rob)
    rh = np.empty(n_rob)
    hy = np.empty(n_rob)
    hx = np.empty(n_rob)
    at_rest = np.empty(n_rob, dtype=np.bool_)
    for e in range(n_ep):
        if not active[e]:
            continue
        xe = x[e]
        ye = y[e]
        fe = fit[e]
        key = keys[e]
        for i in range(n_rob):
            base = robot_stream(key, it, i)
            ra[i] = uniform_at(base, SLOT_NOISE)
            rh[i] = uniform_at(base, SLOT_HEADING)
        for i in range(n_rob):
            f = feat[e, i]
            out_speed[e, i] = speed
            at_rest[i] = False
            mode, ty, tx = target_rule_args(
                f[F_FOUND], f[F_TGT_X], f[F_TGT_Y], f[F_VX], f[F_VY], target_radius
            )
            if mode == COLLECT or mode == GO_TO_TARGET:
                hy[i] = ty
                hx[i] = tx
                out_state[e, i] = PROCESSING
                continue
            vx, vy, moving = _unit(f[F_VX], f[F_VY])
            if not moving:
                vx, vy = random_direction(rh[i])
            case = sub_strategy(f[F_NB], size, f[F_FIT], f[F_NBEST_F], f[F_NWORST_F])
            dx = vx
            dy = vy
            if case == LONE:
                if f[F_HIST_N] > 0.0 and f[F_HBEST_F] != f[F_HWORST_F]:
                    lx, ly, ok = _unit(f[F_HBEST_X] - f[F_HWORST_X], f[F_HBEST_Y] - f[F_HWORST_Y])
                    dx += lx
                    dy += ly
            else:
                # Centre of the group (which includes i itself, at offset 0), or of its
                # members with the group's highest fitness, as offsets from robot i.
                if case == TO_BEST:
                    f_max = max(f[F_FIT], f[F_NBEST_F])
                    cnt, sx, sy = neighbour_offset_sum(xe, ye, fe, i, r2max, f_max, True)
                    ux, uy, ok = _unit(sx / cnt, sy / cnt)
                else:
                    cnt, sx, sy = neighbour_offset_sum(xe, ye, fe, i, r2max, 0.0, False)
                    ux, uy, ok = _unit(-sx / cnt, -sy / cnt)
                if ok:
                    dx = ux
                    dy = uy
            nx, ny = random_direction(ra[i])
            gx = inertia * vx + dx + noise * nx
            gy = inertia * vy + dy + noise * ny
            at_rest[i] = gx == 0.0 and gy == 0.0
            hy[i] = gy
            hx[i] = gx
            out_state[e, i] = SEARCH
        for i in range(n_rob):
            h_rand = wrap_select(TWO_PI * ra[i])
            h_g = heading_of(hy[i], hx[i])
            out_heading[e, i] = h_rand if at_rest[i] else h_g


@dataclass
class IGES(Strategy):
    """IGES with its four sub-strategies (see the module docstring)."""

    name: ClassVar[str] = "iges"
    defaults: ClassVar[dict[str, Any]] = dict(DEFAULTS)
    initial_state: ClassVar[int] = SEARCH

    def decide(self, step: Step) -> None:
        p = self.params
        wd = step.world
        decide_all(
            step.feat,
            step.x,
            step.y,
            step.fit,
            step.keys,
            step.active,
            step.it,
            float(p["size"]),
            float(p["inertia"]),
            float(p["noise"]),
            wd.sense_radius,
            wd.target_radius,
            wd.speed,
            step.heading,
            step.next_state,
            step.speed,
        )
