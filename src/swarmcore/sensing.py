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
    nbr = np.empty(n_rob, dtype=np.int64)
    rank = np.empty(n_rob, dtype=np.int64)
    xs = np.empty(n_rob)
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
        order = np.argsort(xe)
        for p in range(n_rob):
            rank[order[p]] = p
            xs[p] = xe[order[p]]
        # Fitness and own perception first: neighbours report them (synchronous update).
        for i in range(n_rob):
            fe[i], se[i] = fitness_and_target(
                xe[i], ye[i], txe, tye, ale, ring_width, rings, target_radius
            )
        for i in range(n_rob):
            xi = xe[i]
            yi = ye[i]
            fme[i, F_STATE] = state[e, i]
            fme[i, F_TSTATE] = tstate[e, i]
            fme[i, F_VX] = vx[e, i]
            fme[i, F_VY] = vy[e, i]
            # Candidates: robots within r in x, found by walking the x-sorted order outwards.
            p = rank[i]
            n_nb = 0
            q = p - 1
            while q >= 0 and xs[q] >= xi - sense_radius:
                nbr[n_nb] = order[q]
                n_nb += 1
                q -= 1
            q = p + 1
            while q < n_rob and xs[q] <= xi + sense_radius:
                nbr[n_nb] = order[q]
                n_nb += 1
                q += 1
            # Neighbourhood: counts, sectors, best and worst, nearest reporter of a target.
            # Ties are broken by the lower robot index, so the scan order does not matter.
            cnt = 0
            up = 0
            down = 0
            left = 0
            right = 0
            bj = -1
            bd2 = 0.0
            bf = 0.0
            wj = -1
            wd2 = 0.0
            wf = 0.0
            rj = -1
            rd2 = 0.0
            for c in range(n_nb):
                j = nbr[c]
                dx = xe[j] - xi
                dy = ye[j] - yi
                d2 = dx * dx + dy * dy
                if d2 > r2:
                    continue
                cnt += 1
                adx = abs(dx)
                if dy > adx:
                    up += 1
                elif -dy > adx:
                    down += 1
                elif dx >= 0.0:
                    right += 1
                else:
                    left += 1
                fj = fe[j]
                if bj < 0 or fj > bf or (fj == bf and (d2 < bd2 or (d2 == bd2 and j < bj))):
                    bj = j
                    bd2 = d2
                    bf = fj
                if wj < 0 or fj < wf or (fj == wf and (d2 < wd2 or (d2 == wd2 and j < wj))):
                    wj = j
                    wd2 = d2
                    wf = fj
                if se[j] >= 0 and (rj < 0 or d2 < rd2 or (d2 == rd2 and j < rj)):
                    rj = j
                    rd2 = d2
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
            fme[i, F_LEFT] = left
            fme[i, F_RIGHT] = right
            # History: best (ties: most recent) and worst (ties: oldest) record.
            hn = hist_n[e, i]
            fme[i, F_HIST_N] = hn
            if hn > 0:
                hb = -1
                hw = -1
                k = hist_head[e, i]
                for _ in range(hn):  # newest to oldest
                    k -= 1
                    if k < 0:
                        k += mem
                    if hb < 0 or hist_f[e, i, k] > hist_f[e, i, hb]:
                        hb = k
                    if hw < 0 or hist_f[e, i, k] <= hist_f[e, i, hw]:
                        hw = k
                fme[i, F_HBEST_X] = hist_x[e, i, hb] - xi
                fme[i, F_HBEST_Y] = hist_y[e, i, hb] - yi
                fme[i, F_HBEST_F] = hist_f[e, i, hb]
                fme[i, F_HWORST_X] = hist_x[e, i, hw] - xi
                fme[i, F_HWORST_Y] = hist_y[e, i, hw] - yi
                fme[i, F_HWORST_F] = hist_f[e, i, hw]
            else:
                for d in range(F_HBEST_X, F_HWORST_F + 1):
                    fme[i, d] = 0.0
            fme[i, F_FIT] = fe[i]
            if cnt > 0:
                fme[i, F_NBEST_X] = xe[bj] - xi
                fme[i, F_NBEST_Y] = ye[bj] - yi
                fme[i, F_NBEST_F] = bf
                fme[i, F_NWORST_X] = xe[wj] - xi
                fme[i, F_NWORST_Y] = ye[wj] - yi
                fme[i, F_NWORST_F] = wf
            else:
                for d in range(F_NBEST_X, F_NWORST_F + 1):
                    fme[i, d] = 0.0
            base = robot_stream(keys[e], it, i)
            for k in range(4):
                fme[i, F_RAND + k] = uniform_at(base, k)


def empty_features(n_ep: int, n_rob: int) -> np.ndarray:
    return np.zeros((n_ep, n_rob, N_FEATURES), dtype=np.float64)
