"""Pieces shared by several strategies: headings, the triangulation gradient."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

TWO_PI = 2.0 * math.pi


@nb.njit(inline="always", cache=True)
def wrap_heading(a):
    """An angle in (-pi, pi], as the paper's Table 2 asks."""
    a = a - TWO_PI * math.floor((a + math.pi) / TWO_PI)  # [-pi, pi)
    if a <= -math.pi:
        a += TWO_PI
    return a


@nb.njit(cache=True)
def triangulate(x0, y0, f0, x1, y1, f1, x2, y2, f2):
    """Uphill unit direction estimated from three samples of the integer fitness field.

    docs/world.md §2.3: sort by fitness into best b, middle m, worst w; two equal
    values give the direction from the worst to the midpoint of the best pair (or from the
    midpoint of the worst pair to the best); otherwise the direction perpendicular to the
    iso-line through m, oriented towards b. Returns (gx, gy, ok); ok is False when the
    samples carry no gradient (all equal, or coincident points).
    """
    # Sort three (x, y, f) by f descending; stable for ties.
    bx, by, bf = x0, y0, f0
    mx, my, mf = x1, y1, f1
    wx, wy, wf = x2, y2, f2
    if mf > bf:
        bx, by, bf, mx, my, mf = mx, my, mf, bx, by, bf
    if wf > mf:
        mx, my, mf, wx, wy, wf = wx, wy, wf, mx, my, mf
        if mf > bf:
            bx, by, bf, mx, my, mf = mx, my, mf, bx, by, bf
    if bf == wf:
        return 0.0, 0.0, False
    if bf == mf:
        gx = 0.5 * (bx + mx) - wx
        gy = 0.5 * (by + my) - wy
    elif mf == wf:
        gx = bx - 0.5 * (mx + wx)
        gy = by - 0.5 * (my + wy)
    else:
        lam = (bf - mf) / (bf - wf)
        qx = bx + (wx - bx) * lam
        qy = by + (wy - by) * lam
        ix = qx - mx
        iy = qy - my
        gx = -iy
        gy = ix
        if gx * (bx - wx) + gy * (by - wy) < 0.0:
            gx = -gx
            gy = -gy
    norm = math.sqrt(gx * gx + gy * gy)
    if norm < 1e-12:
        return 0.0, 0.0, False
    return gx / norm, gy / norm, True


@nb.njit(inline="always", cache=True)
def least_crowded_heading(up, down, left, right, r_angle, r_pick):
    """A random heading inside the least crowded of the four 90-degree sectors.

    Sector centres: +y, -y, -x, +x (Table 1's up, down, left, right). Ties are broken
    uniformly with ``r_pick``; the angle is uniform within the sector with ``r_angle``.
    """
    lo = min(min(up, down), min(left, right))
    n_tied = 0
    if up == lo:
        n_tied += 1
    if down == lo:
        n_tied += 1
    if left == lo:
        n_tied += 1
    if right == lo:
        n_tied += 1
    pick = min(int(r_pick * n_tied), n_tied - 1)
    centre = 0.0
    k = 0
    if up == lo:
        if k == pick:
            centre = 0.5 * math.pi
        k += 1
    if down == lo:
        if k == pick:
            centre = -0.5 * math.pi
        k += 1
    if left == lo:
        if k == pick:
            centre = math.pi
        k += 1
    if right == lo:
        if k == pick:
            centre = 0.0
        k += 1
    return wrap_heading(centre + (r_angle - 0.5) * 0.5 * math.pi)


# Modes returned by :func:`target_rule`.
NO_TARGET = 0
COLLECT = 1
GO_TO_TARGET = 2


@nb.njit(inline="always", cache=True)
def target_rule(found, tgt_x, tgt_y, vx, vy, target_radius):
    """The target rules every strategy shares (docs/world.md §1.1, §2.4 rules 1-2).

    ``found``, ``tgt_x``, ``tgt_y`` are Table 1 dims 4-6 (the robot's own target, else the one
    the nearest reporting neighbour perceives, as an offset). Returns ``(mode, heading)``:
    ``COLLECT`` within r_t (the heading is the last displacement's, irrelevant while the
    robot stays), ``GO_TO_TARGET`` with the heading straight at a farther target, else
    ``NO_TARGET`` (heading 0, to be replaced by the strategy's own rule).
    """
    if found == 0.0:
        return NO_TARGET, 0.0
    if tgt_x * tgt_x + tgt_y * tgt_y <= target_radius * target_radius:
        if vx == 0.0 and vy == 0.0:
            return COLLECT, 0.0
        return COLLECT, wrap_heading(fast_atan2(vy, vx))
    return GO_TO_TARGET, wrap_heading(fast_atan2(tgt_y, tgt_x))


@nb.njit(inline="always", cache=True)
def target_rule_args(found, tgt_x, tgt_y, vx, vy, target_radius):
    """:func:`target_rule` with the heading left for later: returns ``(mode, y, x)`` with
    the heading ``heading_of(y, x)``, so that a kernel can compute all headings in one
    vectorised loop. (For COLLECT at rest, (0, 0) gives heading 0, as in target_rule.)
    """
    if found == 0.0:
        return NO_TARGET, 0.0, 0.0
    if tgt_x * tgt_x + tgt_y * tgt_y <= target_radius * target_radius:
        return COLLECT, vy, vx
    return GO_TO_TARGET, tgt_y, tgt_x


#: Offsets are summed as integer multiples of 2**-20 (see :func:`neighbour_offset_sum`).
OFFSET_QUANTUM = 1.0 / 1048576.0


@nb.njit(fastmath={"reassoc"}, cache=True)
def neighbour_fitness_sum(xe, ye, fe, i, r2):
    """Sum of the fitness of robot i and every robot within sqrt(r2) of it (one episode's row).

    Branch-free so that it vectorises; the reassociation that vectorising needs cannot change
    the result because every summand is an integer-valued float (ring fitness), so the sum is
    exact in any order and does not depend on the machine's vector width or on batching.
    """
    xi = xe[i]
    yi = ye[i]
    tot = 0.0
    for j in range(xe.shape[0]):
        dx = xe[j] - xi
        dy = ye[j] - yi
        m = 1.0 if dx * dx + dy * dy <= r2 else 0.0
        tot += m * fe[j]
    return tot


@nb.njit(fastmath={"reassoc"}, cache=True)
def neighbour_offset_sum(xe, ye, fe, i, r2, f_only, use_f):
    """Count and summed offsets (from robot i) of the robots within sqrt(r2) of robot i.

    With ``use_f`` only robots whose fitness equals ``f_only`` count. Robot i itself counts
    (offset 0). Offsets are rounded to multiples of :data:`OFFSET_QUANTUM` before summing, so
    that every summand is an integer-valued float and the vectorised (reassociated) sum is
    exact in any order. Returns (count, sum_dx, sum_dy).
    """
    xi = xe[i]
    yi = ye[i]
    scale = 1.0 / OFFSET_QUANTUM
    cnt = 0.0
    sx = 0.0
    sy = 0.0
    for j in range(xe.shape[0]):
        dx = xe[j] - xi
        dy = ye[j] - yi
        near = dx * dx + dy * dy <= r2
        same = fe[j] == f_only
        m = 1.0 if near & (same | (not use_f)) else 0.0
        cnt += m
        sx += m * np.rint(dx * scale)
        sy += m * np.rint(dy * scale)
    return cnt, sx * OFFSET_QUANTUM, sy * OFFSET_QUANTUM


# atan(t) = t P(t^2) on [0, tan(pi/8)]: a degree-9 polynomial in t^2, least-squares fitted on
# Chebyshev nodes (max error 4e-16 there, i.e. full double precision).
_ATAN_P = (
    0.999999999999999, -0.3333333333322423, 0.1999999997875621, -0.14285712680865273,
    0.11111049368436234, -0.09089537783410218, 0.07673605709155577, -0.06506351800632437,
    0.050258070270805866, -0.025328809978842952,
)  # fmt: skip
_TAN_PI_8 = 0.41421356237309503


@nb.njit(inline="always", cache=True)
def _atan_01(t):
    """atan(t) for t in [0, 1]: atan(t) = pi/4 + atan((t - 1)/(t + 1)) above tan(pi/8)."""
    base = 0.0
    if t > _TAN_PI_8:
        t = (t - 1.0) / (t + 1.0)
        base = 0.25 * math.pi
    z = t * t
    p = _ATAN_P[9]
    p = p * z + _ATAN_P[8]
    p = p * z + _ATAN_P[7]
    p = p * z + _ATAN_P[6]
    p = p * z + _ATAN_P[5]
    p = p * z + _ATAN_P[4]
    p = p * z + _ATAN_P[3]
    p = p * z + _ATAN_P[2]
    p = p * z + _ATAN_P[1]
    p = p * z + _ATAN_P[0]
    return base + t * p


@nb.njit(inline="always", cache=True)
def fast_atan2(y, x):
    """The angle of (x, y) in [-pi, pi], to about 1e-15 rad, several times faster than libm.

    libm's atan2 costs about as much as the rest of a strategy's decision; this one is
    plain arithmetic (so also the same on every platform). (0, 0) gives 0; the sign of a
    zero is ignored (``y = -0.0`` with ``x < 0`` gives +pi, the heading convention).
    """
    ax = abs(x)
    ay = abs(y)
    if ax == 0.0 and ay == 0.0:
        return 0.0
    if ay <= ax:
        a = _atan_01(ay / ax)
    else:
        a = 0.5 * math.pi - _atan_01(ax / ay)
    if x < 0.0:
        a = math.pi - a
    if y < 0.0:
        a = -a
    return a


@nb.njit(inline="always", cache=True)
def heading_of(y, x):
    """``wrap_heading(fast_atan2(y, x))``, bit for bit, with selects instead of branches.

    The same operations on the same values, every alternative computed and one selected,
    so that a loop over robots calling it vectorises (the branches of :func:`fast_atan2`,
    :func:`_atan_01` and :func:`wrap_heading` depend on the data and mispredict). The
    floor is ``np.floor``, equal to ``math.floor`` for every heading-sized value. Kernels
    that want the loop vectorised compile with ``error_model="numpy"``, which drops the
    division-by-zero checks (no division here can be by zero).
    """
    ax = abs(x)
    ay = abs(y)
    low = ay <= ax
    num = ay if low else ax
    den = ax if low else ay
    den = 1.0 if den == 0.0 else den  # (0, 0): any finite t, the result is selected below
    t = num / den
    # _atan_01(t)
    far = t > _TAN_PI_8
    t = (t - 1.0) / (t + 1.0) if far else t
    base = 0.25 * math.pi if far else 0.0
    z = t * t
    p = _ATAN_P[9]
    p = p * z + _ATAN_P[8]
    p = p * z + _ATAN_P[7]
    p = p * z + _ATAN_P[6]
    p = p * z + _ATAN_P[5]
    p = p * z + _ATAN_P[4]
    p = p * z + _ATAN_P[3]
    p = p * z + _ATAN_P[2]
    p = p * z + _ATAN_P[1]
    p = p * z + _ATAN_P[0]
    r = base + t * p
    # fast_atan2's octant and sign rules
    a = r if low else 0.5 * math.pi - r
    a = math.pi - a if x < 0.0 else a
    a = -a if y < 0.0 else a
    a = 0.0 if (ax == 0.0) & (ay == 0.0) else a
    return wrap_select(a)


@nb.njit(inline="always", cache=True)
def wrap_select(a):
    """``wrap_heading(a)``, bit for bit, with a select instead of a branch (see
    :func:`heading_of`)."""
    a = a - TWO_PI * np.floor((a + math.pi) / TWO_PI)
    return a + TWO_PI if a <= -math.pi else a


#: Random directions are drawn from this many evenly spaced unit vectors (0.09 degrees apart),
#: looked up instead of computing a cosine and a sine.
N_DIRECTIONS = 4096
_DIRECTIONS = np.stack(
    [np.cos(TWO_PI * np.arange(N_DIRECTIONS) / N_DIRECTIONS),
     np.sin(TWO_PI * np.arange(N_DIRECTIONS) / N_DIRECTIONS)], axis=1
)  # fmt: skip


@nb.njit(inline="always", cache=True)
def random_direction(u):
    """A unit vector at angle 2 pi k / N_DIRECTIONS, k = floor(u N_DIRECTIONS), u in [0, 1)."""
    k = int(u * N_DIRECTIONS)
    return _DIRECTIONS[k, 0], _DIRECTIONS[k, 1]
