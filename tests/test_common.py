"""The strategies' shared kernels (strategies/common.py): headings, the target rule, the
random direction and the neighbour sums."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import _ang_close
from reference import _dir

from swarmcore.strategies.common import (
    COLLECT,
    GO_TO_TARGET,
    NO_TARGET,
    fast_atan2,
    heading_of,
    neighbour_fitness_sum,
    neighbour_offset_sum,
    random_direction,
    target_rule,
    target_rule_args,
    wrap_heading,
    wrap_select,
)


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
