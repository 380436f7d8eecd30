"""Tests of swarmcore.stats: the rank-sum test, Holm, slopes, intervals of mI, paired
differences, mI/dI and the lower bound."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from conftest import REPO
from scipy import stats as st

from swarmcore import stats
from swarmcore.errors import ParameterError
from swarmcore.world import World, start_grid

# --------------------------------------------------------------------------- ranksum


def _midranks(values: list[float]) -> list[float]:
    """Average ranks (1-based) of ``values``, ties sharing the mean of their positions."""
    order = sorted(range(len(values)), key=lambda i: values[i])
    ranks = [0.0] * len(values)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and values[order[j + 1]] == values[order[i]]:
            j += 1
        for k in range(i, j + 1):
            ranks[order[k]] = (i + j) / 2 + 1  # positions i..j hold ranks i+1..j+1
        i = j + 1
    return ranks


def _hand_ranksum(a: list[float], b: list[float]) -> tuple[float, float, float]:
    """W, z and two-sided p of the normal approximation with tie and continuity corrections."""
    n1, n2 = len(a), len(b)
    n = n1 + n2
    ranks = _midranks(a + b)
    w = sum(ranks[:n1])
    u = w - n1 * (n1 + 1) / 2
    ties: dict[float, int] = {}
    for v in a + b:
        ties[v] = ties.get(v, 0) + 1
    t = sum(c**3 - c for c in ties.values())
    var = n1 * n2 / 12 * ((n + 1) - t / (n * (n - 1)))
    d = u - n1 * n2 / 2
    z = (d - 0.5 * math.copysign(1, d)) / math.sqrt(var)
    return w, z, math.erfc(abs(z) / math.sqrt(2))


def test_ranksum_matches_hand_computed_normal_approximation_with_ties():
    a = [1.0, 2.0, 2.0, 3.0, 5.0, 5.0, 8.0]
    b = [2.0, 3.0, 4.0, 4.0, 6.0, 7.0, 9.0, 9.0]
    # By hand: ranks of a = 1, 3, 3, 5.5, 9.5, 9.5, 13 -> W = 44.5, U = 16.5, E[U] = 28;
    # ties (2 x3, 3 x2, 4 x2, 5 x2, 9 x2): sum(t^3 - t) = 24 + 4 * 6 = 48;
    # var = 56/12 * (16 - 48/210) = 73.6; z = (16.5 - 28 + 0.5) / sqrt(73.6) = -1.28219,
    # two-sided p = erfc(|z| / sqrt 2) = 0.19977.
    w, z, p = _hand_ranksum(a, b)
    assert w == 44.5
    assert z == pytest.approx(-11.0 / math.sqrt(73.6), rel=1e-12)
    r = stats.ranksum(a, b)
    assert r.ranksum == w
    assert r.statistic == 16.5
    assert r.z == pytest.approx(z, rel=1e-12)
    assert r.pvalue == pytest.approx(p, rel=1e-12)
    assert r.pvalue == pytest.approx(0.19977, abs=5e-5)
    assert (r.n_a, r.n_b) == (7, 8)
    assert not r.significant()


def test_ranksum_is_two_sided_and_symmetric():
    rng = np.random.default_rng(3)
    a = rng.integers(100, 200, size=300)
    b = rng.integers(105, 205, size=250)
    ab, ba = stats.ranksum(a, b), stats.ranksum(b, a)
    assert ab.pvalue == pytest.approx(ba.pvalue, rel=1e-12)
    assert ab.z == pytest.approx(-ba.z, rel=1e-12)
    assert ab.z < 0  # a tends to be smaller
    assert ab.pvalue == pytest.approx(math.erfc(abs(ab.z) / math.sqrt(2)), rel=1e-10)


def test_ranksum_differs_from_scipy_ranksums_on_tied_integers():
    # integer iteration counts are heavily tied; ranksums has no tie/continuity correction
    # (docs/evolution.md section 5), so it must not be what we compute
    rng = np.random.default_rng(7)
    a = rng.integers(0, 6, size=40)
    b = rng.integers(1, 7, size=40)
    ours = stats.ranksum(a, b).pvalue
    assert ours != pytest.approx(st.ranksums(a, b).pvalue, rel=1e-3)


def test_ranksum_detects_a_clear_difference_and_handles_all_ties():
    rng = np.random.default_rng(0)
    a = np.round(rng.normal(148.4, 20.0, 1000))
    b = np.round(
        rng.normal(154.6, 22.3, 1000)
    )  # the paper's PFSMS vs RNSE (docs/evolution.md section 5)
    assert stats.ranksum(a, b).significant()
    same = stats.ranksum([5, 5, 5], [5, 5])
    assert same.pvalue == 1.0 and same.z == 0.0


@pytest.mark.parametrize(
    "a, b, match",
    [
        ([], [1.0], "a must hold"),
        ([1.0], [], "b must hold"),
        ([[1.0, 2.0]], [1.0], "a must be 1-D"),
        ([1.0, float("nan")], [1.0], "a must be finite"),
    ],
)
def test_ranksum_rejects_bad_input(a, b, match):
    with pytest.raises(ValueError, match=match):
        stats.ranksum(a, b)


# --------------------------------------------------------------------------- Holm


def test_holm_hand_worked_example():
    # sorted: 0.005*4 = 0.02, 0.01*3 = 0.03, 0.03*2 = 0.06, 0.04*1 = 0.04 -> max so far 0.06
    adj = stats.holm([0.01, 0.04, 0.03, 0.005])
    np.testing.assert_allclose(adj, [0.03, 0.06, 0.06, 0.02], rtol=1e-12)
    # clipped at 1, monotone through the clip
    np.testing.assert_allclose(stats.holm([0.4, 0.6, 0.9]), [1.0, 1.0, 1.0])
    np.testing.assert_allclose(stats.holm([0.5, 0.3]), [0.6, 0.6], rtol=1e-12)
    np.testing.assert_array_equal(stats.holm([0.2]), [0.2])


def test_holm_properties():
    rng = np.random.default_rng(11)
    p = rng.uniform(0, 0.2, size=25)
    adj = stats.holm(p)
    assert np.all(adj >= p) and np.all(adj <= 1.0)
    order = np.argsort(p)
    assert np.all(np.diff(adj[order]) >= 0)  # monotone in p
    # Holm's step-down rule at alpha: reject the i-th smallest while p_(i) <= alpha / (m - i)
    alpha, m = 0.05, p.size
    step_down = np.zeros(m, dtype=bool)
    for i, j in enumerate(order):
        if p[j] > alpha / (m - i):
            break
        step_down[j] = True
    np.testing.assert_array_equal(adj <= alpha, step_down)


@pytest.mark.parametrize(
    "p, match",
    [([], "at least 1"), ([0.1, 1.5], r"\[0, 1\]"), ([-0.1], r"\[0, 1\]"), ([np.nan], "finite")],
)
def test_holm_rejects_bad_input(p, match):
    with pytest.raises(ValueError, match=match):
        stats.holm(p)


# --------------------------------------------------------------------------- slope


def test_slope_exact_on_noise_free_data():
    x = np.array([1, 5, 10, 20, 30, 40, 50], dtype=float)  # a targets sweep like Fig. 10
    fit = stats.slope(x, 120.0 + 3.1 * x)
    assert fit.slope == pytest.approx(3.1, abs=1e-12)
    assert fit.intercept == pytest.approx(120.0, abs=1e-10)
    assert fit.stderr < 1e-12
    assert fit.ci_low <= fit.slope <= fit.ci_high
    assert fit.ci_high - fit.ci_low < 1e-10
    assert fit.n == 7 and fit.level == 0.95


def test_slope_matches_linregress_and_covers_at_the_nominal_rate():
    rng = np.random.default_rng(2024)
    x = np.linspace(1.0, 50.0, 8)
    truth, hits = 0.85, 0
    for _ in range(200):
        y = 150.0 + truth * x + rng.normal(0.0, 5.0, x.size)
        fit = stats.slope(x, y)
        hits += fit.ci_low <= truth <= fit.ci_high
    ref = st.linregress(x, y)
    assert fit.slope == pytest.approx(ref.slope, rel=1e-12)
    assert fit.intercept == pytest.approx(ref.intercept, rel=1e-12)
    assert fit.stderr == pytest.approx(ref.stderr, rel=1e-10)
    half = st.t.ppf(0.975, x.size - 2) * ref.stderr
    assert fit.ci_high == pytest.approx(ref.slope + half, rel=1e-10)
    coverage = hits / 200
    assert 0.9 <= coverage <= 0.99, coverage


def test_slope_level_widens_the_interval():
    rng = np.random.default_rng(5)
    x = np.arange(10.0)
    y = 2.0 * x + rng.normal(0, 1, 10)
    narrow, wide = stats.slope(x, y, level=0.8), stats.slope(x, y, level=0.99)
    assert wide.ci_low < narrow.ci_low < narrow.ci_high < wide.ci_high


@pytest.mark.parametrize(
    "x, y, kw, match",
    [
        ([], [], {}, "x must hold at least 3"),
        ([1.0, 2.0], [1.0, 2.0], {}, "x must hold at least 3"),
        ([1.0, 2.0, 3.0], [1.0, 2.0], {}, "same length"),
        ([2.0, 2.0, 2.0], [1.0, 2.0, 3.0], {}, "distinct"),
        ([1.0, 2.0, 3.0], [1.0, np.inf, 3.0], {}, "y must be finite"),
        ([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], {"level": 1.0}, "level"),
    ],
)
def test_slope_rejects_bad_input(x, y, kw, match):
    with pytest.raises(ValueError, match=match):
        stats.slope(x, y, **kw)


def test_slope_between_hand_worked():
    # Fig. 12's slope from 1 to 10 targets: mI 100 +- 3 and 145 +- 4 (se), 40 maps each.
    # slope = 45 / 9 = 5; se = sqrt(9 + 16) / 9 = 5 / 9; Welch-Satterthwaite df =
    # 25^2 / (3^4 / 39 + 4^4 / 39) = 625 * 39 / 337 = 72.33.
    r = stats.slope_between([1, 10], [100.0, 145.0], [3.0, 4.0], [39, 39])
    assert r.slope == 5.0 and r.n == 2 and r.intercept == pytest.approx(95.0)
    assert r.stderr == pytest.approx(5.0 / 9.0, rel=1e-12)
    half = st.t.ppf(0.975, 625 * 39 / 337) * 5.0 / 9.0
    assert r.ci_low == pytest.approx(5.0 - half, rel=1e-12)
    assert r.ci_high == pytest.approx(5.0 + half, rel=1e-12)
    assert 1.99 < half / r.stderr < 2.0  # t of ~72 df, just above the normal 1.96
    exact = stats.slope_between([1, 10], [100.0, 145.0], [0.0, 0.0], [39, 39])
    assert exact.ci_low == exact.ci_high == 5.0


@pytest.mark.parametrize(
    "args, match",
    [
        (([1, 2, 3], [1, 2, 3], [1, 1, 1], [3, 3, 3]), "two settings"),
        (([4, 4], [1, 2], [1, 1], [3, 3]), "must differ"),
        (([1, 2], [1, 2], [-1, 1], [3, 3]), "stderr must be >= 0"),
        (([1, 2], [1, 2], [1, 1], [0, 3]), "df > 0"),
    ],
)
def test_slope_between_rejects_bad_input(args, match):
    with pytest.raises(ParameterError, match=match):
        stats.slope_between(*args)


# --------------------------------------------------------------------------- mean interval


def test_mean_interval_clustered_by_map_hand_worked():
    # 3 maps x 2 runs: map means 105, 125, 145; mean 125; sd of the map means 20, so
    # se = 20 / sqrt(3) = 11.547 and the interval 125 +- t_{0.975, 2} 11.547 = 125 +- 49.68.
    its = [100, 110, 120, 130, 140, 150]
    maps = [0, 0, 1, 1, 2, 2]
    r = stats.mean_interval(its, maps)
    assert r.mean == 125.0 and r.n == 6 and r.groups == 3 and r.level == 0.95
    assert r.stderr == pytest.approx(20.0 / math.sqrt(3.0), rel=1e-12)
    assert r.ci_high - 125.0 == pytest.approx(4.302653 * 20.0 / math.sqrt(3.0), rel=1e-6)
    assert r.ci_low == pytest.approx(250.0 - r.ci_high, rel=1e-12)
    # the naive interval treats the six runs as independent: far narrower (sd / sqrt 6 = 7.6)
    naive = stats.mean_interval(its)
    assert naive.groups == 6 and naive.stderr == pytest.approx(np.std(its, ddof=1) / math.sqrt(6))
    assert naive.ci_high - naive.ci_low < (r.ci_high - r.ci_low) / 2


def test_mean_interval_unequal_maps_is_the_cluster_robust_formula():
    its = np.array([100.0, 104.0, 90.0, 130.0, 120.0, 125.0, 119.0])
    maps = np.array([3, 3, 7, 7, 9, 9, 9])
    m = its.mean()
    sums = [sum(its[maps == g] - m) for g in (3, 7, 9)]
    se = math.sqrt(3 / 2 * sum(v * v for v in sums)) / 7
    r = stats.mean_interval(its, maps, level=0.9)
    assert r.stderr == pytest.approx(se, rel=1e-12)
    assert r.ci_high == pytest.approx(m + st.t.ppf(0.95, 2) * se, rel=1e-12)


@pytest.mark.parametrize(
    ("values", "kw", "match"),
    [
        ([1.0], {}, "at least 2"),
        ([1.0, 2.0], {"groups": [0, 0]}, "at least 2 distinct"),
        ([1.0, 2.0], {"groups": [0]}, "label each of the 2 values"),
        ([1.0, 2.0], {"level": 0.0}, "level"),
    ],
)
def test_mean_interval_rejects_bad_input(values, kw, match):
    with pytest.raises(ParameterError, match=match):
        stats.mean_interval(values, **kw)


# --------------------------------------------------------------------------- summarize


# --------------------------------------------------------------------------- paired difference


def test_paired_difference_hand_worked():
    # d = b - a = [1, 0, 3, 0]: mean 1, sd sqrt(2), se sqrt(2) / 2, t_{0.975, 3} = 3.182446.
    # Signed ranks of the two non-zero differences: W+ = 3 of at most 3, and each of the four
    # sign patterns has probability 1/4, so the two-sided p is 2 * 1/4.
    r = stats.paired_difference([10, 12, 14, 16], [11, 12, 17, 16])
    assert r.mean == 1.0 and r.n == 4 and r.changed == 0.5
    assert r.stderr == pytest.approx(math.sqrt(2) / 2)
    assert r.ci_low == pytest.approx(1 - 3.182446 * math.sqrt(2) / 2, abs=1e-6)
    assert r.ci_high == pytest.approx(1 + 3.182446 * math.sqrt(2) / 2, abs=1e-6)
    assert r.pvalue == pytest.approx(0.5)
    same = stats.paired_difference([3, 4, 5], [3, 4, 5])
    assert same.mean == 0.0 and same.changed == 0.0 and math.isnan(same.pvalue)


def test_paired_difference_p_is_the_tie_corrected_signed_rank_test():
    g = np.random.default_rng(1)
    a = g.integers(100, 200, size=80).astype(float)
    b = a + np.rint(g.normal(0.5, 3.0, size=80))  # ties and zeros among the differences
    d = (b - a)[b != a]
    ranks = st.rankdata(np.abs(d))
    n = d.size
    _, t = np.unique(np.abs(d), return_counts=True)
    var = n * (n + 1) * (2 * n + 1) / 24 - float((t**3 - t).sum()) / 48
    z = (ranks[d > 0].sum() - n * (n + 1) / 4) / math.sqrt(var)
    r = stats.paired_difference(a, b)
    assert r.pvalue == pytest.approx(math.erfc(abs(z) / math.sqrt(2)), rel=1e-9)
    assert r.changed == pytest.approx(n / 80)


def test_paired_difference_clustered_by_group_hand_worked():
    # d = [1, 3 | 0, 0 | 2, 2], mean 4/3; the groups' sums of deviations 4/3, -8/3, 4/3:
    # se = sqrt(3/2 * 96/9) / 6 = 2/3 (= sd of the group means [2, 0, 2] / sqrt 3), on 2
    # degrees of freedom (t = 4.302653); the signed-rank test is that of the group means.
    a = [10, 10, 20, 20, 30, 30]
    b = [11, 13, 20, 20, 32, 32]
    r = stats.paired_difference(a, b, groups=["m0", "m0", "m1", "m1", "m2", "m2"])
    assert r.mean == pytest.approx(4 / 3) and r.stderr == pytest.approx(2 / 3)
    assert r.groups == 3 and r.n == 6 and r.changed == pytest.approx(4 / 6)
    assert r.ci_high - r.mean == pytest.approx(4.302653 * 2 / 3, abs=1e-6)
    assert r.pvalue == pytest.approx(st.wilcoxon([2.0, 0.0, 2.0]).pvalue)
    alone = stats.paired_difference(a, b)  # each pair its own group: a narrower interval
    assert alone.groups == 6 and alone.stderr < r.stderr


@pytest.mark.parametrize(
    ("a", "b", "kw", "match"),
    [
        ([1.0, 2.0], [1.0, 2.0, 3.0], {}, "same length"),
        ([1.0, 2.0], [1.0, 3.0], {"groups": [0]}, "label each of the 2 pairs"),
        ([1.0, 2.0], [1.0, 3.0], {"groups": [5, 5]}, "at least 2 distinct"),
        ([1.0], [2.0], {}, "at least 2"),
        ([1.0, np.nan], [1.0, 2.0], {}, "finite"),
        ([1.0, 2.0], [1.0, 2.0], {"level": 1.0}, "level"),
    ],
)
def test_paired_difference_rejects_bad_input(a, b, kw, match):
    with pytest.raises(ParameterError, match=match):
        stats.paired_difference(a, b, **kw)


def test_summarize():
    s = stats.summarize([150, 160, 170, 180])
    assert s.mI == 165.0
    assert s.dI == pytest.approx(math.sqrt(500 / 3), rel=1e-12)  # ddof = 1
    assert s.n == 4
    assert s.sem == pytest.approx(s.dI / 2, rel=1e-12)
    one = stats.summarize(np.array([42]))
    assert one.mI == 42.0 and one.n == 1 and math.isnan(one.dI) and math.isnan(one.sem)


@pytest.mark.parametrize(
    "values, match",
    [([], "at least 1"), ([[1, 2], [3, 4]], "1-D"), ([1.0, np.nan], "finite")],
)
def test_summarize_rejects_bad_input(values, match):
    with pytest.raises(ValueError, match=match):
        stats.summarize(values)


def test_start_radius_is_the_farthest_robot_of_the_start_grid():
    for n in (1, 2, 10, 25, 50, 99, 200):
        gx, gy = start_grid(World(robots=n))
        far = float(np.hypot(gx - 500.0, gy - 500.0).max())
        assert stats.start_radius(n) == pytest.approx(far, abs=1e-9), n
    # by hand: 25 robots are 5 x 5, 20 wide, so 10 sqrt 2 from the centre to a corner;
    # 10 robots are 4 columns x 3 rows, half-spans 7.5 and 5
    assert stats.start_radius(25) == pytest.approx(10.0 * math.sqrt(2.0))
    assert stats.start_radius(10, 2.0) == pytest.approx(math.hypot(3.0, 2.0))


def test_travel_time_bound_hand_worked_and_monte_carlo():
    # One robot (no start grid), one target, perceived only on contact: the bound is the mean
    # distance from the centre of the square to a uniform point, a (sqrt 2 + ln(1 + sqrt 2)) / 6
    # = 382.598 for a = 1000, over the speed 5, plus the one iteration of collecting.
    mean_distance = 1000.0 * (math.sqrt(2.0) + math.log(1.0 + math.sqrt(2.0))) / 6.0
    hand = mean_distance / 5.0 + 1.0
    assert stats.travel_time_bound(1, 1, 1, target_radius=0.0) == pytest.approx(hand, rel=1e-9)
    # a lone robot adds one unit of work an iteration: 10 units take 10 iterations, not 1
    assert stats.travel_time_bound(1, 1, 10, target_radius=0.0) == pytest.approx(hand + 9.0)
    g = np.random.default_rng(11)
    for robots, m in ((50, 1), (25, 10), (200, 50)):
        reach = stats.start_radius(robots) + 20.0
        t = g.uniform(0.0, 1000.0, size=(200_000, m, 2))
        d = np.sqrt(((t - 500.0) ** 2).sum(axis=2)).max(axis=1)
        mc = np.maximum(d - reach, 0.0).mean() / 5.0 + 1.0
        assert stats.travel_time_bound(robots, m, 10) == pytest.approx(mc, rel=3e-3), (robots, m)
    # more targets never lower it; more robots lower it only through the start grid's size
    assert stats.travel_time_bound(50, 20, 10) >= stats.travel_time_bound(50, 10, 10)
    assert stats.travel_time_bound(200, 10, 10) <= stats.travel_time_bound(25, 10, 10)
    with pytest.raises(ParameterError, match="targets must be"):
        stats.travel_time_bound(50, 0, 10)


def test_travel_time_bound_defaults_are_the_worlds():
    w = World()
    assert stats.travel_time_bound(50, 10, 10) == stats.travel_time_bound(
        50, 10, 10, grid_spacing=w.grid_spacing, size=w.size, speed=w.speed,
        target_radius=w.target_radius,
    )  # fmt: skip


def test_travel_time_bound_stays_below_every_published_mI():
    """The bound must hold for the paper's own numbers too (Tables 4-6, every strategy). The
    old coverage term, a^2 / (2 r_s v N) with the sensing radius 20, drew 182.8 at 25 robots:
    above what a swarm that hears of targets from 200 away needs to find them."""
    defaults = {"robots": 50, "targets": 10, "collect": 10}
    key = {"table4": "robots", "table5": "targets", "table6": "collect"}
    for table, world_key in key.items():
        paper = pd.read_csv(REPO / "config/paper_values" / f"{table}.csv")
        for value, d in paper.groupby("value"):
            w = {**defaults, world_key: int(value)}
            bound = stats.travel_time_bound(w["robots"], w["targets"], w["collect"])
            assert bound < d["mI"].min() - 15.0, (table, value, bound, d["mI"].min())
    assert stats.travel_time_bound(25, 10, 10) == pytest.approx(110.35, abs=0.01)
