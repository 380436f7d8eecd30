"""Pieces shared by several strategies: state codes, headings, the triangulation gradient."""

from __future__ import annotations

import math

import numba as nb

# State codes of the paper's Table 1, dim 0.
SEARCH = -1
PROCESSING = 0
DIFFUSION = 1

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

    research/strategies.md §2.3: sort by fitness into best b, middle m, worst w; two equal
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
