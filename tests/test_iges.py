"""IGES (strategies/iges.py; paper §2, §5.1): hand-worked two- or three-robot cases and the
plain-Python twin on states logged from real episodes."""

from __future__ import annotations

import math

import numpy as np
from conftest import _ang_close, _Case, _logged
from reference import _iges_twin

from swarmcore.sensing import (
    F_HBEST_F,
    F_HBEST_X,
    F_HBEST_Y,
    F_HWORST_F,
    F_HWORST_X,
    F_HWORST_Y,
    F_NWORST_F,
    F_VX,
)
from swarmcore.strategies import iges as iges_mod
from swarmcore.strategies import make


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


def test_iges_kernel_equals_twin_on_logged_states():
    rows = _logged("iges")
    assert len(rows) > 50
    for _, feat, x, y, fit, _, _, _, key, it, heading, state, speed, _ in rows:
        for i in range(len(x)):
            h, s = _iges_twin(feat[i], x, y, fit, i, key, it)
            assert _ang_close(heading[i], h, 1e-9), (it, i)
            assert state[i] == s and speed[i] == 5.0
