"""Tests of swarmcore.gfwa: the GFWA operators, its convergence, resuming, and the sep-CMA helper.

Convergence thresholds (d = 30, paper setting of 1 firework and 11 sparks, so 12 evaluations per
generation), measured over 20 seeds when the tests were written:

- shifted sphere from f(x0) ~ 2.5e4, amplitude 10, 9000 evaluations: correct GFWA reaches
  1e-12.5 .. 1e-9.2 (median 1e-10.5); with the guiding vector's sign flipped (the pitfall of
  docs/evolution.md section 1.4) only 1e-7.0 .. 1e-5.4. The test asserts < 1e-8 and checks that
  the flipped version fails it.
- shifted Rosenbrock from f(x0) ~ 2.5e4 (x0 within +-2 of the optimum per coordinate),
  amplitude 1, 30000 evaluations: 4.5 .. 22.7 (median 20); the test asserts < 35. (The usual
  30-D Rosenbrock plateau: the lab's GFWA reports errors of a few tens on CEC2013's f6. A
  flipped guide reaches about 19 .. 68 there, so this test checks convergence, not the sign.)
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from swarmcore import gfwa
from swarmcore.gfwa import GFWA, guiding_vector, minimize, minimize_sep_cma

D = 30
_rng = np.random.default_rng(2024)
SHIFT = _rng.uniform(-50.0, 50.0, D)
X0_NEAR = SHIFT + _rng.uniform(-2.0, 2.0, D)


def sphere(X: np.ndarray) -> np.ndarray:
    return np.sum((X - SHIFT) ** 2, axis=1)


def rosenbrock(X: np.ndarray) -> np.ndarray:
    Z = X - SHIFT + 1.0  # optimum at X = SHIFT, value 0
    return np.sum(100.0 * (Z[:, 1:] - Z[:, :-1] ** 2) ** 2 + (Z[:, :-1] - 1.0) ** 2, axis=1)


def _guiding_deltas(d: int, n: int, amplitude: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """n guiding vectors G - x0 from the class, on the linear function f(x) = a . x."""
    a = np.random.default_rng(99).normal(size=d)
    a /= np.linalg.norm(a)
    out = []
    for seed in range(n):
        opt = GFWA(np.zeros(d), budget=13, amplitude=amplitude, sparks=11, seed=seed)
        opt.tell(opt.ask() @ a)  # x0
        opt.tell(opt.ask() @ a)  # the 11 sparks
        out.append(opt.ask()[0])  # the guiding spark, x0 = 0
    return np.array(out), a


# --------------------------------------------------------------------------- the guiding vector


def test_guiding_vector_hand_example():
    sparks = np.array([[0.0, 4.0], [1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [4.0, 0.0]])
    values = np.array([3.0, 0.0, 2.0, 4.0, 1.0])  # best: spark 1, worst: spark 3 (k = 1)
    np.testing.assert_array_equal(guiding_vector(sparks, values, 0.2), [-2.0, 2.0])
    # k = floor(0.4 * 5) = 2: best {1, 4}, worst {3, 0}
    np.testing.assert_array_equal(guiding_vector(sparks, values, 0.4), [1.0, -1.0])
    assert gfwa.guide_count(11, 0.2) == 2  # the paper's setting (docs/evolution.md section 1.4)
    assert gfwa.guide_count(100, 0.29) == 29
    assert gfwa.guide_count(3, 0.2) == 1


def test_guiding_spark_points_downhill_in_low_dimension():
    D_, a = _guiding_deltas(2, 300)
    cos = (D_ @ -a) / np.linalg.norm(D_, axis=1)
    assert (
        cos.mean() > 0.9
    )  # measured 0.95 (docs/evolution.md §1.4: 0.96); a flipped sign gives -0.95


def test_guiding_spark_points_downhill_on_average_in_258_dimensions():
    # docs/evolution.md section 1.4: with d = 258 and 11 sparks one guiding vector is only
    # weakly aligned (mean cosine 0.16, |delta| ~ 9.4 A), but on average it points downhill.
    D_, a = _guiding_deltas(258, 300, amplitude=3e-3)
    norms = np.linalg.norm(D_, axis=1)
    cos = (D_ @ -a) / norms
    sem = cos.std(ddof=1) / np.sqrt(cos.size)
    assert 0.1 < cos.mean() < 0.25, cos.mean()  # measured 0.163
    assert cos.mean() / sem > 20  # measured about 70
    mean_delta = D_.mean(axis=0)
    assert mean_delta @ -a / np.linalg.norm(mean_delta) > 0.8  # measured 0.95
    assert 8.0 < np.mean(norms) / 3e-3 < 11.0


# --------------------------------------------------------------------------- amplitude, elitism


def test_amplitude_grows_on_strict_improvement_and_shrinks_otherwise():
    opt = GFWA(np.zeros(3), budget=100, amplitude=0.5, sparks=4, seed=1)
    opt.ask()
    opt.tell([10.0])
    assert opt.amplitude == 0.5

    # no candidate beats 10 -> x 0.9, firework kept
    opt.ask()
    opt.tell([11.0, 12.0, 13.0, 14.0])
    opt.ask()
    opt.tell([15.0])
    assert opt.amplitude == pytest.approx(0.5 * 0.9, rel=1e-15)
    np.testing.assert_array_equal(opt.x, np.zeros(3))
    assert opt.fx == 10.0 and opt.history[-1]["accepted"] == "none"

    # a tie with the firework is no strict improvement -> x 0.9 again
    opt.ask()
    opt.tell([10.0, 12.0, 13.0, 14.0])
    opt.ask()
    opt.tell([10.0])
    assert opt.amplitude == pytest.approx(0.5 * 0.9 * 0.9, rel=1e-15)
    assert opt.fx == 10.0

    # a spark improves -> x 1.2, it becomes the firework
    sparks = opt.ask()
    opt.tell([12.0, 9.0, 13.0, 14.0])
    opt.ask()
    opt.tell([9.5])
    assert opt.amplitude == pytest.approx(0.5 * 0.9 * 0.9 * 1.2, rel=1e-15)
    np.testing.assert_array_equal(opt.x, sparks[1])
    assert opt.fx == 9.0 and opt.history[-1]["accepted"] == "spark"

    # the guiding spark improves most -> it becomes the firework
    opt.ask()
    opt.tell([8.0, 12.0, 13.0, 14.0])
    guide = opt.ask()
    opt.tell([7.0])
    np.testing.assert_array_equal(opt.x, guide[0])
    assert opt.fx == 7.0 and opt.history[-1]["accepted"] == "guide"
    rec = opt.history[-1]
    assert rec["amplitude_used"] == pytest.approx(0.5 * 0.9 * 0.9 * 1.2, rel=1e-15)
    assert rec["amplitude"] == pytest.approx(rec["amplitude_used"] * 1.2, rel=1e-15)


def test_resampled_protocol_by_hand():
    """docs/evolution.md §3.2 worked through: fresh blocks, challenger and firework paired."""
    opt = GFWA(np.zeros(3), budget=2 + 3 * 5, amplitude=0.5, sparks=2, sigma=0.5, seed=1,
               protocol="resampled")  # fmt: skip
    # per block, the values of its asks in order; a confirmation asks [challenger, firework]
    script = {0: [[10.0]], 1: [[5.0, 7.0], [6.0]], 2: [[11.0, 9.0]],
              3: [[9.0, 8.0], [13.0]], 4: [[11.5, 12.0]], 5: [[30.0, 31.0], [4.0]],
              6: [[20.0, 10.0]], 7: [[8.0]]}  # fmt: skip
    seen, asked = [], {}
    while not opt.done:
        X, b = opt.ask(), opt.block
        if X.shape[0] == 2 and b % 2 == 0:  # a confirmation: the firework is the last row
            np.testing.assert_array_equal(X[-1], opt.x)
        k = asked.get(b, 0)
        asked[b] = k + 1
        seen.append((b, X.shape[0]))
        if b == 4:
            accepted = X[0]
        opt.tell(script[b][k])
    # every block measured once, 1 + 3 x (2 + 1 + 2) + 1 evaluations
    assert seen == [(0, 1), (1, 2), (1, 1), (2, 2), (3, 2), (3, 1), (4, 2), (5, 2), (5, 1),
                    (6, 2), (7, 1)]  # fmt: skip
    assert opt.evaluations == 17 and opt.generation == 3 and opt.done
    h = opt.history
    # generation 1: the spark 5 is the challenger, but on block 2 it scores 11 against the
    # firework's 9: rejected, amplitude x 0.9; the firework's estimate is (10 + 9) / 2
    assert h[1]["accepted"] == "none" and h[1]["best"] == 9.5
    assert (h[1]["challenger"], h[1]["firework"]) == (11.0, 9.0)
    # generation 2: the spark 8 scores 11.5 against 12 on block 4: accepted, x 1.2
    assert h[2]["accepted"] == "spark" and h[2]["best"] == 11.5
    # generation 3: the guide (4) is the challenger and loses 20 to 10 on block 6; the new
    # firework's estimate holds only what it was not chosen on: 10, then the final 8 on block 7
    assert h[3]["accepted"] == "none" and h[3]["best"] == opt.fx == 9.0
    np.testing.assert_array_equal(opt.x, accepted)
    assert opt.amplitude == pytest.approx(0.5 * 0.9 * 1.2 * 0.9, rel=1e-15)


def test_raced_protocol_by_hand():
    """docs/evolution.md §3.6 worked through: two challengers race the firework on two blocks,
    the lowest there is accepted if it beats the firework, and every value of the firework
    joins its estimate weighted by the blocks it was measured on."""
    kw = dict(amplitude=0.5, sparks=3, sigma=0.34, seed=1, protocol="raced", challengers=2,
              confirm_blocks=2)  # fmt: skip
    budget = gfwa.run_budget("raced", 2, 3, challengers=2, confirm_blocks=2)
    assert budget == 1 + 2 * (3 + 1 + 3 * 2) + 2 == 23
    opt = GFWA(np.zeros(3), budget=budget, **kw)
    # per (first block, blocks), the values of its asks in order; a race asks the challengers
    # in the order of their values on the sparks' block, then the firework
    script = {(0, 1): [[10.0]], (1, 1): [[5.0, 7.0, 6.0], [9.0]], (2, 2): [[8.0, 4.0, 6.0]],
              (4, 1): [[3.0, 2.0, 9.0], [1.0]], (5, 2): [[7.0, 7.5, 7.0]],
              (7, 2): [[5.0]]}  # fmt: skip
    seen, asked, raced = [], {}, {}
    while not opt.done:
        X, key = opt.ask(), (opt.block, opt.blocks)
        k = asked.get(key, 0)
        asked[key] = k + 1
        seen.append((*key, X.shape[0]))
        if opt.phase == "confirm":
            np.testing.assert_array_equal(X[-1], opt.x)  # the firework is the last row
            raced[opt.generation + 1] = X[:-1].copy()
        elif opt.phase == "sparks":
            sparks = X.copy()
        elif opt.phase == "guide" and opt.generation == 0:
            first_sparks = sparks
        opt.tell(script[key][k])
    assert seen == [(0, 1, 1), (1, 1, 3), (1, 1, 1), (2, 2, 3), (4, 1, 3), (4, 1, 1),
                    (5, 2, 3), (7, 2, 1)]  # fmt: skip
    assert opt.evaluations == 1 + 4 + 3 * 2 + 4 + 3 * 2 + 2 == 23 and opt.done
    h = opt.history
    # generation 1: the sparks scored 5, 7, 6 and the guide 9, so sparks 0 and 2 race (in that
    # order); spark 2 scores 4 on blocks 2-3, below the firework's 6: accepted, A x 1.2
    np.testing.assert_array_equal(raced[1], first_sparks[[0, 2]])
    assert h[1]["accepted"] == "spark" and h[1]["best"] == 4.0
    assert h[1]["challengers"] == [8.0, 4.0] and (h[1]["challenger"], h[1]["firework"]) == (4, 6)
    # generation 2: the guide (1) and spark 1 (2) race; neither beats the firework's 7 (the
    # tie keeps the firework): its estimate holds 7 on two blocks, then the final 5 on two,
    # and the last generation's record shows that final estimate
    assert h[2]["accepted"] == "none" and h[2]["challenger"] == h[2]["firework"] == 7.0
    np.testing.assert_array_equal(raced[2][1], sparks[1])
    assert h[2]["best"] == opt.fx == (7.0 * 2 + 5.0 * 2) / 4
    np.testing.assert_array_equal(opt.x, first_sparks[2])
    assert opt.amplitude == pytest.approx(0.5 * 1.2 * 0.9, rel=1e-15)


RACED = dict(challengers=3, confirm_blocks=4)


@pytest.mark.parametrize("protocol, kw", [("fixed", {}), ("resampled", {}), ("raced", RACED)])
def test_a_run_spends_exactly_the_budget_run_budget_names(protocol, kw):
    budget = gfwa.run_budget(protocol, 5, 11, **kw)
    opt = _drive(GFWA(np.zeros(4), budget=budget, amplitude=0.1, protocol=protocol, **kw),
                 lambda X, block=0, blocks=1: np.sum(X**2, axis=1))  # fmt: skip
    assert opt.evaluations == budget and opt.generation == 5


def test_resampled_protocol_records_no_winners_curse_where_the_fixed_one_does():
    """Under pure noise nothing is better than anything: the fixed protocol's recorded best
    still falls far below the true 0 (the best of many draws, kept), while the resampled
    firework's estimate, made of measurements it was not chosen on, stays unbiased."""

    def noise(X, block=0):
        # a value per (point, block): the fixed protocol sees one sample for the whole run
        keys = [int.from_bytes(x.tobytes()[:8], "little") ^ block for x in X]
        return np.array([np.random.default_rng(k).normal() for k in keys])

    fixed, resampled = [], []
    for seed in range(30):
        kw = dict(budget=2 + 40 * 14, amplitude=0.1, sparks=11, seed=seed)
        fixed.append(_drive(GFWA(np.zeros(5), **kw), noise).fx)
        resampled.append(_drive(GFWA(np.zeros(5), protocol="resampled", **kw), noise).fx)
    assert np.mean(fixed) < -2.0  # measured -2.8: the minimum of ~480 standard normals
    se = np.std(resampled, ddof=1) / np.sqrt(len(resampled))
    assert abs(np.mean(resampled)) < 3 * se


def test_resampled_protocol_finds_the_minimum_of_a_noisy_sphere():
    """Noise shaped as stage 2's (docs/evolution.md §3.1): a block's maps shift every
    candidate measured on it (sd 30), and each candidate has noise of its own (sd 15)."""
    shift = np.random.default_rng(1).uniform(-3, 3, 10)

    def true(X):
        return np.sum((np.atleast_2d(X) - shift) ** 2, axis=1)

    def noisy(X, block):
        keys = [int.from_bytes(x.tobytes()[:8], "little") ^ block for x in X]
        maps = np.random.default_rng(10**6 + block).normal(0, 30)
        return true(X) + maps + np.array([np.random.default_rng(k).normal(0, 15) for k in keys])

    x0 = shift + 3.0  # true value 90
    ends = [_drive(GFWA(x0, budget=2 + 150 * 14, amplitude=1.0, sparks=11, seed=s,
                        protocol="resampled"), noisy).x for s in range(4)]  # fmt: skip
    assert np.all(true(np.array(ends)) < 45.0)  # measured 8 to 33


def test_sparks_fill_the_box_around_the_firework():
    opt = GFWA(np.full(4, 5.0), budget=1000, amplitude=0.25, sparks=200, seed=3)
    opt.ask()
    opt.tell([0.0])
    off = opt.ask() - 5.0
    assert off.shape == (200, 4)
    assert np.all(np.abs(off) <= 0.25)
    assert np.all(off != 0.0)  # every coordinate moves (no dimension mask)
    assert np.all(off.min(axis=0) < -0.2) and np.all(off.max(axis=0) > 0.2)


def test_elitism_under_a_noisy_function():
    noise = np.random.default_rng(5)
    told: list[float] = []

    def f(X):
        y = np.sum(X**2, axis=1) + noise.normal(0.0, 1.0, len(X))
        told.extend(y.tolist())
        return y

    res = minimize(f, np.ones(5), budget=1201, amplitude=0.3, seed=0)
    best = [r["best"] for r in res.history]
    assert np.all(np.diff(best) <= 0)  # the firework's value never gets worse
    assert res.fun == min(told)  # and it is the best value ever told
    assert res.nfev == len(told) == 1201 == res.history[-1]["evaluations"]
    assert [r["evaluations"] for r in res.history] == list(range(1, 1202, 12))


def test_budget_and_call_shapes():
    shapes = []

    def f(X):
        shapes.append(X.shape)
        return np.sum(X**2, axis=1)

    res = minimize(f, np.ones(3), budget=30, amplitude=0.1, sparks=5, seed=0)
    # x0, then (5 sparks, 1 guide) per generation while 6 evaluations still fit in the budget
    assert shapes == [(1, 3)] + [(5, 3), (1, 3)] * 4
    assert res.nfev == 25 and res.message == "budget spent"
    assert res.history[0]["generation"] == 0 and res.history[-1]["generation"] == 4
    only_x0 = minimize(f, np.ones(3), budget=6, amplitude=0.1, sparks=5)
    assert only_x0.nfev == 1 and only_x0.fun == 3.0
    json.dumps(res.to_dict())  # JSON-able


def test_bounds_keep_every_candidate_inside():
    lo, hi = np.full(6, -1.0), np.full(6, 1.0)
    seen = []

    def f(X):
        seen.append(X)
        return np.sum((X - 2.0) ** 2, axis=1)  # optimum outside the box

    res = minimize(f, np.zeros(6), budget=600, amplitude=0.5, bounds=(lo, hi), seed=2)
    allx = np.concatenate(seen)
    assert np.all((allx >= -1.0) & (allx <= 1.0))
    assert res.fun < f(np.zeros((1, 6)))[0]


# --------------------------------------------------------------------------- convergence


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_converges_on_shifted_sphere_30d(seed):
    res = minimize(sphere, np.zeros(D), budget=9000, amplitude=10.0, seed=seed)
    assert sphere(np.zeros((1, D)))[0] > 1e4
    assert res.fun < 1e-8, res.fun  # measured 1e-12.5 .. 1e-9.2 over 20 seeds
    assert res.fun == pytest.approx(sphere(res.x[None])[0], rel=0, abs=0)


def test_sphere_threshold_fails_with_a_sign_flipped_guiding_spark(monkeypatch):
    # the public-port bug of docs/evolution.md section 1.4 (worst minus best): the assertion
    # above must catch it, so a flipped guide must miss 1e-8 (measured 1e-7.0 .. 1e-5.4 over
    # 20 seeds)
    monkeypatch.setattr(
        gfwa, "guiding_vector", lambda s, v, sigma=0.2: -guiding_vector(s, v, sigma)
    )
    for seed in (0, 1):
        assert minimize(sphere, np.zeros(D), budget=9000, amplitude=10.0, seed=seed).fun > 1e-8


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_converges_on_shifted_rosenbrock_30d(seed):
    f0 = rosenbrock(X0_NEAR[None])[0]
    res = minimize(rosenbrock, X0_NEAR, budget=30000, amplitude=1.0, seed=seed)
    assert f0 > 1e4
    assert res.fun < 35.0, res.fun  # measured 4.5 .. 22.7 over 20 seeds


def test_fixed_amplitude_would_not_converge():
    # the same sphere run with ca = cr = 1 (no dynamic amplitude, docs/evolution.md section 1.2.5)
    res = minimize(sphere, np.zeros(D), budget=3000, amplitude=10.0, ca=1.0, cr=1.0, seed=0)
    good = minimize(sphere, np.zeros(D), budget=3000, amplitude=10.0, seed=0)
    assert good.fun < 1e-3 * res.fun  # the dynamic amplitude is what makes it converge


# --------------------------------------------------------------------------- resume


def _drive(opt: GFWA, f, stop_after: int | None = None) -> GFWA:
    """Run ask/tell; with stop_after, stop after that many asks, leaving the last one untold."""
    asks = 0
    while not opt.done:
        X = opt.ask()
        asks += 1
        if stop_after is not None and asks == stop_after:
            return opt
        if opt.protocol == "raced":
            opt.tell(f(X, opt.block, opt.blocks))
        else:
            opt.tell(f(X, opt.block) if opt.protocol == "resampled" else f(X))
    return opt


def _same(a: GFWA, b: GFWA) -> None:
    assert a.x.tobytes() == b.x.tobytes()
    assert a.fx == b.fx and a.amplitude == b.amplitude and a.evaluations == b.evaluations
    assert json.dumps(a.history) == json.dumps(b.history)
    assert a.rng.bit_generator.state == b.rng.bit_generator.state


@pytest.mark.parametrize("protocol", ["fixed", "resampled", "raced"])
def test_resume_from_state_is_bit_identical(protocol):
    def f(X, block=0, blocks=1):
        wobble = 0.1 * np.sin(50 * X + block + 0.1 * blocks).sum(axis=1)  # per block and span
        return np.sum((X - 0.3) ** 2, axis=1) + wobble

    race = dict(challengers=2, confirm_blocks=3) if protocol == "raced" else {}
    kw = dict(budget=601, amplitude=0.2, sparks=11, bounds=(-0.5, 0.5), seed=7,
              protocol=protocol, **race)  # fmt: skip
    ref = _drive(GFWA(np.zeros(8), **kw), f)
    for stop_after in (1, 2, 3, 10, 37, 60):  # x0, sparks, guide asks, mid-run, untold asks
        part = _drive(GFWA(np.zeros(8), **kw), f, stop_after=stop_after)
        state = json.loads(json.dumps(part.state_dict()))  # through real JSON text
        del part
        resumed = GFWA.from_state(state)
        _same(_drive(resumed, f), ref)
    assert ref.done and ref.evaluations <= 601
    if protocol != "fixed":  # the generations confirmed their challengers
        assert all("challenger" in r for r in ref.history[1:])


def test_minimize_checkpoint_resumes_a_killed_run(tmp_path, caplog):
    calls = {"n": 0}

    def f(X):
        calls["n"] += 1
        if calls["n"] == 15:
            raise KeyboardInterrupt  # the run is killed mid-generation
        return sphere(X)

    kw = dict(budget=241, amplitude=10.0, seed=4)
    ref = minimize(sphere, np.zeros(D), **kw)
    ckpt = tmp_path / "gfwa_state.json"
    with pytest.raises(KeyboardInterrupt):
        minimize(f, np.zeros(D), checkpoint=ckpt, **kw)
    assert ckpt.exists()
    with caplog.at_level("INFO", logger="swarmcore.gfwa"):
        res = minimize(f, np.zeros(D), checkpoint=ckpt, **kw)
    said = rf"resumed from {re.escape(str(ckpt))}: \d+ generations done, \d+ of 241 evaluations"
    assert re.search(said, caplog.text)
    assert res.x.tobytes() == ref.x.tobytes() and res.fun == ref.fun
    assert json.dumps(res.history) == json.dumps(ref.history)
    with pytest.raises(ValueError, match=r"another run.*seed"):
        minimize(sphere, np.zeros(D), checkpoint=ckpt, budget=241, amplitude=10.0, seed=5)


def test_same_seed_same_run_and_different_seed_different_run():
    a = minimize(sphere, np.zeros(D), budget=121, amplitude=10.0, seed=0)
    b = minimize(sphere, np.zeros(D), budget=121, amplitude=10.0, seed=0)
    c = minimize(sphere, np.zeros(D), budget=121, amplitude=10.0, seed=1)
    assert a.x.tobytes() == b.x.tobytes()
    assert a.x.tobytes() != c.x.tobytes()


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(sparks=1), "sparks"),
        (dict(sparks=2.5), "sparks"),
        (dict(amplitude=0.0), "amplitude"),
        (dict(amplitude=-1e-3), "amplitude"),
        (dict(amplitude=float("nan")), "amplitude"),
        (dict(sigma=0.0), "sigma"),
        (dict(sigma=0.6), "sigma"),
        (dict(sigma="x"), "sigma"),
        (dict(ca=0.9), "ca"),
        (dict(cr=1.1), "cr"),
        (dict(cr=0.0), "cr"),
        (dict(budget=0), "budget"),
        (dict(budget=10.0), "budget"),
        (dict(seed=-1), "seed"),
        (dict(x0=np.zeros((2, 3))), "x0"),
        (dict(x0=[]), "x0"),
        (dict(x0=[0.0, np.inf, 0.0]), "x0"),
        (dict(bounds=(np.zeros(2), np.ones(3))), r"bounds lower .*shape \(3,\)"),
        (dict(bounds=(-1.0, np.ones(4))), r"bounds upper .*shape \(3,\)"),
        (dict(bounds=(1.0, -1.0)), "lower < upper"),
        (dict(bounds=(-np.inf, np.inf)), "finite"),
        (dict(bounds=(1.0, 2.0)), "x0 must lie inside bounds"),
        (dict(bounds=5.0), "pair"),
        (dict(protocol="racing"), r"protocol must be one of \(.fixed., .resampled., .raced.\)"),
        (dict(challengers=2), "challengers=2 needs protocol 'raced'"),
        (dict(confirm_blocks=3, protocol="resampled"), "confirm_blocks=3 needs protocol 'raced'"),
        (dict(challengers=0, protocol="raced"), "challengers must be an integer >= 1"),
        (dict(confirm_blocks=True, protocol="raced"), "confirm_blocks must be an integer"),
        (dict(challengers=13, protocol="raced"), r"challengers must be at most sparks \+ 1 = 12"),
    ],
)
def test_bad_input_names_the_parameter(kw, match):
    args = dict(x0=np.zeros(3), budget=100, amplitude=1e-3)
    args.update(kw)
    x0 = args.pop("x0")
    with pytest.raises(ValueError, match=match):
        minimize(sphere, x0, **args)
    with pytest.raises(ValueError, match=match):
        GFWA(x0, **args)


def test_bad_use_of_ask_tell():
    opt = GFWA(np.zeros(3), budget=1, amplitude=1.0)
    with pytest.raises(RuntimeError, match="ask"):
        opt.tell([1.0])
    opt.ask()
    with pytest.raises(ValueError, match="1 value"):
        opt.tell([1.0, 2.0])
    with pytest.raises(ValueError, match="NaN"):
        opt.tell([np.nan])
    opt.tell([1.0])
    assert opt.done
    with pytest.raises(RuntimeError, match="budget"):
        opt.ask()
    with pytest.raises(ValueError, match="f's return value"):
        minimize(lambda X: np.zeros(len(X) + 1), np.zeros(3), budget=50, amplitude=1.0)
    with pytest.raises(ValueError, match="state"):
        GFWA.from_state({"format": "something else"})


# --------------------------------------------------------------------------- sep-CMA helper


def test_sep_cma_runs_improves_and_is_reproducible():
    f0 = sphere(np.zeros((1, D)))[0]
    x0 = np.zeros(D)
    np.random.seed(123)  # noqa: NPY002 - the caller's global state must survive
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    res = minimize_sep_cma(sphere, x0, budget=1201, sigma0=10.0, popsize=12, seed=0)
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002
    assert res.method == "sep-cma" and res.nfev <= 1201
    assert res.fun < 1e-2 * f0, res.fun  # measured 3.98 from 2.6e4
    assert res.fun == sphere(res.x[None])[0]
    best = [r["best"] for r in res.history]
    assert best[0] == f0 and np.all(np.diff(best) <= 0)
    assert res.history[1]["evaluations"] == 13

    def f_using_global_rng(X):
        np.random.rand(3)  # noqa: NPY002 - must not change pycma's samples
        return sphere(X)

    again = minimize_sep_cma(f_using_global_rng, x0, budget=1201, sigma0=10.0, seed=0)
    assert again.x.tobytes() == res.x.tobytes()
    other = minimize_sep_cma(sphere, x0, budget=241, sigma0=10.0, seed=1)
    assert other.x.tobytes() != res.x.tobytes()
    with pytest.raises(ValueError, match="sigma0"):
        minimize_sep_cma(sphere, x0, budget=100, sigma0=0.0)
    with pytest.raises(ValueError, match="popsize"):
        minimize_sep_cma(sphere, x0, budget=100, sigma0=1.0, popsize=1)


def test_sep_cma_resampled_measures_each_generation_on_its_own_block_and_returns_the_mean():
    shift = np.random.default_rng(1).uniform(-3, 3, 10)
    blocks = []

    def noisy(X, block):
        blocks.append((block, X.shape[0]))
        keys = [int.from_bytes(x.tobytes()[:8], "little") ^ block for x in X]
        true = np.sum((X - shift) ** 2, axis=1)
        return true + np.array([np.random.default_rng(k).normal(0, 30) for k in keys])

    x0 = shift + 3.0  # true value 90
    res = minimize_sep_cma(noisy, x0, budget=2 + 100 * 14, sigma0=1.0, popsize=13, seed=0,
                           protocol="resampled")  # fmt: skip
    # x0 on block 0, generation g's 13 candidates and the mean on block g, the final mean last
    assert blocks == [(0, 1)] + [(g, 14) for g in range(1, 101)] + [(101, 1)]
    assert res.nfev == 2 + 100 * 14
    np.testing.assert_array_equal(res.x, res.history[-1]["x"])  # the final mean
    assert res.fun == noisy(res.x[None, :], 101)[0]  # its value on its own block
    assert np.sum((res.x - shift) ** 2) < 45.0  # measured 2.6 to 8.0 over four seeds
    with pytest.raises(ValueError, match="protocol"):
        minimize_sep_cma(noisy, x0, budget=100, sigma0=1.0, protocol="racing")


def test_sep_cma_raced_measures_each_generation_on_its_span_of_blocks():
    spans = []

    def f(X, block, blocks):
        spans.append((block, blocks, X.shape[0]))
        return np.sum(X**2, axis=1) + 0.01 * block

    res = minimize_sep_cma(f, np.ones(4), budget=1 + 5 * 13 * 3 + 3, sigma0=0.1, popsize=12,
                           seed=0, protocol="raced", blocks=3)  # fmt: skip
    # x0 on block 0, generation g's 12 candidates and the mean on blocks 1 + 3 (g - 1) ...,
    # the final mean on the 3 blocks after the last generation's
    assert spans == [(0, 1, 1)] + [(1 + 3 * g, 3, 13) for g in range(5)] + [(16, 3, 1)]
    assert res.nfev == 1 + 5 * 13 * 3 + 3
    with pytest.raises(ValueError, match="blocks=3 needs protocol 'raced'"):
        minimize_sep_cma(f, np.ones(4), budget=100, sigma0=0.1, protocol="resampled", blocks=3)
    with pytest.raises(ValueError, match="blocks must be an integer >= 1"):
        minimize_sep_cma(f, np.ones(4), budget=100, sigma0=0.1, protocol="raced", blocks=0)
