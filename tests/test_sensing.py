"""The sensing kernel against the plain-Python twin of Table 1, on random worlds."""

import math

import numba as nb
import numpy as np
import pytest
import reference
from reference import features

from swarmcore.sensing import (
    N_FEATURES,
    displacement_angle,
    fitness_and_target,
    fitness_and_targets,
    sense,
)

MEM = 10


def random_worlds(rng, n_ep=4, n_rob=30, n_tgt=6):
    """Robots partly clustered (so neighbourhoods are rich), some targets collected."""
    x = np.empty((n_ep, n_rob))
    y = np.empty((n_ep, n_rob))
    for e in range(n_ep):
        centre = rng.uniform(200, 800, size=2)
        half = n_rob // 2
        x[e, :half] = centre[0] + rng.normal(0, 15, half)
        y[e, :half] = centre[1] + rng.normal(0, 15, half)
        x[e, half:] = rng.uniform(0, 1000, n_rob - half)
        y[e, half:] = rng.uniform(0, 1000, n_rob - half)
    x = np.clip(x, 0, 1000)
    y = np.clip(y, 0, 1000)
    tx = np.empty((n_ep, n_tgt))
    ty = np.empty((n_ep, n_tgt))
    for e in range(n_ep):
        # one target inside the cluster, so that perceiving and reporting happen
        tx[e, 0], ty[e, 0] = x[e, 0] + 3.0, y[e, 0] - 4.0
        tx[e, 1:] = rng.uniform(0, 1000, n_tgt - 1)
        ty[e, 1:] = rng.uniform(0, 1000, n_tgt - 1)
    alive = rng.random((n_ep, n_tgt)) < 0.8
    alive[:, 0] = True
    w = {
        "x": x, "y": y,
        "vx": rng.normal(0, 3, (n_ep, n_rob)), "vy": rng.normal(0, 3, (n_ep, n_rob)),
        "state": rng.choice(np.array([-1, 0, 1], dtype=np.int8), (n_ep, n_rob)),
        "tstate": rng.integers(0, 300, (n_ep, n_rob)),
        "hist_x": np.clip(x[..., None] + rng.normal(0, 10, (n_ep, n_rob, MEM)), 0, 1000),
        "hist_y": np.clip(y[..., None] + rng.normal(0, 10, (n_ep, n_rob, MEM)), 0, 1000),
        "hist_f": rng.integers(0, 4, (n_ep, n_rob, MEM)).astype(float),  # many ties
        "hist_n": rng.integers(0, MEM + 1, (n_ep, n_rob)),
        "hist_head": rng.integers(0, MEM, (n_ep, n_rob)),
        "tx": tx, "ty": ty, "alive": alive,
        "keys": rng.integers(0, 2**63, n_ep).astype(np.uint64),
    }  # fmt: skip
    return w


def run_kernel(w, it=17, active=None):
    n_ep, n_rob = w["x"].shape
    feat = np.full((n_ep, n_rob, N_FEATURES), np.nan)
    fit = np.zeros((n_ep, n_rob))
    seen = np.zeros((n_ep, n_rob), dtype=np.int64)
    act = np.ones(n_ep, dtype=np.bool_) if active is None else active
    sense(
        w["x"], w["y"], w["vx"], w["vy"], w["state"], w["tstate"],
        w["hist_x"], w["hist_y"], w["hist_f"], w["hist_n"], w["hist_head"],
        w["tx"], w["ty"], w["alive"], w["keys"], act, it, 20.0, 20.0, 5.0, 40.0, feat, fit, seen,
    )  # fmt: skip
    return feat, fit, seen


def episode_dict(w, e):
    n_rob = w["x"].shape[1]
    hist = []
    for i in range(n_rob):
        n, head = int(w["hist_n"][e, i]), int(w["hist_head"][e, i])
        idx = [(head - n + m) % MEM for m in range(n)]  # oldest first
        hist.append(
            [(w["hist_x"][e, i, k], w["hist_y"][e, i, k], w["hist_f"][e, i, k]) for k in idx]
        )
    return {
        "x": list(w["x"][e]), "y": list(w["y"][e]), "vx": list(w["vx"][e]), "vy": list(w["vy"][e]),
        "state": list(w["state"][e]), "tstate": list(w["tstate"][e]), "hist": hist,
        "targets": list(zip(w["tx"][e], w["ty"][e], strict=True)), "alive": list(w["alive"][e]),
    }  # fmt: skip


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kernel_matches_plain_python_twin(seed):
    w = random_worlds(np.random.default_rng(seed))
    feat, _, _ = run_kernel(w, it=17)
    n_ep, n_rob, _ = feat.shape
    for e in range(n_ep):
        ep = episode_dict(w, e)
        for i in range(n_rob):
            ref = features(ep, i, w["keys"][e], 17)
            np.testing.assert_allclose(
                feat[e, i], ref, rtol=0, atol=1e-9, err_msg=f"episode {e} robot {i}"
            )


def test_rich_cases_are_exercised():
    w = random_worlds(np.random.default_rng(0))
    feat, _, seen = run_kernel(w)
    nb = feat[..., 7]
    assert nb.max() >= 5 and (nb == 0).any()
    assert (seen >= 0).any()
    reported = (feat[..., 4] == 1) & (seen < 0)
    assert reported.any(), "some robot must learn of a target from a neighbour"


def test_neighbour_set_is_exactly_the_robots_within_20(rng):
    n = 40
    x = np.full((1, n), 500.0)
    y = np.full((1, n), 500.0)
    # robot 0 at the centre; others on exact distances around the radius
    d = np.linspace(0.0, 40.0, n - 1)
    ang = rng.uniform(-np.pi, np.pi, n - 1)
    x[0, 1:] += d * np.cos(ang)
    y[0, 1:] += d * np.sin(ang)
    w = random_worlds(rng, n_ep=1, n_rob=n)
    w["x"], w["y"] = x, y
    feat, _, _ = run_kernel(w)
    dist = np.hypot(x[0, 1:] - 500.0, y[0, 1:] - 500.0)
    assert feat[0, 0, 7] == np.sum(dist <= 20.0)
    assert feat[0, 0, 8:12].sum() == feat[0, 0, 7]


def test_sector_counts_on_a_hand_worked_case():
    w = random_worlds(np.random.default_rng(3), n_ep=1, n_rob=6)
    # robot 0 at (500, 500); one neighbour up, two down, one left, none right, one too far
    w["x"][0] = [500.0, 501.0, 499.0, 500.0, 490.0, 530.0]
    w["y"][0] = [500.0, 510.0, 490.0, 485.0, 502.0, 500.0]
    feat, _, _ = run_kernel(w)
    assert list(feat[0, 0, 7:12]) == [4, 1, 2, 1, 0]


def test_inactive_episodes_are_left_untouched():
    w = random_worlds(np.random.default_rng(4), n_ep=2)
    feat, _, _ = run_kernel(w, active=np.array([True, False]))
    assert np.isfinite(feat[0]).all()
    assert np.isnan(feat[1]).all()


# --- the neighbour search and the per-episode fitness pass against brute force -------------


def _brute_neighbourhood(x, y, fit, seen, i, r=20.0):
    """Dims 7-11 and 20-25 plus the reporter of robot i, by looking at every other robot.

    The same squared distance as the kernel (dx * dx + dy * dy <= r * r), the tie rules of
    the module docstring: best = max fitness, then nearest, then lowest index; worst = min
    fitness, then nearest, then lowest index; reporter = nearest perceiving, then lowest index.
    """
    nb = []
    for j in range(len(x)):
        dx = x[j] - x[i]
        dy = y[j] - y[i]
        d2 = dx * dx + dy * dy
        if j != i and d2 <= r * r:
            nb.append((j, dx, dy, d2))
    sectors = [0, 0, 0, 0]  # up, down, left, right
    for _, dx, dy, _ in nb:
        if dy > abs(dx):
            sectors[0] += 1
        elif -dy > abs(dx):
            sectors[1] += 1
        elif dx >= 0.0:
            sectors[3] += 1
        else:
            sectors[2] += 1
    best = min(nb, key=lambda t: (-fit[t[0]], t[3], t[0]))[0] if nb else -1
    worst = min(nb, key=lambda t: (fit[t[0]], t[3], t[0]))[0] if nb else -1
    rep = [t for t in nb if seen[t[0]] >= 0]
    reporter = min(rep, key=lambda t: (t[3], t[0]))[0] if rep else -1
    return len(nb), sectors, best, worst, reporter


def _tricky_world(rng, n_rob, spread):
    """Clusters, coincident robots, robots at exactly r (and just inside and outside) from
    others, equal distances in several directions, robots on the map's edges."""
    w = random_worlds(rng, n_ep=1, n_rob=n_rob)
    x = rng.uniform(0, spread, n_rob)
    y = rng.uniform(0, spread, n_rob)
    x[:8] = [500.0, 520.0, 480.0, 500.0, 500.0, 512.0, 500.0, 500.0]  # around robot 0:
    y[:8] = [500.0, 500.0, 500.0, 520.0, 480.0, 516.0, 500.0, 479.99999999999994]
    # 1-5 at exactly 20 (5: 12-16-20), 6 coincident, 7 just outside
    x[8:12] = [0.0, 0.0, 20.0, 1000.0]  # on the edges, 8-10 exactly 20 apart
    y[8:12] = [0.0, 20.0, 0.0, 1000.0]
    k = n_rob // 2
    x[12:k] = 700.0 + rng.integers(-4, 5, k - 12) * 5.0  # a lattice: many equal distances
    y[12:k] = 300.0 + rng.integers(-4, 5, k - 12) * 5.0
    w["x"], w["y"] = x[None, :], y[None, :]
    # targets over the clusters so that fitness varies and ties in fitness are common
    w["tx"][0, :3] = [505.0, 690.0, 10.0]
    w["ty"][0, :3] = [495.0, 310.0, 5.0]
    w["alive"][0, :3] = True
    return w


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("n_rob, spread", [(40, 1000.0), (60, 120.0), (200, 1000.0), (24, 30.0)])
def test_neighbour_search_equals_brute_force(seed, n_rob, spread):
    w = _tricky_world(np.random.default_rng(seed), n_rob, spread)
    feat, fit, seen = run_kernel(w)
    x, y = w["x"][0], w["y"][0]
    for i in range(n_rob):
        cnt, sectors, best, worst, reporter = _brute_neighbourhood(x, y, fit[0], seen[0], i)
        f = feat[0, i]
        assert f[7] == cnt and list(f[8:12]) == sectors, i
        if cnt:
            assert tuple(f[20:23]) == (x[best] - x[i], y[best] - y[i], fit[0, best]), i
            assert tuple(f[23:26]) == (x[worst] - x[i], y[worst] - y[i], fit[0, worst]), i
        else:
            assert not f[20:26].any()
        tgt = seen[0, i] if seen[0, i] >= 0 else (seen[0, reporter] if reporter >= 0 else -1)
        assert f[4] == (1.0 if tgt >= 0 else 0.0), i
        if tgt >= 0:
            assert (f[5], f[6]) == (w["tx"][0, tgt] - x[i], w["ty"][0, tgt] - y[i]), i
    if seed == 0 and n_rob == 40:  # the hand-placed cases came out as intended
        assert feat[0, 0, 7] == 6 and list(feat[0, 0, 8:12]) == [2, 1, 1, 2]


def test_fitness_pass_equals_the_pointwise_function(rng):
    n, m = 500, 8
    tx = rng.uniform(0, 1000, m)
    ty = rng.uniform(0, 1000, m)
    tx[:2], ty[:2] = [400.0, 430.0], [300.0, 300.0]  # 30 apart: points equidistant to both
    alive = np.ones(m, dtype=np.bool_)
    alive[5] = False
    x = rng.uniform(0, 1000, n)
    y = rng.uniform(0, 1000, n)
    ang = rng.uniform(-np.pi, np.pi, 100)
    rad = rng.choice(np.array([0.0, 5.0, 15.0, 20.0, 25.0, 195.0, 200.0]), 100)
    x[:100] = tx[0] + rad * np.cos(ang)  # on ring edges, at r_t, at the field's edge
    y[:100] = ty[0] + rad * np.sin(ang)
    x[100:120] = tx[0] + 15.0  # equidistant from targets 0 and 1 (nearer: the lower index)
    y[100:120] = ty[0] + rng.integers(-10, 11, 20)
    x[120:130] = tx[0] + [0.0, 20.0, -20.0, 12.0, 16.0, 0.0, 0.0, 200.0, -200.0, 120.0]
    y[120:130] = ty[0] + [20.0, 0.0, 0.0, 16.0, 12.0, -20.0, 0.0, 0.0, 0.0, 160.0]
    x[130:140] = tx[5]  # on a collected target
    y[130:140] = ty[5]
    fit = np.empty(n)
    seen = np.empty(n, dtype=np.int64)
    scratch = np.empty(n)
    _fitness_pass(x, y, tx, ty, alive, fit, seen, scratch)
    for i in range(n):
        f1, s1 = fitness_and_target(x[i], y[i], tx, ty, alive, 5.0, 40.0, 20.0)
        assert (fit[i], seen[i]) == (f1, s1), i
    assert (seen[100:120] == 0).all() and (seen >= 0).sum() > 20


@nb.njit(cache=False)
def _fitness_pass(x, y, tx, ty, alive, fit, seen, scratch):
    fitness_and_targets(x, y, tx, ty, alive, 5.0, 40.0, 20.0, fit, seen, scratch)


def test_the_displacement_angle_is_libms_atan2_on_every_row():
    """Bitwise libm's (the twin's math.atan2), on displacements of every octant, axis, zero
    and sizes from 1e-300 to 1e300."""
    g = np.random.default_rng(8)
    v = g.normal(size=(20000, 2)) * 10.0 ** g.integers(-300, 300, size=(20000, 1))
    v[:8] = [[0.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0], [-0.0, -3.0],
             [-2.0, -0.0], [5e-324, 0.0]]  # fmt: skip
    got = displacement_angle(v[:, 0].copy(), v[:, 1].copy())
    want = np.array(reference.displacement_angle(v[:, 0].tolist(), v[:, 1].tolist()))
    assert got.tobytes() == want.tobytes()
    assert got[0] == 0.0 and got[2] == math.pi
