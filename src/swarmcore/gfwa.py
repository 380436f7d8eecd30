"""The Guided Fireworks Algorithm (GFWA) of the paper's second stage, with an ask/tell interface.

The paper (§4.3.2-4.3.3) fine-tunes the 258 last-layer parameters of the RNS network with GFWA
(Li, Zheng & Tan, IEEE TEVC 2017): 1 firework, 11 sparks, initial explosion amplitude 3e-3,
fitness = mean iterations over 40 maps x 25 runs. The paper does not restate the algorithm; the
operators below follow ``docs/evolution.md`` §1.2-1.4 (paraphrased from the GFWA paper and the
same lab's dynFWA / BBFWA / LoTFWA code):

1. explosion: ``sparks`` points, every coordinate offset by U[-A, A] around the firework;
2. coordinates that leave the bounds (if any) are re-drawn uniformly inside them;
3. guiding spark: ``G = X + mean(best k sparks) - mean(worst k sparks)``, ``k = floor(sigma *
   sparks)`` (at least 1). Best minus worst: two public ports have the sign reversed, so their
   guiding spark points uphill (docs/evolution.md §1.4); the tests check the direction;
4. elitist selection: the new firework is the best of {firework, sparks, guiding spark};
5. amplitude ``A *= ca`` if the firework strictly improved, ``A *= cr`` otherwise.

The guiding spark needs the ranks of this generation's sparks, so a generation asks twice: the
sparks (one batch of ``sparks`` candidates), then the guiding spark (one candidate). Each ask is
meant to be evaluated in one call. The very first ask is ``x0`` itself. The budget counts
function evaluations, x0's included; a generation (``sparks + 1`` evaluations) starts only if it
fits in what is left, so a budget is an upper bound. Under the "resampled" protocol (beyond the
paper, docs/evolution.md §3.2) each generation also measures its best candidate beside the
firework on fresh episodes before accepting it, and the run ends by measuring the firework
once more; under "raced" (§3.6) its few best candidates race the firework on several fresh
blocks at once.

:func:`minimize_sep_cma` runs pycma's separable CMA-ES behind the same ``f``/budget interface, for
the comparison of docs/evolution.md §4.
"""

from __future__ import annotations

import contextlib
import json
import logging
import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ParameterError
from .io import atomic_write

_log = logging.getLogger(__name__)

__all__ = [
    "GFWA",
    "MinimizeResult",
    "generation_cost",
    "guiding_vector",
    "minimize",
    "minimize_sep_cma",
    "run_budget",
]

Objective = Callable[[np.ndarray], Any]
"""Maps a (k, d) float64 array of candidates to k values to minimise."""

STATE_FORMAT = "swarmcore.gfwa/1"
_PHASES = ("init", "sparks", "guide", "confirm", "final", "done")
#: How a candidate's value is measured (docs/evolution.md §3): "fixed", the paper's reading,
#: every value on the same episodes; "resampled", each generation's sparks on fresh common
#: episodes, and the best of them accepted only if it beats the firework on further fresh
#: episodes that both run; "raced", as "resampled", but the ``challengers`` best of the
#: sparks all race the firework, on ``confirm_blocks`` fresh blocks (§3.6).
PROTOCOLS = ("fixed", "resampled", "raced")


@dataclass(frozen=True)
class MinimizeResult:
    """Outcome of :func:`minimize` / :func:`minimize_sep_cma`.

    ``history`` has one record per generation, generation 0 being the evaluation of x0; each
    record holds at least ``generation``, ``evaluations`` (cumulative), ``best`` (best value so
    far) and ``amplitude`` (GFWA: the explosion amplitude after the generation's update;
    sep-CMA: the global step size sigma).
    """

    x: np.ndarray
    fun: float
    nfev: int
    history: list[dict[str, Any]]
    method: str
    message: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (the point as a list of floats)."""
        return {
            "method": self.method,
            "x": self.x.tolist(),
            "fun": self.fun,
            "nfev": self.nfev,
            "message": self.message,
            "history": self.history,
            "extra": self.extra,
        }


# --------------------------------------------------------------------------- validation


def _as_point(x0: Any) -> np.ndarray:
    x = np.array(x0, dtype=np.float64)
    if x.ndim != 1 or x.size == 0:
        raise ParameterError(f"x0 must be a non-empty 1-D array, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ParameterError("x0 must be finite")
    return x


def _check_budget(budget: Any) -> int:
    if isinstance(budget, bool) or not isinstance(budget, int | np.integer) or budget < 1:
        raise ParameterError(f"budget must be an integer >= 1 (evaluations), got {budget!r}")
    return int(budget)


def _check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def _check_race_count(name: str, value: Any, protocol: str) -> int:
    """A count of the raced protocol (challengers, blocks): an integer >= 1, and 1 under the
    other protocols, which race one candidate on one block."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ParameterError(f"{name} must be an integer >= 1, got {value!r}")
    if protocol != "raced" and value != 1:
        raise ParameterError(f"{name}={value!r} needs protocol 'raced' (the others use 1)")
    return int(value)


def _check_positive(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise ParameterError(f"{name} must be finite and > 0, got {value!r}")
    return v


def _as_bounds(bounds: Any, d: int) -> tuple[np.ndarray, np.ndarray] | None:
    """``(lower, upper)``, each a scalar or a length-d sequence; None means unbounded."""
    if bounds is None:
        return None
    try:
        lower, upper = bounds
    except (TypeError, ValueError):
        raise ParameterError("bounds must be a pair (lower, upper) or None") from None
    out = []
    for name, b in (("lower", lower), ("upper", upper)):
        arr = np.array(b, dtype=np.float64)
        if arr.ndim == 0:
            arr = np.full(d, float(arr))
        if arr.shape != (d,):
            raise ParameterError(
                f"bounds {name} must be a scalar or have shape ({d},) like x0, got {arr.shape}"
            )
        if np.any(np.isnan(arr)):
            raise ParameterError(f"bounds {name} must not contain NaN")
        out.append(arr)
    lo, hi = out
    if not np.all(lo < hi):
        raise ParameterError("bounds must have lower < upper in every coordinate")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        # The out-of-bounds mapping re-draws uniformly inside the box, which needs a finite box.
        raise ParameterError("bounds must be finite (use bounds=None for an unbounded search)")
    return lo, hi


def _as_values(values: Any, k: int, what: str = "values") -> np.ndarray:
    y = np.asarray(values, dtype=np.float64)
    if y.size != k or y.ndim > 2:
        raise ParameterError(f"{what} must hold {k} value(s), one per candidate, got {y.shape}")
    y = y.reshape(k)
    if np.any(np.isnan(y)):
        raise ParameterError(f"{what} must not contain NaN")
    return y


# --------------------------------------------------------------------------- the operators


def generation_cost(
    protocol: str, sparks: int, challengers: int = 1, confirm_blocks: int = 1
) -> int:
    """The evaluations a GFWA generation spends, a candidate measured on a block being one:
    ``sparks + 1`` under "fixed" (sparks and guide), ``sparks + 3`` under "resampled" (and the
    challenger beside the firework), ``sparks + 1 + (challengers + 1) x confirm_blocks`` under
    "raced" (docs/evolution.md §3.2, §3.6)."""
    if protocol == "fixed":
        return sparks + 1
    return sparks + 1 + (challengers + 1) * confirm_blocks


def run_budget(
    protocol: str, generations: int, sparks: int, challengers: int = 1, confirm_blocks: int = 1
) -> int:
    """The budget of ``generations`` generations, x0's evaluation included and, under
    "resampled" and "raced", the final firework's re-measurement on ``confirm_blocks`` blocks."""
    per = generation_cost(protocol, sparks, challengers, confirm_blocks)
    return 1 + generations * per + (0 if protocol == "fixed" else confirm_blocks)


def guide_count(sparks: int, sigma: float) -> int:
    """``k = floor(sigma * sparks)``, at least 1 (docs/evolution.md §1.2.3; 2 for the paper's 11
    sparks).

    The small epsilon keeps e.g. 0.29 * 100 = 28.999999999999996 from flooring to 28.
    """
    return max(1, math.floor(sigma * sparks + 1e-9))


def guiding_vector(sparks: np.ndarray, values: np.ndarray, sigma: float = 0.2) -> np.ndarray:
    """GFWA's guiding vector: mean of the best k sparks minus mean of the worst k (minimisation).

    ``sparks`` is (lambda, d), ``values`` their lambda fitness values (lower is better). Ties in
    the values keep the sparks' order (stable sort), so the result is deterministic.
    """
    sparks = np.asarray(sparks, dtype=np.float64)
    lam = sparks.shape[0]
    k = guide_count(lam, sigma)
    order = np.argsort(values, kind="stable")  # ascending: best first, since we minimise
    return sparks[order[:k]].mean(axis=0) - sparks[order[-k:]].mean(axis=0)


# --------------------------------------------------------------------------- ask/tell


class GFWA:
    """Guided Fireworks Algorithm with one firework, as an ask/tell optimiser (minimisation).

    Use ``while not opt.done: opt.tell(f(opt.ask()))``. :meth:`ask` returns a (k, d) array:
    x0 (k = 1) first, then per generation the sparks (k = ``sparks``) and the guiding spark
    (k = 1). Under ``protocol="resampled"`` (docs/evolution.md §3.2) each generation then asks
    the challenger (the best of its sparks and guide) beside the firework (k = 2), on
    episodes of their own, and the run ends by asking the firework once more (k = 1);
    :attr:`block` names the episodes each ask is for. ``protocol="raced"`` (§3.6) asks the
    ``challengers`` best beside the firework, on :attr:`blocks` = ``confirm_blocks`` blocks.
    Asking again before telling returns the same candidates. :meth:`state_dict` /
    :meth:`from_state` (and :meth:`save` / :meth:`load`) capture everything, the random
    generator included, so a resumed run ends bit-identical to an uninterrupted one.
    """

    def __init__(
        self,
        x0: Any,
        *,
        budget: int,
        amplitude: float,
        sparks: int = 11,
        sigma: float = 0.2,
        ca: float = 1.2,
        cr: float = 0.9,
        bounds: Any = None,
        seed: int = 0,
        protocol: str = "fixed",
        challengers: int = 1,
        confirm_blocks: int = 1,
    ) -> None:
        x = _as_point(x0)
        if protocol not in PROTOCOLS:
            raise ParameterError(f"protocol must be one of {PROTOCOLS}, got {protocol!r}")
        self.protocol = protocol
        self.budget = _check_budget(budget)
        self.amplitude0 = _check_positive("amplitude", amplitude)
        if isinstance(sparks, bool) or not isinstance(sparks, int | np.integer) or sparks < 2:
            # two sparks at least, or the best and worst sets of the guiding vector coincide
            raise ParameterError(f"sparks must be an integer >= 2, got {sparks!r}")
        self.sparks = int(sparks)
        self.challengers = _check_race_count("challengers", challengers, protocol)
        self.confirm_blocks = _check_race_count("confirm_blocks", confirm_blocks, protocol)
        if self.challengers > self.sparks + 1:
            raise ParameterError(
                f"challengers must be at most sparks + 1 = {sparks + 1}, got {challengers!r}"
            )
        try:
            self.sigma = float(sigma)
        except (TypeError, ValueError):
            raise ParameterError(f"sigma must be a number in (0, 0.5], got {sigma!r}") from None
        if not (0.0 < self.sigma <= 0.5):
            # sigma <= 0.5 keeps the best and worst k sparks disjoint
            raise ParameterError(f"sigma must be in (0, 0.5], got {sigma!r}")
        self.ca = _check_positive("ca", ca)
        self.cr = _check_positive("cr", cr)
        if self.ca < 1.0:
            raise ParameterError(f"ca (amplitude factor on success) must be >= 1, got {ca!r}")
        if self.cr > 1.0:
            raise ParameterError(f"cr (amplitude factor on failure) must be <= 1, got {cr!r}")
        self.bounds = _as_bounds(bounds, x.size)
        if self.bounds is not None and not np.all((self.bounds[0] <= x) & (x <= self.bounds[1])):
            raise ParameterError("x0 must lie inside bounds")
        self.seed = _check_seed(seed)
        self.x0 = x.copy()

        self.rng = np.random.default_rng(np.random.SeedSequence(self.seed))
        self.x = x.copy()
        self.fx: float | None = None
        self.amplitude = self.amplitude0
        self.evaluations = 0
        self.generation = 0
        self.phase = "init"
        self.pending: np.ndarray | None = None
        self.spark_points: np.ndarray | None = None
        self.spark_values: np.ndarray | None = None
        self.history: list[dict[str, Any]] = []
        # "resampled" only: the firework's re-measurements since it was accepted (their sum
        # and count), and the challenger awaiting its confirmation.
        self.incumbent_sum = 0.0
        self.incumbent_n = 0
        self.challenger: np.ndarray | None = None  # (challengers, d)
        self.challenger_from: list[str] = []
        self.pending_record: dict[str, Any] = {}

    # ----------------------------------------------------------------------- properties

    @property
    def dim(self) -> int:
        return int(self.x.size)

    @property
    def block(self) -> int:
        """The first block of episodes the pending ask is to be measured on (always 0 under
        "fixed"); :attr:`blocks` says how many consecutive blocks from it.

        Under "resampled" and "raced" a generation takes 1 + B blocks, B = ``confirm_blocks``
        (1 under "resampled"): x0 is measured on block 0, generation g's sparks and guiding
        spark on block 1 + (g - 1)(1 + B), its challengers and the firework on the B blocks
        after it, and the final firework once more on the B blocks after the last generation's
        (under "resampled": 2g - 1, 2g, and the block after): blocks never repeat, so no point
        is measured twice on the same episodes.
        """
        if self.protocol == "fixed" or self.phase == "init":
            return 0
        first = 1 + self.generation * (1 + self.confirm_blocks)
        return first + 1 if self.phase == "confirm" else first

    @property
    def blocks(self) -> int:
        """How many consecutive blocks from :attr:`block` the pending ask is measured on."""
        return self.confirm_blocks if self.phase in ("confirm", "final") else 1

    @property
    def per_generation(self) -> int:
        """The evaluations one generation spends at most (:func:`generation_cost`)."""
        return generation_cost(self.protocol, self.sparks, self.challengers, self.confirm_blocks)

    @property
    def done(self) -> bool:
        """True once the budget cannot pay for another generation."""
        return self.phase == "done"

    def config(self) -> dict[str, Any]:
        """The constructor's arguments, JSON-able (used to check a checkpoint's origin)."""
        return {
            "x0": self.x0.tolist(),
            "budget": self.budget,
            "amplitude": self.amplitude0,
            "sparks": self.sparks,
            "sigma": self.sigma,
            "ca": self.ca,
            "cr": self.cr,
            "bounds": None if self.bounds is None else [b.tolist() for b in self.bounds],
            "seed": self.seed,
            "protocol": self.protocol,
            "challengers": self.challengers,
            "confirm_blocks": self.confirm_blocks,
        }

    # ----------------------------------------------------------------------- ask / tell

    def ask(self) -> np.ndarray:
        """The next candidates to evaluate, a (k, d) array (a copy)."""
        if self.phase == "done":
            raise RuntimeError("GFWA.ask: the evaluation budget is spent (check .done)")
        if self.pending is None:
            if self.phase == "init":
                self.pending = self.x[None, :].copy()
            elif self.phase == "sparks":
                self.pending = self._explode()
            elif self.phase == "confirm":
                self.pending = np.vstack([self.challenger, self.x[None, :]])
            elif self.phase == "final":
                self.pending = self.x[None, :].copy()
            else:  # "guide"
                delta = guiding_vector(self.spark_points, self.spark_values, self.sigma)
                self.pending = self._map_into_bounds((self.x + delta)[None, :])
        return self.pending.copy()

    def tell(self, values: Any) -> None:
        """Report the values of the candidates of the last :meth:`ask`, in the same order."""
        if self.pending is None:
            raise RuntimeError("GFWA.tell: call ask() first")
        y = _as_values(values, self.pending.shape[0])
        cands = self.pending
        self.pending = None
        self.evaluations += y.size * self.blocks
        if self.phase == "init":
            self.fx = float(y[0])
            if self.protocol != "fixed":
                self.incumbent_sum, self.incumbent_n = self.fx, 1
            self._record(accepted="init", improved=False, used=self.amplitude, extra={})
            self._next_generation()
        elif self.phase == "sparks":
            self.spark_points, self.spark_values = cands, y
            self.phase = "guide"
        elif self.phase == "confirm":
            self._confirm(y)
        elif self.phase == "final":
            # docs/evolution.md §3.2: the value the run reports is a mean of measurements the
            # firework was never chosen on, even when the last generation accepted it (each
            # weighted by its blocks)
            self.incumbent_sum += float(y[0]) * self.blocks
            self.incumbent_n += self.blocks
            self.fx = self.incumbent_sum / self.incumbent_n
            self.history[-1]["best"] = self.fx
            self.phase = "done"
        else:
            self._select(cands[0], float(y[0]))

    def _explode(self) -> np.ndarray:
        # docs/evolution.md §1.2.1: all coordinates offset, uniform in [-A, A] (the GFWA-lineage
        # code; the older dimension mask of EFWA/dynFWA is not used).
        offsets = self.rng.uniform(-self.amplitude, self.amplitude, size=(self.sparks, self.dim))
        return self._map_into_bounds(self.x + offsets)

    def _map_into_bounds(self, pts: np.ndarray) -> np.ndarray:
        # docs/evolution.md §1.2.2: an out-of-bounds coordinate is re-drawn uniformly inside the
        # bounds.
        if self.bounds is None:
            return pts
        lo = np.broadcast_to(self.bounds[0], pts.shape)
        hi = np.broadcast_to(self.bounds[1], pts.shape)
        out = (pts < lo) | (pts > hi)
        n = int(out.sum())
        if n:
            pts = pts.copy()
            pts[out] = lo[out] + (hi[out] - lo[out]) * self.rng.random(n)
        return pts

    def _select(self, guide: np.ndarray, f_guide: float) -> None:
        # docs/evolution.md §1.2.4-5: elitist choice among {firework, sparks, guide}; the
        # amplitude grows on a strict improvement, shrinks otherwise. The candidates are
        # ranked by a stable sort, so on a tie a spark (told first) wins over the guide and an
        # earlier spark over a later; a candidate merely equal to the firework does not
        # replace it.
        points = np.vstack([self.spark_points, guide[None, :]])
        values = np.append(self.spark_values, f_guide)
        order = np.argsort(values, kind="stable")
        who = ["spark"] * self.sparks + ["guide"]
        self.pending_record = {
            "best_spark": float(self.spark_values.min()),
            "guide": f_guide,
            "guide_norm": float(np.linalg.norm(guide - self.x)),  # |delta| unless bounds moved G
        }
        self.spark_points = self.spark_values = None
        if self.protocol == "fixed":
            i = int(order[0])
            self._settle(points[i], float(values[i]), who[i], improved=bool(values[i] < self.fx))
        else:
            # docs/evolution.md §3.2: the best of 12 is biased low by its own selection, so it
            # is only a challenger until episodes it was not chosen on confirm it; "raced"
            # (§3.6) sends the best few, since on one block the truly best is often not first.
            keep = order[: self.challengers]
            self.challenger = points[keep].copy()
            self.challenger_from = [who[int(i)] for i in keep]
            self.phase = "confirm"

    def _confirm(self, y: np.ndarray) -> None:
        # docs/evolution.md §3.2: the challengers and the firework on the same fresh episodes,
        # so that the maps' difficulty, the larger part of the noise, cancels; the firework's
        # value joins its estimate, which a new firework starts afresh (its confirmation value
        # was chosen on). Of several challengers the lowest there races the firework (§3.6).
        f_firework = float(y[-1])
        i = int(np.argmin(y[:-1]))
        f_challenger = float(y[i])
        self.pending_record.update(challenger=f_challenger, firework=f_firework)
        if self.challengers > 1:
            self.pending_record.update(challengers=[float(v) for v in y[:-1]])
        self.incumbent_sum += f_firework * self.blocks
        self.incumbent_n += self.blocks
        cand, who, self.challenger = self.challenger[i], self.challenger_from[i], None
        if f_challenger < f_firework:
            self.incumbent_sum, self.incumbent_n = 0.0, 0
            self._settle(cand, f_challenger, who, improved=True)
        else:
            self._settle(None, None, "none", improved=False)

    def _settle(
        self, cand: np.ndarray | None, f_cand: float | None, who: str, *, improved: bool
    ) -> None:
        used = self.amplitude
        if improved:
            self.x, self.fx = cand.copy(), f_cand
            self.amplitude = used * self.ca
        else:
            who = "none"
            self.amplitude = used * self.cr
            if self.protocol != "fixed":
                self.fx = self.incumbent_sum / self.incumbent_n
        self.generation += 1
        self._record(accepted=who, improved=improved, used=used, extra=self.pending_record)
        self._next_generation()

    def _next_generation(self) -> None:
        if self.protocol == "fixed":
            fits = self.evaluations + self.per_generation <= self.budget
            self.phase = "sparks" if fits else "done"
        else:  # the firework's final re-measurement is kept in reserve
            fits = self.evaluations + self.per_generation + self.confirm_blocks <= self.budget
            self.phase = "sparks" if fits else "final"

    def _record(self, *, accepted: str, improved: bool, used: float, extra: dict) -> None:
        rec = {
            "generation": self.generation,
            "evaluations": self.evaluations,
            "best": self.fx,
            "amplitude": self.amplitude,
            "amplitude_used": used,
            "improved": bool(improved),
            "accepted": accepted,
            "best_spark": None,
            "guide": None,
            "guide_norm": None,
        }
        rec.update(extra)
        self.history.append(rec)

    # ----------------------------------------------------------------------- results

    def result(self) -> MinimizeResult:
        """The best point so far (the firework), its value and the history."""
        if self.fx is None:
            raise RuntimeError("GFWA.result: x0 has not been evaluated yet")
        return MinimizeResult(
            x=self.x.copy(),
            fun=float(self.fx),
            nfev=self.evaluations,
            history=[dict(r) for r in self.history],
            method="gfwa",
            message="budget spent" if self.done else "running",
            extra={"amplitude": self.amplitude, "generations": self.generation},
        )

    # ----------------------------------------------------------------------- state

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume, as plain JSON-able Python objects.

        Floats survive ``json.dumps``/``json.loads`` exactly (shortest round-trip repr); the
        PCG64 state is a dict of Python ints.
        """

        def arr(a: np.ndarray | None) -> list | None:
            return None if a is None else a.tolist()

        return {
            "format": STATE_FORMAT,
            "config": self.config(),
            "x": self.x.tolist(),
            "fx": self.fx,
            "amplitude": self.amplitude,
            "evaluations": self.evaluations,
            "generation": self.generation,
            "phase": self.phase,
            "pending": arr(self.pending),
            "spark_points": arr(self.spark_points),
            "spark_values": arr(self.spark_values),
            "rng": self.rng.bit_generator.state,
            "history": [dict(r) for r in self.history],
            "incumbent_sum": self.incumbent_sum,
            "incumbent_n": self.incumbent_n,
            "challenger": arr(self.challenger),
            "challenger_from": list(self.challenger_from),
            "pending_record": dict(self.pending_record),
        }

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> GFWA:
        """Rebuild an optimiser from :meth:`state_dict` (or its JSON round trip)."""
        if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
            raise ParameterError(f"state must be a dict from GFWA.state_dict() ({STATE_FORMAT})")
        if state.get("phase") not in _PHASES:
            raise ParameterError(f"state phase must be one of {_PHASES}, got {state['phase']!r}")
        cfg = state["config"]
        opt = cls(cfg["x0"], **{k: v for k, v in cfg.items() if k != "x0"})

        def arr(a: list | None) -> np.ndarray | None:
            return None if a is None else np.array(a, dtype=np.float64)

        opt.x = np.array(state["x"], dtype=np.float64)
        opt.fx = None if state["fx"] is None else float(state["fx"])
        opt.amplitude = float(state["amplitude"])
        opt.evaluations = int(state["evaluations"])
        opt.generation = int(state["generation"])
        opt.phase = state["phase"]
        opt.pending = arr(state["pending"])
        opt.spark_points = arr(state["spark_points"])
        opt.spark_values = arr(state["spark_values"])
        opt.rng.bit_generator.state = state["rng"]
        opt.history = [dict(r) for r in state["history"]]
        opt.incumbent_sum = float(state.get("incumbent_sum", 0.0))
        opt.incumbent_n = int(state.get("incumbent_n", 0))
        opt.challenger = arr(state.get("challenger"))
        if opt.challenger is not None:
            opt.challenger = np.atleast_2d(opt.challenger)
        opt.challenger_from = list(state.get("challenger_from", []))
        opt.pending_record = dict(state.get("pending_record", {}))
        return opt

    def save(self, path: str | os.PathLike) -> Path:
        """Write :meth:`state_dict` as JSON, atomically (temporary file, then rename)."""
        text = json.dumps(self.state_dict())
        return atomic_write(path, lambda p: p.write_text(text))

    @classmethod
    def load(cls, path: str | os.PathLike) -> GFWA:
        """Read a state written by :meth:`save`."""
        return cls.from_state(json.loads(Path(path).read_text()))


# --------------------------------------------------------------------------- drivers


def _evaluate(
    f: Objective, X: np.ndarray, block: int | None = None, blocks: int | None = None
) -> np.ndarray:
    """``f(X)``; ``f(X, block)`` under the resampled protocol, ``f(X, block, blocks)`` under
    the raced one; checked to hold k values."""
    if block is None:
        y = f(X.copy())
    else:
        y = f(X.copy(), block) if blocks is None else f(X.copy(), block, blocks)
    return _as_values(y, X.shape[0], what="f's return value")


def minimize(
    f: Objective,
    x0: Any,
    *,
    budget: int,
    amplitude: float,
    sparks: int = 11,
    sigma: float = 0.2,
    ca: float = 1.2,
    cr: float = 0.9,
    bounds: Any = None,
    seed: int = 0,
    checkpoint: str | os.PathLike | None = None,
    protocol: str = "fixed",
    challengers: int = 1,
    confirm_blocks: int = 1,
) -> MinimizeResult:
    """Minimise ``f`` with GFWA from ``x0`` within ``budget`` function evaluations.

    ``f`` maps a (k, d) array of candidates to k values; it is called once for x0, then twice
    per generation (the ``sparks`` sparks, then the guiding spark). The paper's setting is
    ``sparks=11, amplitude=3e-3`` (§4.3.3). ``bounds`` is None (the paper's weight space has
    none) or ``(lower, upper)``, scalars or length-d arrays. With ``checkpoint`` set, the state
    is saved there after every call of ``f``, and an existing checkpoint of the same run (same
    arguments) is resumed; the result is then bit-identical to an uninterrupted run.
    Under ``protocol="resampled"`` ``f`` is called as ``f(X, block)`` (:attr:`GFWA.block`),
    under ``"raced"`` as ``f(X, block, blocks)`` (:attr:`GFWA.blocks`).
    """
    opt = GFWA(
        x0,
        budget=budget,
        amplitude=amplitude,
        sparks=sparks,
        sigma=sigma,
        ca=ca,
        cr=cr,
        bounds=bounds,
        seed=seed,
        protocol=protocol,
        challengers=challengers,
        confirm_blocks=confirm_blocks,
    )
    if checkpoint is not None and Path(checkpoint).exists():
        resumed = GFWA.load(checkpoint)
        # compare through JSON so that e.g. int and float spellings of the same value agree
        want, got = json.loads(json.dumps(opt.config())), resumed.config()
        diff = sorted(k for k in want if want[k] != got.get(k))
        if diff:
            raise ParameterError(
                f"checkpoint {os.fspath(checkpoint)} belongs to another run: differs in {diff}"
            )
        opt = resumed
        _log.info(
            "resumed from %s: %d generations done, %d of %d evaluations",
            os.fspath(checkpoint), opt.generation, opt.evaluations, opt.budget,
        )  # fmt: skip
    while not opt.done:
        X = opt.ask()
        block = None if protocol == "fixed" else opt.block
        opt.tell(_evaluate(f, X, block, opt.blocks if protocol == "raced" else None))
        if checkpoint is not None:
            opt.save(checkpoint)
    return opt.result()


@contextlib.contextmanager
def _global_numpy_rng(holder: dict[str, Any]) -> Iterator[None]:
    """Run a block on the legacy global numpy RNG state kept in ``holder['state']``.

    pycma samples from ``np.random`` (seeded by its 'seed' option). Swapping its state in and out
    keeps it reproducible even if ``f`` or other code uses ``np.random`` in between, and leaves
    the caller's global state untouched.
    """
    # the legacy global RNG is exactly what pycma uses, hence the noqa
    caller = np.random.get_state()  # noqa: NPY002
    if holder.get("state") is not None:
        np.random.set_state(holder["state"])  # noqa: NPY002
    try:
        yield
    finally:
        holder["state"] = np.random.get_state()  # noqa: NPY002
        np.random.set_state(caller)  # noqa: NPY002


def minimize_sep_cma(
    f: Objective,
    x0: Any,
    *,
    budget: int,
    sigma0: float,
    popsize: int = 12,
    seed: int = 0,
    protocol: str = "fixed",
    blocks: int = 1,
) -> MinimizeResult:
    """Minimise ``f`` with pycma's separable CMA-ES (``CMA_diagonal=True``), same interface.

    docs/evolution.md §4: ``popsize=12`` mirrors GFWA's 12 evaluations per generation and
    ``sigma0=3e-3`` its amplitude. x0 is evaluated first (1 evaluation, as in GFWA), then one
    call of ``f`` per generation while a whole generation fits in the budget; each ``history``
    row holds the incumbent after its generation as ``x``. pycma's stops on flat or
    stagnating values are switched off, so that it spends the same budget as GFWA (a noisy,
    integer-valued fitness is often flat at small scales).

    ``protocol="fixed"``: ``f(X)``, the result is the best point ever evaluated.
    ``protocol="resampled"`` (docs/evolution.md §3.3): ``f(X, block)``, generation g's
    population and the distribution's mean measured together on block g, and the result is
    the final mean (the centre that averages the noise out, not a lucky point), measured once
    more on a block of its own; ``history`` then records the mean's values.
    ``protocol="raced"`` (§3.6): as "resampled", each measurement on ``blocks`` consecutive
    blocks, ``f(X, block, blocks)``: generation g's on blocks 1 + (g - 1) blocks on, the final
    mean's on the ``blocks`` after the last generation's.
    """
    import cma  # imported here: only this helper needs it

    x = _as_point(x0)
    budget = _check_budget(budget)
    sigma0 = _check_positive("sigma0", sigma0)
    if isinstance(popsize, bool) or not isinstance(popsize, int | np.integer) or popsize < 2:
        raise ParameterError(f"popsize must be an integer >= 2, got {popsize!r}")
    seed = _check_seed(seed)
    if protocol not in PROTOCOLS:
        raise ParameterError(f"protocol must be one of {PROTOCOLS}, got {protocol!r}")
    blocks = _check_race_count("blocks", blocks, protocol)
    resampled = protocol != "fixed"
    # pycma treats seed 0 as "seed from the clock"; derive a fixed non-zero seed instead.
    cma_seed = int(np.random.SeedSequence(seed).generate_state(1)[0]) % (2**31 - 2) + 1

    def measure(X: np.ndarray, generation: int) -> np.ndarray:
        first = 0 if generation == 0 else 1 + (generation - 1) * blocks
        if protocol == "raced":  # x0 on block 0 alone, as GFWA's
            return _evaluate(f, X, first, blocks if generation > 0 else 1)
        return _evaluate(f, X, first if resampled else None)

    best_x, best_f = x.copy(), float(measure(x[None, :], 0)[0])
    evals = 1
    history: list[dict[str, Any]] = [
        {
            "generation": 0,
            "evaluations": 1,
            "best": best_f,
            "amplitude": sigma0,
            "generation_best": best_f,
            "x": x.tolist(),
        }
    ]
    holder: dict[str, Any] = {}
    opts = {
        "popsize": int(popsize),
        "CMA_diagonal": True,
        "seed": cma_seed,
        "maxfevals": budget - 1,
        "tolfun": 0.0,
        "tolfunhist": 0.0,
        "tolflatfitness": budget,
        "tolstagnation": budget,
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
    }
    with _global_numpy_rng(holder):
        es = cma.CMAEvolutionStrategy(x.tolist(), sigma0, opts)
    generation, message = 0, "budget spent"
    # "resampled" spends one evaluation more per generation (the mean) and one at the end;
    # "raced" measures each on ``blocks`` blocks, a candidate on a block being one evaluation
    per_generation, reserve = ((popsize + 1) * blocks, blocks) if resampled else (popsize, 0)
    while evals + per_generation + reserve <= budget:
        stop = es.stop()
        if stop:
            message = "pycma stopped: " + ", ".join(sorted(map(str, stop)))
            break
        with _global_numpy_rng(holder):
            cands = es.ask()
        X = np.array(cands, dtype=np.float64)
        centre = np.array(es.mean, dtype=np.float64)
        generation += 1
        y = measure(np.vstack([X, centre[None, :]]) if resampled else X, generation)
        evals += y.size * (blocks if resampled else 1)
        pop_y = y[:popsize]
        with _global_numpy_rng(holder):
            es.tell(cands, pop_y.tolist())
        i = int(np.argmin(pop_y))
        if resampled:
            # the record is the mean's own value, lagging one generation: the mean that made
            # this generation, measured on its episodes
            best_x, best_f = centre, float(y[-1])
        elif pop_y[i] < best_f:
            best_x, best_f = X[i].copy(), float(pop_y[i])
        history.append(
            {
                "generation": generation,
                "evaluations": evals,
                "best": best_f,
                "amplitude": float(es.sigma),
                "generation_best": float(pop_y[i]),
                # the incumbent after this generation: the new mean, or the best point so far
                "x": (np.asarray(es.mean, dtype=np.float64) if resampled else best_x).tolist(),
            }
        )
    if resampled:
        best_x = np.array(es.mean, dtype=np.float64)
        best_f = float(measure(best_x[None, :], generation + 1)[0])
        evals += blocks
        history[-1].update(evaluations=evals, best=best_f)
    return MinimizeResult(
        x=best_x,
        fun=best_f,
        nfev=evals,
        history=history,
        method="sep-cma",
        message=message,
        extra={"sigma": float(es.sigma), "generations": generation, "cma_seed": cma_seed},
    )
