"""Plain-Python twins of the numba kernels, written from the paper's rules, for the tests."""

from __future__ import annotations

import math

from swarmcore.rng import uniform
from swarmcore.sensing import (
    F_DOWN,
    F_FIT,
    F_FOUND,
    F_HBEST_F,
    F_HBEST_X,
    F_HBEST_Y,
    F_HIST_N,
    F_HWORST_F,
    F_HWORST_X,
    F_HWORST_Y,
    F_LEFT,
    F_NB,
    F_NBEST_F,
    F_NBEST_X,
    F_NBEST_Y,
    F_RIGHT,
    F_TGT_X,
    F_TGT_Y,
    F_UP,
    F_VX,
    F_VY,
)
from swarmcore.states import DIFFUSION, PROCESSING, SEARCH
from swarmcore.strategies.common import least_crowded_heading, triangulate


def fitness(x, y, targets, alive, ring_width=5.0, rings=40):
    big_r = ring_width * rings
    best = 0
    for (tx, ty), a in zip(targets, alive, strict=True):
        d = math.hypot(x - tx, y - ty)
        if a and d < big_r:
            best = max(best, math.ceil((big_r - d) / ring_width))
    return best


def perceived(x, y, targets, alive, r_t=20.0):
    cands = [
        (math.hypot(x - tx, y - ty), j)
        for j, ((tx, ty), a) in enumerate(zip(targets, alive, strict=True))
    ]
    cands = [(d, j) for d, j in cands if alive[j] and d <= r_t]
    return min(cands)[1] if cands else -1


def sector(dx, dy):
    if dy > abs(dx):
        return "up"
    if -dy > abs(dx):
        return "down"
    return "right" if dx >= 0 else "left"


def features(ep, i, key, it, r=20.0, r_t=20.0):
    """Table 1 for robot i of one episode given as a dict of per-robot lists (see tests)."""
    xs, ys = ep["x"], ep["y"]
    n = len(xs)
    fits = [fitness(xs[j], ys[j], ep["targets"], ep["alive"]) for j in range(n)]
    seen = [perceived(xs[j], ys[j], ep["targets"], ep["alive"], r_t) for j in range(n)]
    xi, yi = xs[i], ys[i]
    nbrs = [j for j in range(n) if j != i and math.hypot(xs[j] - xi, ys[j] - yi) <= r]
    dist = {j: math.hypot(xs[j] - xi, ys[j] - yi) for j in nbrs}
    f = [0.0] * 30
    f[0] = ep["state"][i]
    f[1] = ep["tstate"][i]
    f[2], f[3] = ep["vx"][i], ep["vy"][i]
    tgt = seen[i]
    if tgt < 0:
        reporters = sorted((dist[j], j) for j in nbrs if seen[j] >= 0)
        if reporters:
            tgt = seen[reporters[0][1]]
    if tgt >= 0:
        f[4] = 1.0
        f[5] = ep["targets"][tgt][0] - xi
        f[6] = ep["targets"][tgt][1] - yi
    f[7] = len(nbrs)
    counts = {"up": 0, "down": 0, "left": 0, "right": 0}
    for j in nbrs:
        counts[sector(xs[j] - xi, ys[j] - yi)] += 1
    f[8], f[9], f[10], f[11] = counts["up"], counts["down"], counts["left"], counts["right"]
    hist = ep["hist"][i]  # oldest first: list of (x, y, f)
    f[12] = len(hist)
    if hist:
        best = max(range(len(hist)), key=lambda k: (hist[k][2], k))  # ties: most recent
        worst = min(range(len(hist)), key=lambda k: (hist[k][2], k))  # ties: oldest
        f[13], f[14], f[15] = hist[best][0] - xi, hist[best][1] - yi, hist[best][2]
        f[16], f[17], f[18] = hist[worst][0] - xi, hist[worst][1] - yi, hist[worst][2]
    f[19] = fits[i]
    if nbrs:
        b = min(nbrs, key=lambda j: (-fits[j], dist[j], j))
        w = min(nbrs, key=lambda j: (fits[j], dist[j], j))
        f[20], f[21], f[22] = xs[b] - xi, ys[b] - yi, fits[b]
        f[23], f[24], f[25] = xs[w] - xi, ys[w] - yi, fits[w]
    for k in range(4):
        f[26 + k] = uniform(key, it, i, k)
    return f


# --- PFSMS (strategies/pfsms.py), rule by rule -------------------------------------------


def _wrap(a):
    while a <= -math.pi:
        a += 2 * math.pi
    while a > math.pi:
        a -= 2 * math.pi
    return a


def _triangulate(pts):
    """pts: [(x, y, f)] * 3 -> unit uphill vector or None."""
    order = sorted(range(3), key=lambda k: -pts[k][2])  # stable: ties keep input order
    (bx, by, bf), (mx, my, mf), (wx, wy, wf) = (pts[k] for k in order)
    if bf == wf:
        return None
    if bf == mf:
        g = (0.5 * (bx + mx) - wx, 0.5 * (by + my) - wy)
    elif mf == wf:
        g = (bx - 0.5 * (mx + wx), by - 0.5 * (my + wy))
    else:
        lam = (bf - mf) / (bf - wf)
        q = (bx + (wx - bx) * lam, by + (wy - by) * lam)
        iso = (q[0] - mx, q[1] - my)
        g = (-iso[1], iso[0])
        if g[0] * (bx - wx) + g[1] * (by - wy) < 0:
            g = (-g[0], -g[1])
    n = math.hypot(*g)
    return None if n < 1e-12 else (g[0] / n, g[1] / n)


def _sector_heading(f, r_angle, r_pick):
    counts = [f[8], f[9], f[10], f[11]]
    centres = [math.pi / 2, -math.pi / 2, math.pi, 0.0]
    lo = min(counts)
    tied = [c for c, n in zip(centres, counts, strict=True) if n == lo]
    centre = tied[min(int(r_pick * len(tied)), len(tied) - 1)]
    return _wrap(centre + (r_angle - 0.5) * math.pi / 2)


def _search_heading(f, w, r_angle):
    n = f[7]
    me = (0.0, 0.0, f[19])
    if n >= 2:
        g = _triangulate([me, (f[20], f[21], f[22]), (f[23], f[24], f[25])])
    elif n == 1:
        g = _triangulate([me, (f[20], f[21], f[22]), (f[16], f[17], f[18])])
    else:
        g = _triangulate([me, (f[13], f[14], f[15]), (f[16], f[17], f[18])])
    vn = math.hypot(f[2], f[3])
    v = (f[2] / vn, f[3] / vn) if vn > 0 else (0.0, 0.0)
    if g is None:
        g = v
    if n > 1:
        a = 2 * math.pi * r_angle
        d = (0.9 * g[0] + 0.1 * math.cos(a), 0.9 * g[1] + 0.1 * math.sin(a))
    else:
        d = (w * v[0] + (1 - w) * g[0], w * v[1] + (1 - w) * g[1])
    if d[0] ** 2 + d[1] ** 2 < 1e-18:
        return _wrap(2 * math.pi * r_angle)
    return _wrap(math.atan2(d[1], d[0]))


def pfsms(f, p_ini=0.9997, w=0.55, t_b=2.3, r_t=20.0):
    r1, r2, r3, r4 = f[26:30]
    state = int(f[0])
    if f[4]:
        if f[5] ** 2 + f[6] ** 2 <= r_t**2:
            return (0.0 if f[2] == f[3] == 0 else _wrap(math.atan2(f[3], f[2]))), 0
        return _wrap(math.atan2(f[6], f[5])), 0
    if f[12] == 0:
        return _sector_heading(f, r3, r4), 1
    if state != 0 and r1 < p_ini ** (f[1] + 1):
        if state == 1:
            if f[2] == f[3] == 0:
                return _sector_heading(f, r3, r4), 1
            return _wrap(math.atan2(f[3], f[2])), 1
        return _search_heading(f, w, r3), state
    n = f[7]
    pd = 0.0 if n <= t_b else 1 - t_b / n
    if r2 < pd:
        return _sector_heading(f, r3, r4), 1
    return _search_heading(f, w, r3), -1


# --- the random unit vector (strategies/common.py) -------------------------------------


def _dir(u: float) -> tuple[float, float]:
    """The random unit vector the kernels draw for a uniform u (one of 4096 directions)."""
    a = 2.0 * math.pi * math.floor(u * 4096) / 4096
    return math.cos(a), math.sin(a)


# --- RPSO / A-RPSO (strategies/pso.py) --------------------------------------------------


def _pso_twin(f, xs, ys, fits, i, key, it, *, w, c1, c2, c3, scale, per_axis, adaptive,
              w_ini=1.0, alpha=0.3, beta=0.7, pb_prev=0.0, r=20.0, r_t=20.0):  # fmt: skip
    """RPSO / A-RPSO for robot i in plain Python; returns (heading, state, w_i, pb_now)."""
    pb_now = max(f[F_FIT], f[F_HBEST_F]) if f[F_HIST_N] > 0 else f[F_FIT]
    if f[F_FOUND]:
        d = math.hypot(f[F_TGT_X], f[F_TGT_Y])
        if d <= r_t:
            h = math.atan2(f[F_VY], f[F_VX]) if (f[F_VX] or f[F_VY]) else 0.0
        else:
            h = math.atan2(f[F_TGT_Y], f[F_TGT_X])
        return h, PROCESSING, None, pb_now
    wi = w
    if adaptive:
        hi = max(pb_prev, pb_now)
        h_speed = 1.0 if hi == 0 else min(pb_prev, pb_now) / hi
        group = [j for j in range(len(xs)) if math.hypot(xs[j] - xs[i], ys[j] - ys[i]) <= r]
        f_best = max(fits[j] for j in group)
        f_mean = sum(fits[j] for j in group) / len(group)
        s = 1.0 if f_best == 0 else f_mean / f_best
        wi = w_ini - alpha * (1.0 - h_speed) + beta * s
    u = [uniform(key, it, i, s) for s in range(16)]
    r1x, r2x, r3, ra = u[8], u[9], u[10], u[11]
    r1y, r2y = (u[12], u[13]) if per_axis else (r1x, r2x)
    pb = (f[F_HBEST_X], f[F_HBEST_Y]) if f[F_HIST_N] > 0 and f[F_HBEST_F] > f[F_FIT] else (0, 0)
    gb = (f[F_NBEST_X], f[F_NBEST_Y]) if f[F_NB] > 0 and f[F_NBEST_F] > f[F_FIT] else (0, 0)
    ux, uy = _dir(ra)
    vx = wi * f[F_VX] + c1 * r1x * pb[0] + c2 * r2x * gb[0] + c3 * r3 * scale * ux
    vy = wi * f[F_VY] + c1 * r1y * pb[1] + c2 * r2y * gb[1] + c3 * r3 * scale * uy
    return math.atan2(vy, vx), SEARCH, wi, pb_now


# --- IGES (strategies/iges.py) ----------------------------------------------------------


def _iges_twin(f, xs, ys, fits, i, key, it, size=5, inertia=0.5, noise=0.05, r=20.0):
    if f[F_FOUND]:
        d = math.hypot(f[F_TGT_X], f[F_TGT_Y])
        if d <= 20.0:
            return (math.atan2(f[F_VY], f[F_VX]) if (f[F_VX] or f[F_VY]) else 0.0), PROCESSING
        return math.atan2(f[F_TGT_Y], f[F_TGT_X]), PROCESSING
    vn = math.hypot(f[F_VX], f[F_VY])
    if vn > 1e-12:
        v = (f[F_VX] / vn, f[F_VY] / vn)
    else:
        v = _dir(uniform(key, it, i, 9))
    group = [j for j in range(len(xs)) if math.hypot(xs[j] - xs[i], ys[j] - ys[i]) <= r]
    d = v
    if len(group) == 1:
        if f[F_HIST_N] > 0 and f[F_HBEST_F] != f[F_HWORST_F]:
            hx, hy = f[F_HBEST_X] - f[F_HWORST_X], f[F_HBEST_Y] - f[F_HWORST_Y]
            hn = math.hypot(hx, hy)
            if hn > 1e-12:
                d = (v[0] + hx / hn, v[1] + hy / hn)
    else:
        # Offsets are summed as multiples of 2**-20, as the kernel does (common.py).
        def q(v):
            return round(v * 2.0**20) / 2.0**20

        gf = [fits[j] for j in group]
        if len(group) > size or min(gf) == max(gf):
            cx = sum(q(xs[j] - xs[i]) for j in group) / len(group)
            cy = sum(q(ys[j] - ys[i]) for j in group) / len(group)
            ux, uy = -cx, -cy
        else:
            best = [j for j in group if fits[j] == max(gf)]
            ux = sum(q(xs[j] - xs[i]) for j in best) / len(best)
            uy = sum(q(ys[j] - ys[i]) for j in best) / len(best)
        un = math.hypot(ux, uy)
        if un > 1e-12:
            d = (ux / un, uy / un)
    nx, ny = _dir(uniform(key, it, i, 8))
    hx = inertia * v[0] + d[0] + noise * nx
    hy = inertia * v[1] + d[1] + noise * ny
    return math.atan2(hy, hx), SEARCH


# --- TFS (strategies/tfs.py) ------------------------------------------------------------


def _tfs_twin(feat, x, y, fit, seen, tx, ty, key, it, head, left, busy, *, side=10.0,
              diffusion_iters=30, rediffusion_iters=30, jitter=0.2, inertia=0.3,
              r_t=20.0, speed=5.0, size=1000.0):  # fmt: skip
    """TFS for one episode in plain Python; updates head/left/busy, returns (h, state, v)."""
    n = len(x)
    nt = max(1, n // 3)
    out_h, out_s, out_v = [0.0] * n, [0] * n, [0.0] * n
    for k in range(nt):
        lo, hi = 3 * k, (n if k == nt - 1 else 3 * k + 3)
        members = range(lo, hi)
        tgt = next(((tx[seen[m]], ty[seen[m]]) for m in members if seen[m] >= 0), None)
        if tgt is None:
            tgt = next(((x[m] + feat[m][F_TGT_X], y[m] + feat[m][F_TGT_Y])
                        for m in members if feat[m][F_FOUND]), None)  # fmt: skip
        if tgt is not None:
            busy[lo] = 1
            for m in members:
                f = feat[m]
                own = f[F_FOUND] and math.hypot(f[F_TGT_X], f[F_TGT_Y]) <= r_t
                if own:
                    out_h[m] = math.atan2(f[F_VY], f[F_VX]) if (f[F_VX] or f[F_VY]) else 0.0
                else:
                    out_h[m] = math.atan2(tgt[1] - y[m], tgt[0] - x[m])
                out_s[m], out_v[m] = PROCESSING, speed
            continue
        if it == 1:
            u = uniform(key, 1, lo, 8)
            head[lo] = 2 * math.pi * k / nt + (2 * u - 1) * jitter
            left[lo] = diffusion_iters
        elif busy[lo]:
            busy[lo] = 0
            if rediffusion_iters > 0:
                fl = feat[lo]
                r_angle, r_pick = uniform(key, it, lo, 9), uniform(key, it, lo, 10)
                head[lo] = least_crowded_heading(
                    fl[F_UP], fl[F_DOWN], fl[F_LEFT], fl[F_RIGHT], r_angle, r_pick
                )
                left[lo] = rediffusion_iters
        h = head[lo]
        if left[lo] > 0:
            left[lo] -= 1
            st = DIFFUSION
        else:
            st = SEARCH
            pts = [(0.0, 0.0, fit[lo])]
            for m in (lo + 1, lo + 2):
                if m < hi:
                    pts.append((x[m] - x[lo], y[m] - y[lo], fit[m]))
            fl = feat[lo]
            if len(pts) == 2:
                pts.append((fl[F_HWORST_X], fl[F_HWORST_Y], fl[F_HWORST_F]))
            elif len(pts) == 1:
                pts += [(fl[F_HBEST_X], fl[F_HBEST_Y], fl[F_HBEST_F]),
                        (fl[F_HWORST_X], fl[F_HWORST_Y], fl[F_HWORST_F])]  # fmt: skip
            gx, gy, ok = triangulate(*pts[0], *pts[1], *pts[2])
            if ok:
                h = math.atan2(inertia * math.sin(h) + gy, inertia * math.cos(h) + gx)
        cx, cy = math.cos(h), math.sin(h)
        if not 0 <= x[lo] + speed * cx <= size:
            cx = -cx
        if not 0 <= y[lo] + speed * cy <= size:
            cy = -cy
        h = math.atan2(cy, cx)
        head[lo] = h
        out_h[lo], out_s[lo], out_v[lo] = h, st, speed
        px, py = x[lo] + speed * math.cos(h), y[lo] + speed * math.sin(h)
        for m in range(lo + 1, hi):
            rank = m - lo
            back = ((rank + 1) // 2) * side * math.sqrt(3) / 2
            lat = side / 2 if rank % 2 else -side / 2
            sx = min(max(px - back * math.cos(h) - lat * math.sin(h), 0.0), size)
            sy = min(max(py - back * math.sin(h) + lat * math.cos(h), 0.0), size)
            d = math.hypot(sx - x[m], sy - y[m])
            out_s[m] = st
            out_h[m], out_v[m] = (
                (h, 0.0) if d < 1e-12 else (math.atan2(sy - y[m], sx - x[m]), min(speed, d))
            )
    return out_h, out_s, out_v


# --- the obstacle query (action.py) -----------------------------------------------------


def _cells_met_in_map_order(x0, y0, dx, dy, cells, reach):
    """Plain-Python twin of the obstacle query: every cell the step meets, in the map's order."""
    met = []
    for k, (cx, cy) in enumerate(cells):
        if abs(cx + 0.5 - x0) > reach or abs(cy + 0.5 - y0) > reach:
            continue
        lo_x, hi_x, lo_y, hi_y = cx - 0.5, cx + 1.5, cy - 0.5, cy + 1.5
        t0, t1 = 0.0, 1.0
        for p, d, lo, hi in ((x0, dx, lo_x, hi_x), (y0, dy, lo_y, hi_y)):
            if d == 0.0:
                if p < lo or p > hi:
                    t0 = 2.0
                continue
            a, b = sorted(((lo - p) / d, (hi - p) / d))
            t0, t1 = max(t0, a), min(t1, b)
        if t0 <= t1:
            met.append(k)
    return met


def obstacle_cells(world, g):
    """Twin of the obstacle placement of :func:`swarmcore.world.make_map` as it was before the
    placement had a bound: rejection sampling off the start grid's box until all are placed."""
    import numpy as np

    from swarmcore.world import start_grid

    gx, gy = start_grid(world)
    margin = world.speed + 1.0
    lo = np.array([gx.min(), gy.min()]) - margin
    hi = np.array([gx.max(), gy.max()]) + margin
    cells = []
    while len(cells) < world.obstacles:
        c = g.uniform(0.0, world.size - 1.0, size=2)
        if np.all(c + 1.0 >= lo) and np.all(c <= hi):
            continue
        cells.append(c)
    return np.array(cells)


def displacement_angle(vx, vy):
    """Twin of sensing.displacement_angle: math.atan2 per element, 0 where (0, 0)."""
    return [
        math.atan2(y, x) if (x != 0.0 or y != 0.0) else 0.0 for x, y in zip(vx, vy, strict=True)
    ]
