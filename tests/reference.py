"""Plain-Python twins of the numba kernels, written from the paper's rules, for the tests."""

from __future__ import annotations

import math

from swarmcore.rng import uniform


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
