"""RPSO and A-RPSO (strategies/pso.py, rpso.py, arpso.py; paper §2, §5.1): hand-worked two-
or three-robot cases and the plain-Python twin on states logged from real episodes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import KEY, _ang_close, _Case, _logged
from reference import _pso_twin

from swarmcore.sensing import (
    F_FOUND,
    F_HBEST_F,
    F_HBEST_X,
    F_HBEST_Y,
    F_TGT_X,
    F_VX,
    F_VY,
)
from swarmcore.states import PROCESSING, SEARCH
from swarmcore.strategies import make, pso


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
