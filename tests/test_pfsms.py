"""PFSMS as a pure function of Table 1's vector: logged decisions, hand-worked rules, twin."""

import math

import numpy as np
import pytest
from reference import pfsms as pfsms_twin

from swarmcore.engine import Episodes, run_batch
from swarmcore.strategies import make
from swarmcore.strategies.common import triangulate, wrap_heading
from swarmcore.strategies.pfsms import decide
from swarmcore.world import World


def _log(world, maps=2, runs=2, every=1):
    rows = []

    def rec(step):
        if step.it % every:
            return
        a = step.active
        rows.append((step.feat[a].reshape(-1, 30).copy(), step.heading[a].ravel().copy(),
                     step.next_state[a].ravel().copy()))  # fmt: skip

    run_batch(make("pfsms"), world, Episodes.grid(11, maps, runs), 11, recorder=rec)
    feats = np.concatenate([r[0] for r in rows])
    return feats, np.concatenate([r[1] for r in rows]), np.concatenate([r[2] for r in rows])


@pytest.fixture(scope="module")
def logged():
    return _log(World(robots=30, targets=5))


def test_decisions_recomputed_from_logged_features_equal_logged_actions(logged):
    feats, heading, state = logged
    for k in range(len(feats)):
        h, s = decide(feats[k], 0.9997, 0.55, 2.3, 20.0)
        assert h == heading[k] and s == state[k], k


def test_kernel_agrees_with_the_plain_python_twin(logged):
    feats, heading, state = logged
    idx = np.random.default_rng(0).choice(len(feats), size=4000, replace=False)
    for k in idx:
        h, s = pfsms_twin(list(feats[k]))
        assert s == state[k], k
        assert math.isclose(h, heading[k], abs_tol=1e-9) or math.isclose(
            abs(h - heading[k]), 2 * math.pi, abs_tol=1e-9
        )


def test_every_rule_is_exercised(logged):
    feats, _, state = logged
    assert {-1, 0, 1} <= set(state.tolist())
    assert (feats[:, 4] == 1).any()  # targets found
    assert (feats[:, 12] == 0).any()  # first decisions


def _row(**kw):
    f = np.zeros(30)
    f[12] = 5  # some history unless told otherwise
    f[26:30] = 0.5
    names = {"state": 0, "t": 1, "vx": 2, "vy": 3, "found": 4, "tx": 5, "ty": 6, "n": 7,
             "up": 8, "down": 9, "left": 10, "right": 11, "hn": 12, "fit": 19,
             "r1": 26, "r2": 27, "r3": 28, "r4": 29}  # fmt: skip
    for k, v in kw.items():
        f[names[k]] = v
    return f


def test_own_target_means_processing_and_stay_put():
    h, s = decide(_row(state=1, found=1, tx=10.0, ty=-5.0, vx=3.0, vy=4.0), 0.9997, 0.55, 2.3, 20.0)
    assert s == 0 and math.isclose(h, math.atan2(4.0, 3.0))


def test_neighbours_target_means_head_for_it():
    h, s = decide(_row(state=-1, found=1, tx=-30.0, ty=0.0, vx=5.0), 0.9997, 0.55, 2.3, 20.0)
    assert s == 0 and math.isclose(h, math.pi)


def test_first_decision_heads_into_the_least_crowded_sector():
    # everyone up, down and right: only left (-x) is empty
    f = _row(state=1, hn=0, n=9, up=3, down=3, left=0, right=3, r3=0.5)
    h, s = decide(f, 0.9997, 0.55, 2.3, 20.0)
    assert s == 1 and math.isclose(h, math.pi)
    f[28] = 0.0  # r3 at the sector's edge
    h, _ = decide(f, 0.9997, 0.55, 2.3, 20.0)
    assert math.isclose(h, wrap_heading(math.pi - math.pi / 4))


def test_hold_keeps_diffusion_heading():
    p_hold = 0.9997**6  # t = 5
    f = _row(state=1, t=5, vx=0.0, vy=5.0, r1=p_hold - 1e-6)
    assert decide(f, 0.9997, 0.55, 2.3, 20.0) == (math.pi / 2, 1)
    f[26] = p_hold + 1e-6  # the hold fails: alone (n = 0 <= T_b) -> search
    _, s = decide(f, 0.9997, 0.55, 2.3, 20.0)
    assert s == -1


def test_state_change_diffuses_with_probability_one_minus_tb_over_n():
    # hold fails (r1 = 1); n = 10 > T_b: Pd = 1 - 2.3/10 = 0.77
    base = dict(state=-1, t=50, vx=5.0, n=10, up=4, down=3, left=2, right=1, r1=0.999999)
    assert decide(_row(**base, r2=0.769), 0.9997, 0.55, 2.3, 20.0)[1] == 1
    assert decide(_row(**base, r2=0.771), 0.9997, 0.55, 2.3, 20.0)[1] == -1
    # n = 2 <= T_b: never diffuses
    assert decide(_row(**{**base, "n": 2}, r2=0.0), 0.9997, 0.55, 2.3, 20.0)[1] == -1


def test_processing_without_target_decides_at_once():
    # label 0, target gone, r1 would hold; crowded -> may diffuse (Pd = 0.77 > r2)
    f = _row(state=0, t=3, vx=0.0, n=10, up=4, down=3, left=2, right=1, r1=0.0, r2=0.1)
    assert decide(f, 0.9997, 0.55, 2.3, 20.0)[1] == 1


def _tri(pts, vals):
    return triangulate(*[v for p, f in zip(pts, vals, strict=True) for v in (p[0], p[1], f)])


def test_triangulation_recovers_the_gradient_of_a_linear_field():
    rng = np.random.default_rng(1)
    grad = np.array([0.6, -0.8])
    for _ in range(200):
        pts = rng.uniform(-10, 10, (3, 2))
        gx, gy, ok = _tri(pts, pts @ grad)
        assert ok and gx * grad[0] + gy * grad[1] > 0.999


def test_triangulation_points_uphill_on_average_with_integer_readings():
    rng = np.random.default_rng(2)
    grad = np.array([-0.28, 0.96])
    dots = []
    for _ in range(500):
        pts = rng.uniform(-10, 10, (3, 2))
        gx, gy, ok = _tri(pts, np.floor(pts @ grad))
        if ok:
            dots.append(gx * grad[0] + gy * grad[1])
    assert len(dots) > 300 and np.mean(dots) > 0.7


def test_triangulation_without_information():
    assert triangulate(0, 0, 3, 1, 0, 3, 0, 1, 3)[2] is False
