"""The velocity update shared by RPSO and A-RPSO (paper §2 and §5.1; docs/world.md §5-6).

One kernel serves both: RPSO passes a fixed inertia ``w``; A-RPSO (``adaptive``) computes a
per-robot inertia every iteration from the evolutionary speed ``h`` and the aggregation
degree ``s`` (Yang et al. 2007, the paper's ref. [36]), adapted to maximisation:

    h_i = min(pb_prev, pb_now) / max(pb_prev, pb_now)      (1 when both are 0)
    s_i = min(F_best, F_mean) / max(F_best, F_mean)          (1 when F_best is 0)
    w_i = w_ini - alpha (1 - h_i) + beta s_i

where pb is the robot's best remembered fitness (its 10 history records and its current
fitness) and F_best, F_mean the best and the mean current fitness of the robot and its
neighbours within the communication radius (the paper's "subpopulations by limiting the
communication range").

Velocity update (per robot i, positions as offsets from the robot, so x_i = 0):

    v <- w v + c1 r1 * (pbest - x_i) + c2 r2 * (gbest - x_i) + c3 r3 S u

The robot then moves the world's speed V along v (a robot moves at full speed, §3.2).

Choices where the paper is silent (docs/world.md §5.2, §6.2, calibrated there and
here):

* v is the robot's last displacement (Table 1 dims 2-3: length V, 0 after collecting, and
  turned by the border and obstacle rules). With w = 3 > 1 a velocity kept unclamped would
  grow without bound, so the velocity is capped at the maximum speed as in the original
  RPSO; capping to V and moving at V are the same thing here.
* pbest is the best of the robot's current position and its 10 history records; a history
  record counts only if its fitness is strictly higher than the current one (ties: the most
  recent record, which sensing reports), so with no gradient the term is 0. Defaulting to an
  old record when all are 0 would pull robots back to where they were.
* gbest is the best of the robot and its neighbours within the communication radius; a
  neighbour counts only if strictly better than the robot itself (ties between neighbours:
  the nearest). A whole-swarm gbest made the swarm chase one target at a time (mI ~ 780 in
  the prototype), and defaulting to another robot at equal fitness clumps the swarm.
* r1 and r2 are drawn per axis (``per_axis``, standard PSO's element-wise random vectors);
  with one number per term instead, mI came out 4-10 % higher (200 episodes: 362/305/272/
  255 at N = 25/50/100/200 against 336/288/258/240 per axis). r3 is one number; u is a
  random unit vector (one of :data:`common.N_DIRECTIONS` evenly spaced ones, looked up
  rather than computed with a cosine and a sine) and S (``random_scale``) its length, 5 =
  the robot's speed, so the random term is at most c3 S = 0.5 long (larger S did not help:
  20 changed little and 150 made mI 70 % worse).
* a robot whose v is exactly zero (all terms cancel) takes a random heading; headings come
  from :func:`common.fast_atan2` (libm's atan2 cost as much as the rest of the update),
  computed by its branch-free twin :func:`common.heading_of` in a vectorised loop.
* the target rules of every strategy come first (:func:`common.target_rule`).

Random numbers: stream slots 8 (r1, x axis), 12 (r1, y axis), 9 (r2, x), 13 (r2, y),
10 (r3), 11 (the angle of u and of a random heading).
"""

from __future__ import annotations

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
    F_NB,
    F_NBEST_F,
    F_NBEST_X,
    F_NBEST_Y,
    F_TGT_X,
    F_TGT_Y,
    F_VX,
    F_VY,
)
from ..states import PROCESSING, SEARCH
from .common import (
    COLLECT,
    GO_TO_TARGET,
    TWO_PI,
    heading_of,
    neighbour_fitness_sum,
    random_direction,
    target_rule_args,
    wrap_select,
)

SLOT_R1 = 8
SLOT_R2 = 9
SLOT_R3 = 10
SLOT_ANGLE = 11
SLOT_R1Y = 12
SLOT_R2Y = 13


@nb.njit(inline="always", cache=True)
def evolution_speed(pb_prev, pb_now):
    """Yang's h for maximisation with fitness >= 0: min/max of two successive pbest values."""
    hi = max(pb_prev, pb_now)
    if hi <= 0.0:
        return 1.0
    return min(pb_prev, pb_now) / hi


@nb.njit(inline="always", cache=True)
def aggregation_degree(f_best, f_mean):
    """Yang's s for maximisation with fitness >= 0: min/max of the best and mean fitness."""
    hi = max(f_best, f_mean)
    if hi <= 0.0:
        return 1.0
    return min(f_best, f_mean) / hi


@nb.njit(inline="always", cache=True)
def adaptive_inertia(w_ini, alpha, beta, h, s):
    """w_i = w_ini - alpha (1 - h) + beta s (Yang et al. 2007, A-RPSO's inertia)."""
    return w_ini - alpha * (1.0 - h) + beta * s


@nb.njit(inline="always", cache=True)
def velocity(f, w, c1, c2, c3, r1x, r1y, r2x, r2y, r3, rvx, rvy):
    """The PSO velocity of one robot from its feature row; returns (vx, vy)."""
    pbx = 0.0
    pby = 0.0
    if f[F_HIST_N] > 0.0 and f[F_HBEST_F] > f[F_FIT]:
        pbx = f[F_HBEST_X]
        pby = f[F_HBEST_Y]
    gbx = 0.0
    gby = 0.0
    if f[F_NB] > 0.0 and f[F_NBEST_F] > f[F_FIT]:
        gbx = f[F_NBEST_X]
        gby = f[F_NBEST_Y]
    vx = w * f[F_VX] + c1 * r1x * pbx + c2 * r2x * gbx + c3 * r3 * rvx
    vy = w * f[F_VY] + c1 * r1y * pby + c2 * r2y * gby + c3 * r3 * rvy
    return vx, vy


@nb.njit(error_model="numpy", cache=True)
def decide_all(
    feat, fit, x, y, keys, active, it,
    w, c1, c2, c3, rscale, per_axis, adaptive, w_ini, alpha, beta, pb_prev,
    sense_radius, target_radius, speed,
    out_heading, out_state, out_speed,
):  # fmt: skip
    """RPSO (``adaptive`` False, inertia ``w``) or A-RPSO (inertia from w_ini, alpha, beta).

    ``pb_prev`` (E, N) is A-RPSO's memory of each robot's previous best remembered fitness;
    it is updated in place (RPSO passes any array, which is not touched).

    Per episode three loops: the random numbers of every robot, the rules robot by robot
    (which leave each heading as the arguments of :func:`common.heading_of`), then the
    headings; the first and the last have no branches and vectorise. The numbers are those
    of one loop doing it all (a robot's random numbers do not depend on whether it uses them).
    """
    n_ep, n_rob = fit.shape
    r2max = sense_radius * sense_radius
    r1x = np.empty(n_rob)
    r1y = np.empty(n_rob)
    r2x = np.empty(n_rob)
    r2y = np.empty(n_rob)
    r3 = np.empty(n_rob)
    ra = np.empty(n_rob)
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
            r1x[i] = uniform_at(base, SLOT_R1)
            r2x[i] = uniform_at(base, SLOT_R2)
            r3[i] = uniform_at(base, SLOT_R3)
            ra[i] = uniform_at(base, SLOT_ANGLE)
            r1y[i] = uniform_at(base, SLOT_R1Y)
            r2y[i] = uniform_at(base, SLOT_R2Y)
        for i in range(n_rob):
            f = feat[e, i]
            at_rest[i] = False
            if adaptive:
                # Evolutionary speed: this iteration's best remembered fitness against the
                # last one; the memory is updated for every robot, collecting or not.
                pb_now = f[F_FIT]
                if f[F_HIST_N] > 0.0 and f[F_HBEST_F] > pb_now:
                    pb_now = f[F_HBEST_F]
                h = evolution_speed(pb_prev[e, i], pb_now)
                pb_prev[e, i] = pb_now
            mode, ty, tx = target_rule_args(
                f[F_FOUND], f[F_TGT_X], f[F_TGT_Y], f[F_VX], f[F_VY], target_radius
            )
            out_speed[e, i] = speed
            if mode == COLLECT or mode == GO_TO_TARGET:
                hy[i] = ty
                hx[i] = tx
                out_state[e, i] = PROCESSING
                continue
            wi = w
            if adaptive:
                # Aggregation degree over the robot and its neighbours (its subpopulation).
                f_best = f[F_FIT]
                if f[F_NB] > 0.0 and f[F_NBEST_F] > f_best:
                    f_best = f[F_NBEST_F]
                s = 1.0
                if f_best > 0.0:
                    tot = neighbour_fitness_sum(xe, ye, fe, i, r2max)
                    s = aggregation_degree(f_best, tot / (f[F_NB] + 1.0))
                wi = adaptive_inertia(w_ini, alpha, beta, h, s)
            ux, uy = random_direction(ra[i])
            rvx = rscale * ux
            rvy = rscale * uy
            if per_axis:
                vx, vy = velocity(
                    f, wi, c1, c2, c3, r1x[i], r1y[i], r2x[i], r2y[i], r3[i], rvx, rvy
                )
            else:
                vx, vy = velocity(
                    f, wi, c1, c2, c3, r1x[i], r1x[i], r2x[i], r2x[i], r3[i], rvx, rvy
                )
            # A robot whose v is exactly zero takes a random heading.
            at_rest[i] = vx == 0.0 and vy == 0.0
            hy[i] = vy
            hx[i] = vx
            out_state[e, i] = SEARCH
        for i in range(n_rob):
            h_rand = wrap_select(TWO_PI * ra[i])
            h_v = heading_of(hy[i], hx[i])
            out_heading[e, i] = h_rand if at_rest[i] else h_v


def dummy_memory(n_ep: int, n_rob: int) -> np.ndarray:
    """A placeholder ``pb_prev`` for RPSO, which keeps no memory of its own."""
    return np.zeros((n_ep, n_rob))
