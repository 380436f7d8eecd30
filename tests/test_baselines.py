"""The comparison strategies RPSO, A-RPSO, IGES and TFS (paper §2, §5.1).

Each update rule is checked on hand-worked two- or three-robot cases and against a
plain-Python twin (written here from the rules in the modules' docstrings) on states logged
from real episodes; whole episodes are checked for obstacles and for determinism across
worker counts.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import swarmcore
from swarmcore import cli
from swarmcore.engine import Episodes, run_batch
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
    F_NWORST_F,
    F_NWORST_X,
    F_NWORST_Y,
    F_RIGHT,
    F_TGT_X,
    F_TGT_Y,
    F_UP,
    F_VX,
    F_VY,
    N_FEATURES,
)
from swarmcore.strategies import REGISTRY, make, names, pso
from swarmcore.strategies import iges as iges_mod
from swarmcore.strategies import tfs as tfs_mod
from swarmcore.strategies.common import (
    COLLECT,
    DIFFUSION,
    GO_TO_TARGET,
    NO_TARGET,
    PROCESSING,
    SEARCH,
    fast_atan2,
    heading_of,
    least_crowded_heading,
    neighbour_fitness_sum,
    neighbour_offset_sum,
    random_direction,
    target_rule,
    target_rule_args,
    triangulate,
    wrap_heading,
    wrap_select,
)
from swarmcore.world import World, make_map

BASELINES = ["rpso", "arpso", "iges", "tfs"]
KEY = np.uint64(0x1234_5678_9ABC_DEF0)


def _dir(u: float) -> tuple[float, float]:
    """The random unit vector the kernels draw for a uniform u (one of 4096 directions)."""
    a = 2.0 * math.pi * math.floor(u * 4096) / 4096
    return math.cos(a), math.sin(a)


def _ang_close(a: float, b: float, tol: float = 1e-9) -> bool:
    d = (a - b + math.pi) % (2.0 * math.pi) - math.pi
    return abs(d) <= tol


class _Case:
    """One episode of a few robots, set up by hand: features, fitness and positions."""

    def __init__(self, xy, fit, it=5, key=KEY):
        xy = np.asarray(xy, dtype=float)
        self.n = len(xy)
        self.x = xy[None, :, 0].copy()
        self.y = xy[None, :, 1].copy()
        self.fit = np.asarray(fit, dtype=float)[None, :].copy()
        self.feat = np.zeros((1, self.n, N_FEATURES))
        self.feat[0, :, F_FIT] = self.fit[0]
        self.feat[0, :, F_HIST_N] = 10.0
        self.seen = np.full((1, self.n), -1, dtype=np.int64)
        self.keys = np.array([key], dtype=np.uint64)
        self.active = np.ones(1, dtype=np.bool_)
        self.it = it
        self.heading = np.zeros((1, self.n))
        self.state = np.zeros((1, self.n), dtype=np.int8)
        self.speed = np.zeros((1, self.n))

    def nb(self, i, best, worst):
        """Set robot i's neighbour features from robot indices ``best`` and ``worst``."""
        f = self.feat[0, i]
        f[F_NB] = sum(
            1
            for j in range(self.n)
            if j != i and math.hypot(self.x[0, j] - self.x[0, i], self.y[0, j] - self.y[0, i]) <= 20
        )
        f[F_NBEST_X] = self.x[0, best] - self.x[0, i]
        f[F_NBEST_Y] = self.y[0, best] - self.y[0, i]
        f[F_NBEST_F] = self.fit[0, best]
        f[F_NWORST_X] = self.x[0, worst] - self.x[0, i]
        f[F_NWORST_Y] = self.y[0, worst] - self.y[0, i]
        f[F_NWORST_F] = self.fit[0, worst]


# ----------------------------------------------------------------------------- registry


def test_registered_with_the_papers_parameters():
    assert set(BASELINES) <= set(names()) and set(BASELINES) <= set(REGISTRY)
    assert {k: make("rpso").params[k] for k in ("w", "c1", "c2", "c3")} == {
        "w": 3.0, "c1": 1.0, "c2": 2.0, "c3": 0.1,
    }  # fmt: skip
    assert {k: make("arpso").params[k] for k in ("w_ini", "c1", "c2", "alpha", "beta", "c3")} == {
        "w_ini": 1.0, "c1": 0.6, "c2": 0.4, "alpha": 0.3, "beta": 0.7, "c3": 0.1,
    }  # fmt: skip
    assert make("iges").params["size"] == 5
    assert make("tfs", side=12.0).params["side"] == 12.0
    for name in BASELINES:
        with pytest.raises(ValueError, match="unknown parameter"):
            make(name, not_a_parameter=1)


def test_fast_atan2_and_random_direction(rng):
    for _ in range(20000):
        x, y = rng.normal(size=2) * 10.0 ** rng.integers(-6, 6, 2)
        assert abs(fast_atan2(y, x) - math.atan2(y, x)) < 2e-15
    for x, y in [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, -1), (-1, 1e-300), (3, -4)]:
        assert abs(fast_atan2(float(y), float(x)) - math.atan2(y, x)) < 2e-15
    assert fast_atan2(0.0, 0.0) == 0.0
    assert random_direction(0.0) == (1.0, 0.0)
    for u in rng.uniform(0, 1, 100):
        assert random_direction(u) == pytest.approx(_dir(u), abs=1e-15)
    ux, uy = random_direction(0.9999999999)
    assert ux * ux + uy * uy == pytest.approx(1.0)


def test_branch_free_heading_is_bit_identical(rng):
    """heading_of / wrap_select (the vectorised kernels' headings) against the branchy ones."""
    n = 20000
    ys = [rng.normal(0, 5, n), rng.uniform(-1, 1, n) * 10.0 ** rng.integers(-300, 300, n)]
    xs = [rng.normal(0, 5, n), rng.uniform(-1, 1, n) * 10.0 ** rng.integers(-300, 300, n)]
    y = rng.normal(0, 1, n)  # on and next to the octant boundary |y| = |x|, and tan(pi/8)
    ys += [y, y]
    xs += [y * (1 + rng.integers(-2, 3, n) * 2.0**-52) * rng.choice([-1, 1], n),
           y / 0.41421356237309503 * (1 + rng.integers(-2, 3, n) * 2.0**-52)]  # fmt: skip
    special = [0.0, -0.0, 1.0, -1.0, 0.41421356237309503, 5.0, -5.0, 1e-310, -1e-310, 1e300]
    sy, sx = np.meshgrid(special, special)
    ys.append(sy.ravel())
    xs.append(sx.ravel())
    for yv, xv in zip(ys, xs, strict=True):
        for a, b in zip(yv, xv, strict=True):
            want = wrap_heading(fast_atan2(a, b))
            got = heading_of(a, b)
            assert np.float64(got).tobytes() == np.float64(want).tobytes(), (a, b)
    for a in np.concatenate([rng.uniform(-20, 20, n), [math.pi, -math.pi, 0.0, -0.0, 2 * math.pi]]):
        assert np.float64(wrap_select(a)).tobytes() == np.float64(wrap_heading(a)).tobytes(), a


def test_target_rule_args_is_target_rule(rng):
    for _ in range(5000):
        found = float(rng.integers(0, 2))
        tgx, tgy = rng.normal(0, 20, 2) * rng.integers(0, 2, 2)
        vx, vy = rng.normal(0, 3, 2) * rng.integers(0, 2, 2)
        mode, h = target_rule(found, tgx, tgy, vx, vy, 20.0)
        mode2, ay, ax = target_rule_args(found, tgx, tgy, vx, vy, 20.0)
        assert mode2 == mode
        if mode != NO_TARGET:
            assert heading_of(ay, ax) == h


def test_target_rule():
    assert target_rule(0.0, 0.0, 0.0, 1.0, 0.0, 20.0) == (NO_TARGET, 0.0)
    mode, h = target_rule(1.0, 3.0, 4.0, 0.0, -5.0, 20.0)  # within r_t: stay, keep heading
    assert mode == COLLECT and _ang_close(h, -math.pi / 2)
    mode, h = target_rule(1.0, -30.0, 0.0, 5.0, 0.0, 20.0)  # reported, farther: go to it
    assert mode == GO_TO_TARGET and _ang_close(h, math.pi)


def test_neighbour_sums_are_exact_and_order_free(rng):
    x = rng.uniform(0, 60, 40)
    y = rng.uniform(0, 60, 40)
    f = rng.integers(0, 41, 40).astype(float)
    for i in range(40):
        near = [j for j in range(40) if (x[j] - x[i]) ** 2 + (y[j] - y[i]) ** 2 <= 400.0]
        assert neighbour_fitness_sum(x, y, f, i, 400.0) == sum(f[j] for j in near)
        cnt, sx, sy = neighbour_offset_sum(x, y, f, i, 400.0, 0.0, False)
        assert cnt == len(near)
        assert sx == pytest.approx(sum(x[j] - x[i] for j in near), abs=1e-4)
        assert sy == pytest.approx(sum(y[j] - y[i] for j in near), abs=1e-4)
        fm = max(f[j] for j in near)
        cb, bx, _ = neighbour_offset_sum(x, y, f, i, 400.0, fm, True)
        assert cb == sum(1 for j in near if f[j] == fm)
        assert bx == pytest.approx(sum(x[j] - x[i] for j in near if f[j] == fm), abs=1e-4)
    # Bit-for-bit the same in any robot order (the vectorised sum is exact).
    perm = rng.permutation(40)
    inv = np.argsort(perm)
    for i in range(40):
        a = neighbour_offset_sum(x, y, f, i, 400.0, 0.0, False)
        b = neighbour_offset_sum(x[perm], y[perm], f[perm], int(inv[i]), 400.0, 0.0, False)
        assert a == b


# ----------------------------------------------------------------------------- PSO twin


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


def _run_pso(case, adaptive, pb_prev=None, **kw):
    p = {**(make("arpso") if adaptive else make("rpso")).params, **kw}
    mem = pso.dummy_memory(1, case.n) if pb_prev is None else pb_prev
    pso.decide_all(
        case.feat, case.fit, case.x, case.y, case.keys, case.active, case.it,
        float(p.get("w", 0.0)), float(p["c1"]), float(p["c2"]), float(p["c3"]),
        float(p["random_scale"]), bool(p["per_axis"]), adaptive,
        float(p.get("w_ini", 0.0)), float(p.get("alpha", 0.0)), float(p.get("beta", 0.0)), mem,
        20.0, 20.0, 5.0, case.heading, case.state, case.speed,
    )  # fmt: skip
    return mem


def test_rpso_pulls_hand_worked():
    # Robot 0 at rest (just collected), a strictly better neighbour straight above it, no
    # better history record and c3 = 0: the only term is c2 r2 (gbest - x), so it heads +y.
    case = _Case([(100, 100), (100, 110)], [8, 12])
    case.nb(0, 1, 1)
    case.feat[0, 0, F_HBEST_F] = 8.0  # equal to the current fitness: no cognitive pull
    case.feat[0, 0, F_HBEST_X] = -10.0
    _run_pso(case, False, c3=0.0)
    assert _ang_close(case.heading[0, 0], math.pi / 2) and case.state[0, 0] == SEARCH
    assert case.speed[0, 0] == 5.0
    # Equal fitness is no pull either (gbest = the robot itself): only the inertia is left.
    case = _Case([(100, 100), (100, 110)], [12, 12])
    case.nb(0, 1, 1)
    case.feat[0, 0, F_VX], case.feat[0, 0, F_VY] = -3.0, 4.0
    _run_pso(case, False, c3=0.0)
    assert _ang_close(case.heading[0, 0], math.atan2(4.0, -3.0))
    # A better history record behind the robot and w = 0: it turns back to its pbest.
    case = _Case([(100, 100)], [5])
    case.feat[0, 0, F_VX] = 5.0
    case.feat[0, 0, F_HBEST_X], case.feat[0, 0, F_HBEST_F] = -10.0, 7.0
    _run_pso(case, False, c3=0.0, w=0.0)
    assert _ang_close(case.heading[0, 0], math.pi)
    # With w = 3: v = (15, 0) + (-10 r1x, 0): it keeps going forward.
    _run_pso(case, False, c3=0.0)
    assert _ang_close(case.heading[0, 0], 0.0)


def test_rpso_three_robots_against_twin():
    case = _Case([(100, 100), (110, 104), (95, 112)], [10, 13, 7], it=17)
    for i, (b, w) in enumerate([(1, 2), (0, 2), (1, 0)]):
        case.nb(i, b, w)
    case.feat[0, :, F_VX] = [5.0, 0.0, -3.0]
    case.feat[0, :, F_VY] = [0.0, -5.0, 4.0]
    case.feat[0, :, F_HBEST_X] = [-4.0, 3.0, 0.0]
    case.feat[0, :, F_HBEST_Y] = [-3.0, 4.0, -5.0]
    case.feat[0, :, F_HBEST_F] = [11.0, 13.0, 9.0]
    for per_axis in (True, False):
        _run_pso(case, False, per_axis=per_axis)
        for i in range(3):
            h, s, _, _ = _pso_twin(
                case.feat[0, i], case.x[0], case.y[0], case.fit[0], i, KEY, 17,
                w=3.0, c1=1.0, c2=2.0, c3=0.1, scale=5.0, per_axis=per_axis, adaptive=False,
            )  # fmt: skip
            assert _ang_close(case.heading[0, i], h, 1e-12) and case.state[0, i] == s


def test_arpso_inertia_hand_worked():
    # Yang's factors for maximisation: h = 10/20, s = mean/best = 8/12 ->
    # w = 1 - 0.3 (1 - 0.5) + 0.7 (2/3) = 1.31666...
    h = pso.evolution_speed(10.0, 20.0)
    s = pso.aggregation_degree(12.0, 8.0)
    assert h == 0.5 and s == pytest.approx(2 / 3)
    assert pso.adaptive_inertia(1.0, 0.3, 0.7, h, s) == pytest.approx(1.0 - 0.15 + 0.7 * 2 / 3)
    assert pso.evolution_speed(0.0, 0.0) == 1.0 and pso.aggregation_degree(0.0, 0.0) == 1.0
    # Outside every field: h = s = 1, so w = w_ini + beta = 1.7 (the largest inertia).
    assert pso.adaptive_inertia(1.0, 0.3, 0.7, 1.0, 1.0) == pytest.approx(1.7)
    # Falling pbest (an old record forgotten): h = 6/9, symmetric in its arguments.
    assert pso.evolution_speed(9.0, 6.0) == pso.evolution_speed(6.0, 9.0) == pytest.approx(2 / 3)


def test_arpso_three_robots_fitness_history_against_twin():
    # Robot 0 (fitness 8, best history record 20, best remembered fitness last time 10) and
    # neighbours with fitness 12 and 4: w_0 = 1.31666...; the kernel's heading must be the
    # twin's with that inertia, and the memory must now hold 20.
    case = _Case([(100, 100), (110, 100), (100, 112)], [8, 12, 4], it=9)
    case.nb(0, 1, 2)
    case.nb(1, 0, 2)
    case.nb(2, 1, 0)
    case.feat[0, :, F_VX] = [5.0, 0.0, 3.0]
    case.feat[0, :, F_VY] = [0.0, 5.0, -4.0]
    case.feat[0, 0, [F_HBEST_X, F_HBEST_Y, F_HBEST_F]] = -5, 2, 20
    pb_prev = np.array([[10.0, 0.0, 4.0]])
    before = pb_prev.copy()
    _run_pso(case, True, pb_prev=pb_prev)
    assert pb_prev[0].tolist() == [20.0, 12.0, 4.0]
    for i in range(3):
        h, s, wi, pb_now = _pso_twin(
            case.feat[0, i], case.x[0], case.y[0], case.fit[0], i, KEY, 9,
            w=0.0, c1=0.6, c2=0.4, c3=0.1, scale=5.0, per_axis=True, adaptive=True,
            pb_prev=before[0, i],
        )  # fmt: skip
        assert _ang_close(case.heading[0, i], h, 1e-12) and case.state[0, i] == s
    w0 = _pso_twin(case.feat[0, 0], case.x[0], case.y[0], case.fit[0], 0, KEY, 9, w=0.0,
                   c1=0.6, c2=0.4, c3=0.1, scale=5.0, per_axis=True, adaptive=True,
                   pb_prev=10.0)[2]  # fmt: skip
    assert w0 == pytest.approx(1.0 - 0.3 * 0.5 + 0.7 * (8.0 / 12.0))


def test_pso_target_rules_come_first():
    case = _Case([(100, 100), (115, 100)], [40, 37])
    case.feat[0, 0, F_FOUND], case.feat[0, 0, F_TGT_X] = 1.0, 2.0  # own target: collect
    case.feat[0, 1, F_FOUND], case.feat[0, 1, F_TGT_X] = 1.0, -25.0  # reported: go there
    pb = np.zeros((1, 2))
    _run_pso(case, True, pb_prev=pb)
    assert case.state[0].tolist() == [PROCESSING, PROCESSING]
    assert _ang_close(case.heading[0, 1], math.pi)
    assert pb[0].tolist() == [40.0, 37.0]  # the memory follows collecting robots too


# ----------------------------------------------------------------------------- IGES


def test_iges_sub_strategy_choice():
    size = 5.0
    assert iges_mod.sub_strategy(0.0, size, 7.0, 0.0, 0.0) == iges_mod.LONE
    assert iges_mod.sub_strategy(5.0, size, 7.0, 9.0, 3.0) == iges_mod.EXPLODE_LARGE  # 6 > 5
    assert iges_mod.sub_strategy(4.0, size, 7.0, 9.0, 3.0) == iges_mod.TO_BEST  # 5, not > 5
    assert iges_mod.sub_strategy(2.0, size, 7.0, 7.0, 7.0) == iges_mod.EXPLODE_FLAT
    assert iges_mod.sub_strategy(2.0, size, 0.0, 0.0, 0.0) == iges_mod.EXPLODE_FLAT
    assert iges_mod.sub_strategy(1.0, size, 7.0, 8.0, 8.0) == iges_mod.TO_BEST


def _run_iges(case, **kw):
    p = {**make("iges").params, **kw}
    iges_mod.decide_all(
        case.feat, case.x, case.y, case.fit, case.keys, case.active, case.it,
        float(p["size"]), float(p["inertia"]), float(p["noise"]), 20.0, 20.0, 5.0,
        case.heading, case.state, case.speed,
    )  # fmt: skip


def test_iges_three_robots_hand_worked():
    # Robot 0 (fitness 3) with neighbours of fitness 5 at (110, 100) and (100, 110): the
    # centre of the best is (105, 105), d = (1, 1)/sqrt 2; with v = (1, 0), inertia 0.5 and
    # no noise the heading is atan2(0.7071, 0.5 + 0.7071).
    case = _Case([(100, 100), (110, 100), (100, 110)], [3, 5, 5])
    case.nb(0, 1, 1)
    case.feat[0, 0, F_NWORST_F] = 5.0
    case.feat[0, :, F_VX] = 5.0
    _run_iges(case, noise=0.0)
    r = 1 / math.sqrt(2)
    assert _ang_close(case.heading[0, 0], math.atan2(r, 0.5 + r), 1e-12)
    # Robot 1 (fitness 5) sees robot 0 (10 away) and robot 2 (14.1 away): its best members
    # are itself and robot 2, whose centre (105, 105) lies at (-5, 5) from it.
    case.nb(1, 2, 0)
    _run_iges(case, noise=0.0)
    d = np.array([-5.0, 5.0]) / math.hypot(5, 5)
    assert _ang_close(case.heading[0, 1], math.atan2(d[1], 0.5 + d[0]), 1e-12)
    # A flat group explodes: all fitness 5, centre (103.33, 103.33), robot 0 moves to (-1, -1).
    flat = _Case([(100, 100), (110, 100), (100, 110)], [5, 5, 5])
    flat.nb(0, 1, 1)
    flat.feat[0, :, F_VX] = 5.0
    _run_iges(flat, noise=0.0)
    assert _ang_close(flat.heading[0, 0], math.atan2(-r, 0.5 - r), 1e-12)
    # The same geometry with the threshold lowered to 2: too large, explodes too.
    case2 = _Case([(100, 100), (110, 100), (100, 110)], [3, 5, 5])
    case2.nb(0, 1, 1)
    case2.feat[0, :, F_VX] = 5.0
    _run_iges(case2, noise=0.0, size=2)
    assert _ang_close(case2.heading[0, 0], math.atan2(-r, 0.5 - r), 1e-12)


def test_iges_lone_robot_climbs_on_its_history():
    # A lone robot moving +x whose best record lies up and worst down: d = v + unit(0, 1)...
    case = _Case([(500, 500)], [6])
    case.feat[0, 0, F_VX] = 5.0
    case.feat[0, 0, [F_HBEST_X, F_HBEST_Y, F_HBEST_F]] = -2, 3, 7
    case.feat[0, 0, [F_HWORST_X, F_HWORST_Y, F_HWORST_F]] = -2, -3, 5
    _run_iges(case, noise=0.0)
    # ...heading = unit(0.5 (1, 0) + (1, 0) + (0, 1)) = atan2(1, 1.5).
    assert _ang_close(case.heading[0, 0], math.atan2(1.0, 1.5), 1e-12)
    # Equal history fitness: no history term, straight on.
    case.feat[0, 0, F_HWORST_F] = 7.0
    _run_iges(case, noise=0.0)
    assert _ang_close(case.heading[0, 0], 0.0)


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


# ----------------------------------------------------------------------------- TFS


def test_tfs_teams():
    assert tfs_mod.n_teams(50) == 16
    assert [tfs_mod.team_bounds(k, 50) for k in (0, 1, 15)] == [(0, 3), (3, 6), (45, 50)]
    assert tfs_mod.n_teams(2) == 1 and tfs_mod.team_bounds(0, 2) == (0, 2)
    assert tfs_mod.team_bounds(0, 3) == (0, 3)


def test_tfs_follower_slots_hand_worked():
    # A leader whose next position is (105, 100), heading +x, side 10: the triangle's other
    # corners are 8.66 behind and 5 to either side; extra followers a row further back.
    h = 10 * math.sqrt(3) / 2
    expect = {1: (105 - h, 105), 2: (105 - h, 95), 3: (105 - 2 * h, 105), 4: (105 - 2 * h, 95)}
    for rank, (sx, sy) in expect.items():
        got = tfs_mod.follower_slot(105.0, 100.0, 1.0, 0.0, rank, 10.0)
        assert got == pytest.approx((sx, sy), abs=1e-12)
    # Heading +y: "left" is -x.
    assert tfs_mod.follower_slot(0.0, 0.0, 0.0, 1.0, 1, 10.0) == pytest.approx((-5.0, -h))
    # The three corners form an equilateral triangle.
    a = np.array([105.0, 100.0])
    b = np.array(tfs_mod.follower_slot(105.0, 100.0, 1.0, 0.0, 1, 10.0))
    c = np.array(tfs_mod.follower_slot(105.0, 100.0, 1.0, 0.0, 2, 10.0))
    assert [np.linalg.norm(a - b), np.linalg.norm(b - c), np.linalg.norm(c - a)] == pytest.approx(
        [10.0, 10.0, 10.0]
    )


def test_tfs_reflects_the_heading_before_the_wall():
    assert _ang_close(tfs_mod.reflect_heading(998.0, 500.0, 0.0, 5.0, 1000.0), math.pi)
    assert _ang_close(tfs_mod.reflect_heading(2.0, 2.0, -3 * math.pi / 4, 5.0, 1000.0), math.pi / 4)
    assert _ang_close(tfs_mod.reflect_heading(500.0, 500.0, 1.0, 5.0, 1000.0), 1.0)


def _run_tfs(case, head, left, busy, **kw):
    p = {**make("tfs").params, **kw}
    targets = np.array(getattr(case, "targets", [(0.0, 0.0)]), dtype=float)
    tx = targets[None, :, 0].copy()
    ty = targets[None, :, 1].copy()
    tfs_mod.decide_all(
        case.feat, case.x, case.y, case.fit, case.seen, tx, ty, case.keys, case.active, case.it,
        head, left, busy, float(p["side"]), int(p["diffusion_iters"]),
        int(p["rediffusion_iters"]), float(p["jitter"]), float(p["inertia"]),
        20.0, 5.0, 1000.0, case.heading, case.state, case.speed,
    )  # fmt: skip


def _tfs_mem(n):
    return np.zeros((1, n)), np.zeros((1, n), dtype=np.int64), np.zeros((1, n), dtype=np.int8)


def test_tfs_initial_diffusion_headings_and_followers():
    # Six robots: two teams; at iteration 1 with no jitter the leaders take 0 and pi.
    case = _Case([(500, 500), (502, 500), (504, 500), (500, 502), (502, 502), (504, 502)],
                 [0] * 6, it=1)  # fmt: skip
    head, left, busy = _tfs_mem(6)
    _run_tfs(case, head, left, busy, jitter=0.0)
    assert _ang_close(case.heading[0, 0], 0.0) and _ang_close(case.heading[0, 3], math.pi)
    assert case.state[0].tolist() == [DIFFUSION] * 6
    assert left[0, 0] == 29 and left[0, 3] == 29  # iterations 2..30 still to diffuse
    # Follower 1 of team 0 aims at (505 - 8.66, 505), follower 2 at (505 - 8.66, 495).
    for m, sy in ((1, 505.0), (2, 495.0)):
        sx = 505.0 - 10 * math.sqrt(3) / 2
        dx, dy = sx - case.x[0, m], sy - case.y[0, m]
        assert _ang_close(case.heading[0, m], math.atan2(dy, dx), 1e-12)
        assert case.speed[0, m] == pytest.approx(min(5.0, math.hypot(dx, dy)))
    # With jitter, the heading is 2 pi k / n_t + (2 U - 1) jitter, U from the leader's slot 8.
    head, left, busy = _tfs_mem(6)
    _run_tfs(case, head, left, busy)
    u = uniform(KEY, 1, 3, 8)
    assert _ang_close(head[0, 3], math.pi + (2 * u - 1) * 0.2, 1e-12)


def test_tfs_search_triangulates_the_team():
    # Leader at (500, 500) heading +x, followers in formation; fitness rises towards +y on
    # the leader's left: b = follower 1 (f 12), m = leader (11), w = follower 2 (10), all on
    # distinct levels -> g from the triangulation, heading = unit(0.3 (1, 0) + g).
    h = 10 * math.sqrt(3) / 2
    case = _Case([(500, 500), (500 - h, 505), (500 - h, 495)], [11, 12, 10], it=50)
    head, left, busy = _tfs_mem(3)
    head[0, 0] = 0.0
    _run_tfs(case, head, left, busy)
    gx, gy, ok = triangulate(0.0, 0.0, 11.0, -h, 5.0, 12.0, -h, -5.0, 10.0)
    assert ok
    expect = math.atan2(gy, 0.3 + gx)
    assert _ang_close(case.heading[0, 0], expect, 1e-12) and _ang_close(head[0, 0], expect, 1e-12)
    assert case.state[0].tolist() == [SEARCH] * 3
    # All three equal: no gradient, the heading stays.
    case.fit[0] = [11, 11, 11]
    head[0, 0] = 0.25
    _run_tfs(case, head, left, busy)
    assert _ang_close(case.heading[0, 0], 0.25, 1e-12)


def test_tfs_team_goes_to_a_members_target_then_rediffuses():
    # Follower 2 perceives target 0 (within r_t): it collects; the leader and follower 1
    # head straight for the target, all in the processing state.
    case = _Case([(500, 500), (491, 505), (491, 495)], [30, 31, 33], it=50)
    case.targets = [(480.0, 490.0)]
    case.seen[0, 2] = 0
    case.feat[0, 2, F_FOUND] = 1.0
    case.feat[0, 2, F_TGT_X], case.feat[0, 2, F_TGT_Y] = 480 - 491, 490 - 495
    head, left, busy = _tfs_mem(3)
    _run_tfs(case, head, left, busy)
    assert case.state[0].tolist() == [PROCESSING] * 3 and busy[0, 0] == 1
    assert _ang_close(case.heading[0, 0], math.atan2(-10, -20), 1e-12)
    assert _ang_close(case.heading[0, 1], math.atan2(-15, -11), 1e-12)
    # The target is gone: the leader re-diffuses into its least crowded sector for 30 steps.
    case.seen[0, 2] = -1
    case.feat[0, 2, F_FOUND] = 0.0
    case.it = 51
    case.feat[0, 0, F_UP], case.feat[0, 0, F_DOWN] = 3.0, 1.0
    case.feat[0, 0, F_LEFT], case.feat[0, 0, F_RIGHT] = 2.0, 4.0
    _run_tfs(case, head, left, busy)
    r_angle, r_pick = uniform(KEY, 51, 0, 9), uniform(KEY, 51, 0, 10)
    expect = least_crowded_heading(3.0, 1.0, 2.0, 4.0, r_angle, r_pick)
    assert -3 * math.pi / 4 <= expect <= -math.pi / 4  # the "down" sector
    assert _ang_close(case.heading[0, 0], expect, 1e-12)
    assert case.state[0].tolist() == [DIFFUSION] * 3 and left[0, 0] == 29 and busy[0, 0] == 0


# ----------------------------------------------------------------------------- logged twins


def _logged(name, robots=30, targets=5, maps=2, runs=2, every=7, max_iters=400):
    """Inputs and outputs of the strategy's decide at every ``every``-th iteration.

    Each row: (episode, feat, x, y, fit, seen, tx, ty, key, it, heading, state, speed, memory
    after the decision), one per live episode.
    """
    rows = []
    strat = make(name)

    def rec(step):
        if step.it % every:
            return
        for r in np.flatnonzero(step.active):
            rows.append((
                int(step.episode[r]), step.feat[r].copy(), step.x[r].copy(), step.y[r].copy(),
                step.fit[r].copy(), step.seen[r].copy(), step.tx[r].copy(), step.ty[r].copy(),
                np.uint64(step.keys[r]), step.it, step.heading[r].copy(),
                step.next_state[r].copy(), step.speed[r].copy(),
                {k: v[r].copy() for k, v in step.memory.items()},
            ))  # fmt: skip

    world = World(robots=robots, targets=targets, max_iters=max_iters)
    run_batch(strat, world, Episodes.grid(5, maps, runs), 5, recorder=rec)
    return rows


def test_iges_kernel_equals_twin_on_logged_states():
    rows = _logged("iges")
    assert len(rows) > 50
    for _, feat, x, y, fit, _, _, _, key, it, heading, state, speed, _ in rows:
        for i in range(len(x)):
            h, s = _iges_twin(feat[i], x, y, fit, i, key, it)
            assert _ang_close(heading[i], h, 1e-9), (it, i)
            assert state[i] == s and speed[i] == 5.0


def test_rpso_kernel_equals_twin_on_logged_states():
    rows = _logged("rpso")
    for _, feat, x, y, fit, _, _, _, key, it, heading, state, _, _ in rows:
        for i in range(len(x)):
            h, s, _, _ = _pso_twin(feat[i], x, y, fit, i, key, it, w=3.0, c1=1.0, c2=2.0,
                                   c3=0.1, scale=5.0, per_axis=True, adaptive=False)  # fmt: skip
            assert _ang_close(heading[i], h, 1e-9) and state[i] == s, (it, i)


def test_arpso_kernel_equals_twin_on_logged_states():
    rows = _logged("arpso", every=1)
    prev: dict[int, np.ndarray] = {}
    for ep, feat, x, y, fit, _, _, _, key, it, heading, state, _, mem in rows:
        pb_prev = prev.get(ep, np.zeros(len(x)))
        for i in range(len(x)):
            h, s, _, pb_now = _pso_twin(
                feat[i], x, y, fit, i, key, it, w=0.0, c1=0.6, c2=0.4, c3=0.1, scale=5.0,
                per_axis=True, adaptive=True, pb_prev=pb_prev[i],
            )  # fmt: skip
            assert _ang_close(heading[i], h, 1e-9) and state[i] == s, (it, i)
            assert mem["pb_prev"][i] == pb_now
        prev[ep] = mem["pb_prev"]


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


@pytest.mark.parametrize("robots", [31, 5, 2])
def test_tfs_kernel_equals_twin_on_logged_states(robots):
    rows = _logged("tfs", robots=robots, every=1, max_iters=300)
    mem: dict[int, tuple] = {}
    for ep, feat, x, y, fit, seen, tx, ty, key, it, heading, state, speed, after in rows:
        n = len(x)
        head, left, busy = mem.get(ep, (np.zeros(n), np.zeros(n, int), np.zeros(n, int)))
        head, left, busy = head.copy(), left.copy(), busy.copy()
        h, s, v = _tfs_twin(feat, x, y, fit, seen, tx, ty, key, it, head, left, busy)
        for i in range(n):
            assert _ang_close(heading[i], h[i], 1e-9), (ep, it, i)
            assert state[i] == s[i] and speed[i] == pytest.approx(v[i], abs=1e-12), (ep, it, i)
        lead = np.arange(0, max(1, n // 3)) * 3
        assert np.allclose(np.cos(after["head"][lead]), np.cos(head[lead]), atol=1e-9)
        assert (after["left"][lead] == left[lead]).all()
        assert (after["busy"][lead] == busy[lead]).all()
        mem[ep] = (after["head"], after["left"], after["busy"])


def test_logged_states_of_all_baselines_are_valid():
    for name in BASELINES:
        for *_, heading, state, speed, _ in _logged(name, every=3):
            assert np.all((heading > -math.pi - 1e-12) & (heading <= math.pi + 1e-12))
            assert set(np.unique(state)) <= {SEARCH, PROCESSING, DIFFUSION}
            assert np.all((speed >= 0.0) & (speed <= 5.0))


# ----------------------------------------------------------------------------- episodes


@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize("look", [1.0, 4.0])
def test_no_robot_ever_inside_an_obstacle(name, look):
    world = World(robots=50, obstacles=100, max_iters=600, obstacle_lookahead=look)
    eps = Episodes.grid(3, 2, 2)
    cells = {int(m): make_map(world, 3, int(m)).obstacles for m in np.unique(eps.maps)}
    maps = eps.maps.copy()
    worst = [np.inf]
    checked = [0]

    def rec(step):
        for r in np.flatnonzero(step.active):
            c = cells[int(maps[step.episode[r]])]
            # Robot body (1 x 1 around the centre) against each cell: overlap iff both
            # centre offsets are < 1 (the cell's centre is its corner + 0.5).
            dx = np.abs(step.x[r][:, None] - (c[:, 0] + 0.5)[None, :])
            dy = np.abs(step.y[r][:, None] - (c[:, 1] + 0.5)[None, :])
            gap = np.maximum(dx, dy).min()
            worst[0] = min(worst[0], gap)
            checked[0] += 1

    iters, _ = run_batch(make(name), world, eps, 3, recorder=rec)
    assert checked[0] == int(iters.sum())
    assert worst[0] >= 1.0 - 1e-9, worst[0]
    assert worst[0] < 3.0  # robots did come close to obstacles, so the rule was exercised


@pytest.mark.parametrize("name", BASELINES)
def test_one_and_two_workers_give_identical_episodes(name):
    kw = dict(robots=25, targets=4, maps=3, runs_per_map=3, seed=4, max_iters=1500)
    a = swarmcore.simulate(name, workers=1, **kw)
    b = swarmcore.simulate(name, workers=2, **kw)
    assert a.iterations.tolist() == b.iterations.tolist()
    assert a.censored.sum() == 0
    # And a different batching: the last map alone gives the same three episodes.
    world = World(robots=25, targets=4, max_iters=1500)
    alone, _ = run_batch(make(name), world, Episodes.grid(4, 3, 3).take(slice(6, 9)), 4)
    assert alone.tolist() == a.iterations[6:].tolist()


def test_simulate_cli_runs_each_baseline(capsys):
    for name in BASELINES:
        rc = cli.main(["simulate", "--strategy", name, "--robots", "12", "--targets", "2",
                       "--maps", "1", "--runs-per-map", "2", "--workers", "1"])  # fmt: skip
        assert rc == 0
        out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        assert out["strategy"] == name and out["episodes"] == 2
