"""TFS (strategies/tfs.py; paper §2, §5.1): teams, formation slots, hand-worked cases and
the plain-Python twin on states logged from real episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import KEY, _ang_close, _Case, _logged
from reference import _tfs_twin

from swarmcore.rng import uniform
from swarmcore.sensing import (
    F_DOWN,
    F_FOUND,
    F_LEFT,
    F_RIGHT,
    F_TGT_X,
    F_TGT_Y,
    F_UP,
)
from swarmcore.states import DIFFUSION, PROCESSING, SEARCH
from swarmcore.strategies import make
from swarmcore.strategies import tfs as tfs_mod
from swarmcore.strategies.common import (
    least_crowded_heading,
    triangulate,
)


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
