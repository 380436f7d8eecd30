"""The paper's statistics: rank-sum tests, Holm adjustment, slopes with confidence intervals.

- :func:`ranksum`: the paper's "two-side Wilcoxon rank sum tests (with confidence level 95%)"
  (§4.3.3, §5) on the 1000-run samples. The authors most likely used MATLAB's ``ranksum``;
  ``docs/evolution.md`` §5 shows that ``scipy.stats.mannwhitneyu(..., method="asymptotic",
  use_continuity=True)`` reproduces it (normal approximation, tie-corrected variance, 0.5
  continuity correction), whereas ``scipy.stats.ranksums`` has neither correction.
- :func:`holm`: Holm-Bonferroni adjusted p-values. The paper corrects for nothing; docs/design.md §5
  reports Holm-adjusted values beside the paper's uncorrected pairwise tests (docs/evolution.md §5).
- :func:`slope`: the least-squares slopes of Figs. 12 and 15 (extra iterations per added target
  / per added collection time), with a t-based confidence interval the paper does not give;
  :func:`slope_between`, the paper's own slope through the first and last setting, with an
  interval from those two cells' standard errors.
- :func:`mean_interval`: beyond the paper, the 95% interval of a cell's mI, clustered by map
  (the paper's protocol is maps x runs per map, and the runs of a map share its targets).
- :func:`paired_difference`: beyond the paper, the change in iterations between two runs of the
  same episodes (the same map and run streams, e.g. with and without obstacles): mean paired
  difference with a t interval, clustered by map, and the Wilcoxon signed-rank test.
- :func:`summarize`: mI and dI of the paper's tables (mean and standard deviation of the
  iterations over the runs of one cell).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats as _st

from .errors import ParameterError

__all__ = [
    "MeanInterval",
    "PairedDifference",
    "RankSum",
    "Slope",
    "Summary",
    "holm",
    "mean_interval",
    "paired_difference",
    "ranksum",
    "slope",
    "slope_between",
    "start_radius",
    "summarize",
    "travel_time_bound",
]


def _sample(values: Any, name: str, *, min_size: int = 1) -> np.ndarray:
    """A 1-D float64 copy of ``values``, checked for emptiness, shape and NaN/inf."""
    a = np.asarray(values, dtype=np.float64)
    if a.ndim != 1:
        raise ParameterError(f"{name} must be 1-D, got shape {a.shape}")
    if a.size < min_size:
        raise ParameterError(f"{name} must hold at least {min_size} value(s), got {a.size}")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{name} must be finite (no NaN or inf)")
    return a


# --------------------------------------------------------------------------- rank-sum test


@dataclass(frozen=True)
class RankSum:
    """Two-sided Wilcoxon rank-sum test of ``a`` against ``b``.

    ``statistic`` is scipy's U of ``a``; ``ranksum`` (W = U + n_a(n_a+1)/2) and ``z`` are the
    rank sum of ``a`` and its continuity-corrected z score (negative when ``a`` tends to be
    smaller). They equal MATLAB's ``stats.ranksum`` and ``stats.zval`` when n_a <= n_b (MATLAB
    reports them for the smaller sample; the paper's samples have equal sizes). The p-value
    does not depend on the order.
    """

    statistic: float
    pvalue: float
    ranksum: float
    z: float
    n_a: int
    n_b: int

    def significant(self, alpha: float = 0.05) -> bool:
        """Whether the two-sided test rejects at level ``alpha`` (the paper's 95%)."""
        return bool(self.pvalue < alpha)


def ranksum(a: Any, b: Any) -> RankSum:
    """Two-sided Wilcoxon rank-sum (Mann-Whitney U) test, matching MATLAB's ``ranksum``.

    Always the normal approximation with tie correction and continuity correction: MATLAB uses
    it for all but small samples, and the paper's samples have 1000 runs each. (For small
    samples without ties MATLAB would use the exact distribution instead; this function does
    not.) If every value in both samples is equal the p-value is 1.
    """
    x = _sample(a, "a")
    y = _sample(b, "b")
    n1, n2 = x.size, y.size
    res = _st.mannwhitneyu(x, y, alternative="two-sided", method="asymptotic", use_continuity=True)
    u = float(res.statistic)
    # MATLAB's z: centre, continuity-correct towards 0, divide by the tie-corrected sd.
    ranks = _st.rankdata(np.concatenate([x, y]))
    _, counts = np.unique(ranks, return_counts=True)
    n = n1 + n2
    tie = float(np.sum(counts.astype(np.float64) ** 3 - counts))
    var = n1 * n2 / 12.0 * ((n + 1) - tie / (n * (n - 1)))
    centred = u - n1 * n2 / 2.0
    if var > 0:
        z = (centred - 0.5 * np.sign(centred)) / math.sqrt(var)
        p = float(res.pvalue)
    else:  # all values tied: no evidence of a difference
        z, p = 0.0, 1.0
    return RankSum(
        statistic=u,
        pvalue=p,
        ranksum=u + n1 * (n1 + 1) / 2.0,
        z=float(z),
        n_a=n1,
        n_b=n2,
    )


# --------------------------------------------------------------------------- Holm


def holm(pvalues: Any) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values, in the input order.

    With the m p-values sorted ascending, p_(i) becomes max over j <= i of (m - j + 1) p_(j),
    clipped at 1 (Holm 1979); rejecting where the adjusted value is < alpha is Holm's step-down
    procedure at family-wise level alpha.
    """
    p = _sample(pvalues, "pvalues")
    if np.any((p < 0) | (p > 1)):
        raise ParameterError("pvalues must lie in [0, 1]")
    m = p.size
    order = np.argsort(p, kind="stable")
    scaled = (m - np.arange(m)) * p[order]
    adjusted = np.minimum(np.maximum.accumulate(scaled), 1.0)
    out = np.empty(m)
    out[order] = adjusted
    return out


# --------------------------------------------------------------------------- slope


@dataclass(frozen=True)
class Slope:
    """Least-squares line ``y = intercept + slope * x`` and the slope's confidence interval."""

    slope: float
    intercept: float
    ci_low: float
    ci_high: float
    stderr: float
    n: int
    level: float


def slope(x: Any, y: Any, *, level: float = 0.95) -> Slope:
    """Ordinary least-squares slope of ``y`` on ``x`` with a ``level`` confidence interval.

    The interval is slope +- t_{(1+level)/2, n-2} * stderr, stderr = sqrt(s^2 / Sxx) with the
    residual variance s^2 on n - 2 degrees of freedom (classical normal-error model). Needs at
    least 3 points and at least two distinct x.
    """
    xs = _sample(x, "x", min_size=3)
    ys = _sample(y, "y")
    if ys.size != xs.size:
        raise ParameterError(f"x and y must have the same length, got {xs.size} and {ys.size}")
    if not (0.0 < level < 1.0):
        raise ParameterError(f"level must be in (0, 1), got {level!r}")
    n = xs.size
    xm, ym = xs.mean(), ys.mean()
    dx = xs - xm
    sxx = float(dx @ dx)
    if sxx == 0.0:
        raise ParameterError("x must contain at least two distinct values")
    b = float(dx @ (ys - ym)) / sxx
    a = float(ym - b * xm)
    resid = ys - (a + b * xs)
    s2 = float(resid @ resid) / (n - 2)
    se = math.sqrt(s2 / sxx)
    half = float(_st.t.ppf(0.5 + level / 2.0, n - 2)) * se
    return Slope(
        slope=b, intercept=a, ci_low=b - half, ci_high=b + half, stderr=se, n=n, level=level
    )


def slope_between(x: Any, mean: Any, stderr: Any, df: Any, *, level: float = 0.95) -> Slope:
    """The slope of Figs. 12 and 15 as the paper computes it, (m_1 - m_0) / (x_1 - x_0) between
    two settings, with a ``level`` interval from the standard errors of the two means.

    ``x``, ``mean``, ``stderr`` and ``df`` (each mean's degrees of freedom, G - 1 for G maps,
    :func:`mean_interval`) hold the two settings. The two cells are taken as independent:
    stderr = sqrt(se_0^2 + se_1^2) / (x_1 - x_0), on Welch-Satterthwaite's degrees of freedom.
    Cells of one sweep reuse the same map indices, so their means are, if anything, positively
    correlated; independence then overstates the variance of the difference, and the interval
    errs on the wide side. ``intercept`` is the line's at x = 0 and ``n`` is 2.
    """
    xs, ms = _sample(x, "x"), _sample(mean, "mean")
    ses, dfs = _sample(stderr, "stderr"), _sample(df, "df")
    if not (xs.size == ms.size == ses.size == dfs.size == 2):
        raise ParameterError("x, mean, stderr and df must each hold the two settings' values")
    if xs[1] == xs[0]:
        raise ParameterError("the two settings must differ")
    if np.any(ses < 0) or np.any(dfs <= 0):
        raise ParameterError("stderr must be >= 0 and df > 0")
    if not (0.0 < level < 1.0):
        raise ParameterError(f"level must be in (0, 1), got {level!r}")
    run = float(xs[1] - xs[0])
    b = float(ms[1] - ms[0]) / run
    var = ses**2
    se = math.sqrt(float(var.sum())) / abs(run)
    half = 0.0
    if se > 0:
        welch = float(var.sum()) ** 2 / float(np.sum(var**2 / dfs))
        half = float(_st.t.ppf(0.5 + level / 2.0, welch)) * se
    return Slope(
        slope=b,
        intercept=float(ms[0] - b * xs[0]),
        ci_low=b - half,
        ci_high=b + half,
        stderr=se,
        n=2,
        level=level,
    )


# --------------------------------------------------------------------------- clustered mean


def _clusters(values: np.ndarray, groups: Any, noun: str = "values") -> tuple[np.ndarray, int]:
    """Each value's cluster index (0..G-1) and G; without ``groups`` every value is its own."""
    n = values.size
    g = np.arange(n) if groups is None else np.asarray(groups)
    if g.shape != (n,):
        raise ParameterError(f"groups must label each of the {n} {noun}, got shape {g.shape}")
    labels, index = np.unique(g, return_inverse=True)
    if labels.size < 2:
        raise ParameterError("groups must hold at least 2 distinct labels")
    return index, int(labels.size)


def _clustered_se(values: np.ndarray, index: np.ndarray, k: int) -> float:
    """The cluster-robust standard error of the mean of ``values`` over ``k`` clusters:
    sqrt(G / (G - 1) * sum_g (sum_{i in g} (v_i - mean))^2) / n. With equal cluster sizes it
    is sd(cluster means) / sqrt(G); with one value a cluster, sd(v) / sqrt(n)."""
    sums = np.bincount(index, weights=values - values.mean(), minlength=k)
    return math.sqrt(k / (k - 1) * float(sums @ sums)) / values.size


@dataclass(frozen=True)
class MeanInterval:
    """A mean with its cluster-robust standard error and ``level`` t interval on G - 1 df."""

    mean: float
    stderr: float
    ci_low: float
    ci_high: float
    n: int
    groups: int
    level: float


def mean_interval(values: Any, groups: Any = None, *, level: float = 0.95) -> MeanInterval:
    """The mean of ``values`` (a cell's iterations: its mI) with its ``level`` interval.

    ``groups`` labels each value's cluster, the map of an episode. The paper's protocol is G
    maps x R runs: the runs of one map share its targets, so they are not independent draws,
    and sd(iterations) / sqrt(n) would understate the error whenever maps differ in
    difficulty. The standard error is therefore the cluster-robust one of :func:`_clustered_se`
    and the interval mean +- t_{(1+level)/2, G-1} * stderr (as :func:`paired_difference`).
    Censored episodes count with the cap as their value, so with censoring this is an interval
    for the capped mean (itself below the uncapped one). Needs at least 2 clusters.
    """
    v = _sample(values, "values", min_size=2)
    if not (0.0 < level < 1.0):
        raise ParameterError(f"level must be in (0, 1), got {level!r}")
    index, k = _clusters(v, groups)
    mean = float(v.mean())
    se = _clustered_se(v, index, k)
    half = float(_st.t.ppf(0.5 + level / 2.0, k - 1)) * se
    return MeanInterval(
        mean=mean, stderr=se, ci_low=mean - half, ci_high=mean + half, n=v.size, groups=k,
        level=level,
    )  # fmt: skip


# --------------------------------------------------------------------------- paired difference


@dataclass(frozen=True)
class PairedDifference:
    """Mean of ``b - a`` over paired episodes, its ``level`` t interval and a signed-rank test.

    ``changed`` is the share of pairs whose values differ. ``pvalue`` is the two-sided Wilcoxon
    signed-rank test of the groups' mean differences (of the pairs themselves without
    groups), the zeros dropped (scipy's ``zero_method="wilcox"``); NaN when every one is zero,
    as there is then nothing to rank. ``groups`` is the number of groups.
    """

    mean: float
    stderr: float
    ci_low: float
    ci_high: float
    changed: float
    pvalue: float
    n: int
    groups: int
    level: float


def paired_difference(
    a: Any, b: Any, *, groups: Any = None, level: float = 0.95
) -> PairedDifference:
    """The change from ``a`` to ``b``, two samples of the same episodes in the same order.

    ``groups`` labels each pair's cluster: pairs of one cluster may share more than chance
    (the 25 runs of one map share its targets and obstacles, so an obstacle that matters on a
    map matters to all of its runs). The standard error is then the cluster-robust one,
    sqrt(G / (G - 1) * sum_g (sum_{i in g} (d_i - mean))^2) / n over the G clusters, and the
    interval is mean +- t_{(1+level)/2, G-1} * stderr. Without groups each pair is its own
    cluster, and this is sd(d) / sqrt(n) on n - 1 degrees of freedom. Pairing removes the
    map-to-map and run-to-run spread both samples share, so a change far smaller than either
    sample's standard deviation is resolved. Needs at least 2 clusters.
    """
    xa = _sample(a, "a", min_size=2)
    xb = _sample(b, "b", min_size=2)
    if xa.size != xb.size:
        raise ParameterError(f"a and b must have the same length, got {xa.size} and {xb.size}")
    if not (0.0 < level < 1.0):
        raise ParameterError(f"level must be in (0, 1), got {level!r}")
    d = xb - xa
    n = d.size
    index, k = _clusters(d, groups, "pairs")
    mean = float(d.mean())
    se = _clustered_se(d, index, k)
    half = float(_st.t.ppf(0.5 + level / 2.0, k - 1)) * se
    means = np.bincount(index, weights=d, minlength=k) / np.bincount(index, minlength=k)
    p = math.nan
    if np.count_nonzero(means):
        p = float(_st.wilcoxon(means, zero_method="wilcox", alternative="two-sided").pvalue)
    return PairedDifference(
        mean=mean,
        stderr=se,
        ci_low=mean - half,
        ci_high=mean + half,
        changed=int(np.count_nonzero(d)) / n,
        pvalue=p,
        n=n,
        groups=k,
        level=level,
    )


# --------------------------------------------------------------------------- mI, dI


@dataclass(frozen=True)
class Summary:
    """mI and dI of the paper's tables, with the sample size and the standard error of mI."""

    mI: float
    dI: float
    n: int
    sem: float


def summarize(iterations: Any) -> Summary:
    """Mean (mI), sample standard deviation (dI, ddof=1), count and standard error of the mean.

    Censored episodes (the iteration cap) are whatever the caller passes; they are neither
    dropped nor flagged here. With a single value dI and sem are NaN.
    """
    a = _sample(iterations, "iterations")
    n = a.size
    m = float(a.mean())
    if n < 2:
        return Summary(mI=m, dI=math.nan, n=n, sem=math.nan)
    sd = float(a.std(ddof=1))
    return Summary(mI=m, dI=sd, n=n, sem=sd / math.sqrt(n))


# --------------------------------------------------------------------------- lower bound


def _area_within(r: float, h: float) -> float:
    """Area of the disc of radius r around the centre of a square of half-side h, inside it."""
    if r <= h:
        return math.pi * r * r
    if r >= math.sqrt(2.0) * h:
        return 4.0 * h * h
    return math.pi * r * r - 4.0 * r * r * math.acos(h / r) + 4.0 * h * math.sqrt(r * r - h * h)


def start_radius(robots: int, grid_spacing: float = 5.0) -> float:
    """How far the farthest robot of the start grid is from the map's centre: the grid has
    ceil(sqrt N) columns and ceil(N / columns) rows ``grid_spacing`` apart, centred on the map
    (:func:`swarmcore.world.start_grid`), and both corners of its first row are occupied."""
    n = int(robots)
    if n < 1:
        raise ParameterError(f"robots must be an integer >= 1, got {robots!r}")
    if not grid_spacing >= 0:
        raise ParameterError(f"grid_spacing must be >= 0, got {grid_spacing!r}")
    cols = math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    return 0.5 * float(grid_spacing) * math.hypot(cols - 1, rows - 1)


def travel_time_bound(
    robots: int,
    targets: int,
    collect: int,
    *,
    grid_spacing: float = 5.0,
    size: float = 1000.0,
    speed: float = 5.0,
    target_radius: float = 20.0,
) -> float:
    """A lower bound on the expected iterations of any strategy (docs/world.md §2.6).

    The paper's own bound (from PFSMS's article) is not published. Ours is what no strategy
    can beat in this world: the farthest of ``targets`` uniform targets must be reached and
    then collected. A robot starts at most rho = :func:`start_radius` from the centre, moves
    at most ``speed`` an iteration and works on a target from within ``target_radius``; at
    most ``robots`` units of work go into a target an iteration. So every episode lasts at
    least (max_j d_j - rho - r_t)^+ / v + ceil(collect / robots) iterations, d_j the distance
    of target j from the centre, and the expectation over maps is
    ``(1/v) int_{rho + r_t}^{sqrt(2) h} (1 - F(r)^M) dr + ceil(collect / robots)`` with F the
    share of the map within r of the centre. No term for finding the targets: the fitness
    field tells a robot of a target from the field's radius (200) away, and a term derived
    with that radius never exceeds this one at the paper's populations (docs/world.md §2.6).
    The defaults are :class:`swarmcore.world.World`'s.
    """
    from scipy.integrate import quad

    for name, v in (("robots", robots), ("targets", targets), ("collect", collect)):
        if int(v) < 1:
            raise ParameterError(f"{name} must be an integer >= 1, got {v!r}")
    h = size / 2.0
    m = int(targets)

    def tail(r: float) -> float:
        return 1.0 - (_area_within(r, h) / (size * size)) ** m

    top = math.sqrt(2.0) * h
    reach = start_radius(robots, grid_spacing) + target_radius
    travel = 0.0
    if reach < top:
        points = [h] if reach < h else None
        travel = quad(tail, reach, top, points=points, limit=200)[0] / speed
    return travel + math.ceil(int(collect) / int(robots))
