"""The sensing kernel: the 30-D feature vector of the paper's Table 1 for every robot.

Layout of one feature row (positions are offsets from the robot itself):

====== ==========================================================================
dims   meaning (Table 1)
====== ==========================================================================
0      state: -1 search, 1 diffusion, 0 target processing
1      iterations the current state has persisted
2-3    velocity (the last displacement), x and y
4-6    target found (1/0) by the robot itself or by the nearest neighbour that
       perceives one, and that target's offset (0, 0 if none)
7-11   neighbour count, and counts in the 90-degree sectors around +y, -y, -x, +x
12     number of history records
13-15  best history record: offset and fitness (ties: the most recent)
16-18  worst history record: offset and fitness (ties: the oldest)
19     fitness at the robot's position
20-22  best neighbour: offset and fitness (ties: the nearest)
23-25  worst neighbour: offset and fitness (ties: the nearest)
26-29  4 uniform random numbers (stream slots 0-3)
====== ==========================================================================

Choices where the paper is silent: a neighbour is another robot within the sensing radius
(distance <= r); a robot on a sector boundary (|dx| == |dy|) counts in the x sector, a
coincident one in +x; an empty neighbourhood or history gives zeros. A robot "perceives" the
nearest uncollected target within r_t; a neighbour reports only a target it perceives
itself (no relaying), and the robot takes the report of the nearest such neighbour (§3.3).

Neighbour search (cost, not meaning): each episode's robots are bucketed into columns a little
wider than r, so a robot's neighbours lie in its own column or the two beside it, which are
contiguous once the robots are sorted by column (a counting sort, no comparison sort). The
scan of those candidates is branch-free integer reductions, which the compiler vectorises:
fitness and squared distances are non-negative doubles, which order like their bit patterns
read as int64, and every tie rule (fitness, then distance, then robot index) is an exact
minimum or maximum, so the result does not depend on the order robots are scanned in.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .rng import robot_stream, uniform_at

N_FEATURES = 30

# Named feature indices, so that strategies read features by meaning.
F_STATE, F_TSTATE, F_VX, F_VY = 0, 1, 2, 3
F_FOUND, F_TGT_X, F_TGT_Y = 4, 5, 6
F_NB, F_UP, F_DOWN, F_LEFT, F_RIGHT = 7, 8, 9, 10, 11
F_HIST_N = 12
F_HBEST_X, F_HBEST_Y, F_HBEST_F = 13, 14, 15
F_HWORST_X, F_HWORST_Y, F_HWORST_F = 16, 17, 18
F_FIT = 19
F_NBEST_X, F_NBEST_Y, F_NBEST_F = 20, 21, 22
F_NWORST_X, F_NWORST_Y, F_NWORST_F = 23, 24, 25
F_RAND = 26  # 26..29


@nb.njit(inline="always", cache=True)
def fitness_and_target(x, y, tx, ty, alive, ring_width, rings, target_radius):
    """Fitness at (x, y) and the index of the target perceived there (-1 if none), in one pass.

    Equal to ``(fitness_at(...), perceive(...))``; one pass over the targets is cheaper.
    """
    big_r = rings * ring_width
    big_r2 = big_r * big_r
    rt2 = target_radius * target_radius
    best = 0.0
    tgt = -1
    tgt_d2 = 0.0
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
            if d2 <= rt2 and (tgt < 0 or d2 < tgt_d2):
                tgt = j
                tgt_d2 = d2
    return best, tgt


@nb.njit(inline="always", cache=True)
def perceive(x, y, tx, ty, alive, target_radius):
    """Index of the nearest uncollected target within r_t of (x, y), or -1."""
    best = -1
    best_d2 = target_radius * target_radius
    for j in range(tx.shape[0]):
        if not alive[j]:
            continue
        dx = tx[j] - x
        dy = ty[j] - y
        d2 = dx * dx + dy * dy
        if d2 <= best_d2:
            if best < 0 or d2 < best_d2:
                best = j
                best_d2 = d2
    return best


@nb.njit(inline="always", cache=True)
def fitness_and_targets(xe, ye, tx, ty, alive, ring_width, rings, target_radius, fit, seen, d2min):
    """:func:`fitness_and_target` for every robot of one episode at once: ``fit`` and ``seen``
    get the values, ``d2min`` is scratch.

    Target by target, so that the inner loop (over robots) has no branches and vectorises;
    the arithmetic is the same, and so are the results (a maximum, and the nearest target
    with ties to the lower index, since targets are visited in index order).
    """
    n = xe.shape[0]
    big_r = rings * ring_width
    big_r2 = big_r * big_r
    rt2 = target_radius * target_radius
    for i in range(n):
        fit[i] = 0.0
        seen[i] = -1
        d2min[i] = np.inf
    for j in range(tx.shape[0]):
        if not alive[j]:
            continue
        txj = tx[j]
        tyj = ty[j]
        for i in range(n):
            dx = xe[i] - txj
            dy = ye[i] - tyj
            d2 = dx * dx + dy * dy
            inside = d2 < big_r2
            v = np.ceil((big_r - np.sqrt(d2)) / ring_width)
            v = v if inside else 0.0
            fit[i] = v if v > fit[i] else fit[i]
            p = inside & (d2 <= rt2) & (d2 < d2min[i])
            seen[i] = j if p else seen[i]
            d2min[i] = d2 if p else d2min[i]


#: "No candidate" in the integer reductions of :func:`_neighbour_scan`.
_NONE = np.iinfo(np.int64).max


@nb.njit(inline="always", cache=True)
def _neighbour_scan(xs, ys, fb, seen, idx, d2, d2b, near, lo, hi, me, xi, yi, r2):
    """Neighbourhood of the robot at sorted slot ``me`` from the candidates in slots [lo, hi).

    ``xs``, ``ys``, ``fb`` (fitness as int64 bits), ``seen``, ``idx`` (robot index) are in
    column order; ``d2`` / ``d2b`` (one buffer, read as float64 / int64) and ``near`` are
    scratch. Returns (count, up, down, right, best, worst, reporter): the sector counts and
    the robot indices of the best and worst neighbour and of the nearest neighbour that
    perceives a target (-1 if none); best and worst are meaningless when count is 0.
    """
    n = hi - lo
    cx = xs[lo:hi]
    cy = ys[lo:hi]
    cf = fb[lo:hi]
    cs = seen[lo:hi]
    cj = idx[lo:hi]
    own = me - lo
    # Pass 1: who is a neighbour (d <= r, not the robot itself), counts in the four
    # sectors (+y, -y, +x; -x is the rest), the best and the worst fitness.
    cnt = 0
    up = 0
    down = 0
    right = 0
    f_hi = -1
    f_lo = _NONE
    for q in range(n):
        dx = cx[q] - xi
        dy = cy[q] - yi
        dq = dx * dx + dy * dy
        d2[q] = dq
        m = (dq <= r2) & (q != own)
        near[q] = m
        adx = abs(dx)
        u = dy > adx
        dn = -dy > adx
        cnt += m
        up += m & u
        down += m & dn
        right += m & (not u) & (not dn) & (dx >= 0.0)
        f_hi = max(f_hi, cf[q] if m else -1)
        f_lo = min(f_lo, cf[q] if m else _NONE)
    # Pass 2: the nearest among the best, among the worst, among the reporters.
    bd = _NONE
    wd = _NONE
    rd = _NONE
    for q in range(n):
        m = near[q]
        dq = d2b[q]
        bd = min(bd, dq if m & (cf[q] == f_hi) else _NONE)
        wd = min(wd, dq if m & (cf[q] == f_lo) else _NONE)
        rd = min(rd, dq if m & (cs[q] >= 0) else _NONE)
    # Pass 3: of those at the same distance, the lowest robot index.
    bj = _NONE
    wj = _NONE
    rj = _NONE
    for q in range(n):
        m = near[q]
        dq = d2b[q]
        j = cj[q]
        bj = min(bj, j if m & (cf[q] == f_hi) & (dq == bd) else _NONE)
        wj = min(wj, j if m & (cf[q] == f_lo) & (dq == wd) else _NONE)
        rj = min(rj, j if m & (cs[q] >= 0) & (dq == rd) else _NONE)
    if rj == _NONE:
        rj = -1
    return cnt, up, down, right, bj, wj, rj


@nb.njit(cache=True)
def sense(
    x, y, vx, vy, state, tstate,
    hist_x, hist_y, hist_f, hist_n, hist_head,
    tx, ty, alive, keys, active, it,
    sense_radius, target_radius, ring_width, rings,
    out_feat, out_fit, out_seen,
):  # fmt: skip
    """Fill ``out_feat`` (E, N, 30), ``out_fit`` and ``out_seen`` (E, N) for iteration ``it``.

    All inputs are structure-of-arrays with a leading episode axis; ``keys`` (E,) are the
    episodes' random-stream keys; finished episodes (``active`` False) are skipped.
    """
    n_ep, n_rob = x.shape
    r2 = sense_radius * sense_radius
    mem = hist_x.shape[2]
    # Columns a little wider than r: whatever the rounding, a neighbour (d <= r, so
    # |dx| <= r) is in the robot's own column or in one of the two beside it.
    inv_w = 1.0 / (sense_radius * (1.0 + 1e-6))
    col = np.empty(n_rob, dtype=np.int64)
    slot = np.empty(n_rob, dtype=np.int64)
    first = np.zeros(n_rob + 3, dtype=np.int64)
    xs = np.empty(n_rob)
    ys = np.empty(n_rob)
    fb = np.empty(n_rob, dtype=np.int64)
    ss = np.empty(n_rob, dtype=np.int64)
    idx = np.empty(n_rob, dtype=np.int64)
    d2 = np.empty(n_rob)
    d2b = d2.view(np.int64)
    near = np.empty(n_rob, dtype=np.bool_)
    rnd = np.empty((4, n_rob))
    fe_bits = np.empty(n_rob)
    fe_bits_i = fe_bits.view(np.int64)
    for e in range(n_ep):
        if not active[e]:
            continue
        xe = x[e]
        ye = y[e]
        fe = out_fit[e]
        se = out_seen[e]
        txe = tx[e]
        tye = ty[e]
        ale = alive[e]
        fme = out_feat[e]
        # Fitness and own perception first: neighbours report them (synchronous update).
        fitness_and_targets(xe, ye, txe, tye, ale, ring_width, rings, target_radius, fe, se, d2)
        for i in range(n_rob):
            fe_bits[i] = fe[i]
        # The four random numbers of every robot (a loop of its own, which vectorises).
        key = keys[e]
        for i in range(n_rob):
            base = robot_stream(key, it, i)
            rnd[0, i] = uniform_at(base, 0)
            rnd[1, i] = uniform_at(base, 1)
            rnd[2, i] = uniform_at(base, 2)
            rnd[3, i] = uniform_at(base, 3)
        # Counting sort of the robots by column (stable: by index within a column).
        xmin = xe[0]
        xmax = xe[0]
        for i in range(n_rob):
            xmin = min(xmin, xe[i])
            xmax = max(xmax, xe[i])
        n_col = int((xmax - xmin) * inv_w) + 1
        if n_col + 3 > first.shape[0]:
            first = np.zeros(n_col + 3, dtype=np.int64)
        for c in range(n_col + 3):
            first[c] = 0
        for i in range(n_rob):
            c = int((xe[i] - xmin) * inv_w)
            col[i] = c
            first[c + 2] += 1
        for c in range(2, n_col + 3):
            first[c] += first[c - 1]
        # first[c + 1] is the first slot of column c; fill it, moving first[c + 1] to the
        # column's end, so that afterwards column c is slots [first[c], first[c + 1]).
        for i in range(n_rob):
            c = col[i] + 1
            q = first[c]
            first[c] = q + 1
            xs[q] = xe[i]
            ys[q] = ye[i]
            fb[q] = fe_bits_i[i]
            ss[q] = se[i]
            idx[q] = i
            slot[i] = q
        for i in range(n_rob):
            xi = xe[i]
            yi = ye[i]
            fme[i, F_STATE] = state[e, i]
            fme[i, F_TSTATE] = tstate[e, i]
            fme[i, F_VX] = vx[e, i]
            fme[i, F_VY] = vy[e, i]
            # Neighbourhood: counts, sectors, best and worst, nearest reporter of a target.
            c = col[i]
            lo = first[c - 1] if c >= 1 else 0
            cnt, up, down, right, bj, wj, rj = _neighbour_scan(
                xs, ys, fb, ss, idx, d2, d2b, near, lo, first[c + 2], slot[i], xi, yi, r2
            )
            # Target information (§3.3): own perception first, then the nearest reporter.
            tgt = se[i]
            if tgt < 0 and rj >= 0:
                tgt = se[rj]
            if tgt >= 0:
                fme[i, F_FOUND] = 1.0
                fme[i, F_TGT_X] = txe[tgt] - xi
                fme[i, F_TGT_Y] = tye[tgt] - yi
            else:
                fme[i, F_FOUND] = 0.0
                fme[i, F_TGT_X] = 0.0
                fme[i, F_TGT_Y] = 0.0
            fme[i, F_NB] = cnt
            fme[i, F_UP] = up
            fme[i, F_DOWN] = down
            fme[i, F_LEFT] = cnt - up - down - right
            fme[i, F_RIGHT] = right
            # History: best (ties: most recent) and worst (ties: oldest) record.
            hn = hist_n[e, i]
            fme[i, F_HIST_N] = hn
            if hn > 0:
                hfi = hist_f[e, i]
                # Newest to oldest, with selects rather than branches: a strictly better
                # record replaces the best (so ties keep the most recent), an equal or
                # worse one replaces the worst (so ties end at the oldest).
                k = hist_head[e, i] - 1
                if k < 0:
                    k += mem
                hb = k
                hw = k
                fbest = hfi[k]
                fworst = fbest
                for _ in range(hn - 1):
                    k -= 1
                    if k < 0:
                        k += mem
                    fk = hfi[k]
                    better = fk > fbest
                    hb = k if better else hb
                    fbest = fk if better else fbest
                    worse = fk <= fworst
                    hw = k if worse else hw
                    fworst = fk if worse else fworst
                fme[i, F_HBEST_X] = hist_x[e, i, hb] - xi
                fme[i, F_HBEST_Y] = hist_y[e, i, hb] - yi
                fme[i, F_HBEST_F] = fbest
                fme[i, F_HWORST_X] = hist_x[e, i, hw] - xi
                fme[i, F_HWORST_Y] = hist_y[e, i, hw] - yi
                fme[i, F_HWORST_F] = fworst
            else:
                for d in range(F_HBEST_X, F_HWORST_F + 1):
                    fme[i, d] = 0.0
            fme[i, F_FIT] = fe[i]
            if cnt > 0:
                fme[i, F_NBEST_X] = xe[bj] - xi
                fme[i, F_NBEST_Y] = ye[bj] - yi
                fme[i, F_NBEST_F] = fe[bj]
                fme[i, F_NWORST_X] = xe[wj] - xi
                fme[i, F_NWORST_Y] = ye[wj] - yi
                fme[i, F_NWORST_F] = fe[wj]
            else:
                for d in range(F_NBEST_X, F_NWORST_F + 1):
                    fme[i, d] = 0.0
            for k in range(4):
                fme[i, F_RAND + k] = rnd[k, i]


@nb.njit(cache=True)
def displacement_angle(vx: np.ndarray, vy: np.ndarray) -> np.ndarray:
    """The direction of each robot's last displacement (Table 1's dims 2-3), float64, 0 (+x)
    where it did not move: libm's atan2, element by element.

    Not numpy's arctan2: numpy has an AVX-512 branch of its own, which on the behaviour data
    set gave other last bits than libm for 6.9% of the training rows, while its AVX2 branch
    gave libm's on every row (1.26 M rows, 2026-12-20), so that the learned strategies'
    decisions differed between AVX-512 and AVX2 hosts (tests/test_cross_cpu.py).
    """
    out = np.zeros(vx.size)
    for i in range(vx.size):
        if vx.flat[i] != 0.0 or vy.flat[i] != 0.0:
            out[i] = math.atan2(vy.flat[i], vx.flat[i])
    return out


def empty_features(n_ep: int, n_rob: int) -> np.ndarray:
    return np.zeros((n_ep, n_rob, N_FEATURES), dtype=np.float64)
