"""The shared action kernel: applies every strategy's (heading, state, speed) the same way.

Per robot (synchronous: all robots decided from the state at iteration t):

* the history ring buffer gets the record (position, fitness) the decision was made from;
* the state timer (Table 1 dim 1) is +1 if the state stays, else reset to 0;
* a robot whose next state is target processing and that perceives a target stays and adds
  one unit of work to it (§3.2: work is additive across robots);
* every other robot moves ``speed`` along its heading; the map border reflects position and
  heading; with obstacles, the ROBIO 2014 rule pushes the step sideways (see :func:`_avoid`).

After all robots have acted, targets whose work reached ``collect`` vanish with their field.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .states import PROCESSING

_HALF_ROBOT = 0.5  # robots are 1 x 1 squares (§3.2): keep the centre 0.5 off a cell


@nb.njit(inline="always", cache=True)
def _segment_hits_cell(x0, y0, dx, dy, cx, cy, pad):
    """Does the segment (x0, y0) -> (x0 + dx, y0 + dy) meet the cell [cx, cx+1]^2 grown by pad?"""
    lo_x = cx - pad
    hi_x = cx + 1.0 + pad
    lo_y = cy - pad
    hi_y = cy + 1.0 + pad
    t0 = 0.0
    t1 = 1.0
    if dx == 0.0:
        if x0 < lo_x or x0 > hi_x:
            return False
    else:
        a = (lo_x - x0) / dx
        b = (hi_x - x0) / dx
        if a > b:
            a, b = b, a
        t0 = max(t0, a)
        t1 = min(t1, b)
        if t0 > t1:
            return False
    if dy == 0.0:
        if y0 < lo_y or y0 > hi_y:
            return False
    else:
        a = (lo_y - y0) / dy
        b = (hi_y - y0) / dy
        if a > b:
            a, b = b, a
        t0 = max(t0, a)
        t1 = min(t1, b)
        if t0 > t1:
            return False
    return True


@nb.njit(inline="always", cache=True)
def _first_hit(x0, y0, dx, dy, obst, oid, n_obst, reach):
    """The obstacle the step meets, as its row in ``obst`` (-1: none).

    ``obst`` is sorted by x and ``oid`` holds each row's index in the map's list
    (:func:`sort_obstacles`): of several cells met, the one first in the map's list is
    returned, as a scan of that list in order would find it. Only the rows whose x lies
    within ``reach`` (with a cell of margin) are looked at; a bisection finds the first.
    """
    left = x0 - reach - 1.0
    lo = 0
    hi = n_obst
    while lo < hi:
        mid = (lo + hi) // 2
        if obst[mid, 0] < left:
            lo = mid + 1
        else:
            hi = mid
    right = x0 + reach
    hit = -1
    for q in range(lo, n_obst):
        cx = obst[q, 0]
        if cx > right:
            break
        cy = obst[q, 1]
        if abs(cx + 0.5 - x0) > reach or abs(cy + 0.5 - y0) > reach:
            continue
        earlier = hit < 0 or oid[q] < oid[hit]
        if earlier and _segment_hits_cell(x0, y0, dx, dy, cx, cy, _HALF_ROBOT):
            hit = q
    return hit


def sort_obstacles(obst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each episode's obstacle cells (E, K, 2) sorted by x, as :func:`act` reads them, and
    each sorted row's index in the map's list (E, K)."""
    oid = np.argsort(obst[:, :, 0], axis=1, kind="stable")
    return np.ascontiguousarray(np.take_along_axis(obst, oid[:, :, None], axis=1)), oid


@nb.njit(inline="always", cache=True)
def _avoid(x0, y0, dx, dy, obst, oid, n_obst, push, look):
    """Obstacle rule of the paper's ref. [11] (docs/world.md §7).

    If the step would enter an obstacle, add a push of size ``push`` perpendicular to the
    step, on the side away from the obstacle's centre, and re-normalise; up to 3 tries, then
    a turn by +90 and -90 degrees; if still blocked the robot stays. A robot therefore never
    enters an obstacle.

    "Would enter" tests the segment ``look`` steps long (``World.obstacle_lookahead``): 1,
    the step itself, is our reading of the paper's "run into obstacles with current
    velocity"; more is a robot that sees a cell coming (the sweep ``obstacle_lookahead``).
    """
    step = math.sqrt(dx * dx + dy * dy)
    if step == 0.0:
        return 0.0, 0.0
    reach = look * step + 2.0
    for _ in range(3):
        k = _first_hit(x0, y0, look * dx, look * dy, obst, oid, n_obst, reach)
        if k < 0:
            return dx, dy
        nx = -dy / step
        ny = dx / step
        ox = obst[k, 0] + 0.5 - x0
        oy = obst[k, 1] + 0.5 - y0
        if nx * ox + ny * oy > 0.0:
            nx = -nx
            ny = -ny
        dx += push * nx
        dy += push * ny
        norm = math.sqrt(dx * dx + dy * dy)
        dx *= step / norm
        dy *= step / norm
    for sgn in (1.0, -1.0):
        tx = -sgn * dy
        ty = sgn * dx
        if _first_hit(x0, y0, look * tx, look * ty, obst, oid, n_obst, reach) < 0:
            return tx, ty
    return 0.0, 0.0


@nb.njit(cache=True)
def act(
    x, y, vx, vy, state, tstate,
    hist_x, hist_y, hist_f, hist_n, hist_head,
    fit, seen, heading, next_state, speed,
    work, alive, active, obst, oid, n_obst, collect, size, push, look,
):  # fmt: skip
    """Apply one iteration's decisions to every robot of every active episode (in place)."""
    n_ep, n_rob = x.shape
    mem = hist_x.shape[2]
    for e in range(n_ep):
        if not active[e]:
            continue
        oe = obst[e]
        ie = oid[e]
        for i in range(n_rob):
            k = hist_head[e, i]
            hist_x[e, i, k] = x[e, i]
            hist_y[e, i, k] = y[e, i]
            hist_f[e, i, k] = fit[e, i]
            hist_head[e, i] = (k + 1) % mem
            if hist_n[e, i] < mem:
                hist_n[e, i] += 1
            ns = next_state[e, i]
            if ns == state[e, i]:
                tstate[e, i] += 1
            else:
                tstate[e, i] = 0
                state[e, i] = ns
            tgt = seen[e, i]
            if ns == PROCESSING and tgt >= 0:
                work[e, tgt] += 1.0
                vx[e, i] = 0.0
                vy[e, i] = 0.0
                continue
            h = heading[e, i]
            dx = speed[e, i] * math.cos(h)
            dy = speed[e, i] * math.sin(h)
            if n_obst > 0:
                dx, dy = _avoid(x[e, i], y[e, i], dx, dy, oe, ie, n_obst, push, look)
            nx = x[e, i] + dx
            ny = y[e, i] + dy
            if nx < 0.0:
                nx = -nx
                dx = -dx
            elif nx > size:
                nx = 2.0 * size - nx
                dx = -dx
            if ny < 0.0:
                ny = -ny
                dy = -dy
            elif ny > size:
                ny = 2.0 * size - ny
                dy = -dy
            if n_obst > 0 and _first_hit(nx, ny, 0.0, 0.0, oe, ie, n_obst, 2.0) >= 0:
                # A reflection off the border may land on a cell: then the robot stays.
                nx = x[e, i]
                ny = y[e, i]
                dx = 0.0
                dy = 0.0
            x[e, i] = nx
            y[e, i] = ny
            vx[e, i] = dx
            vy[e, i] = dy
        remaining = 0
        for j in range(work.shape[1]):
            if alive[e, j] and work[e, j] >= collect:
                alive[e, j] = False
            if alive[e, j]:
                remaining += 1
        if remaining == 0:
            active[e] = False
