"""Fixtures and helpers shared by several test files."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from swarmcore.engine import Episodes, run_batch
from swarmcore.sensing import (
    F_FIT,
    F_HIST_N,
    F_NB,
    F_NBEST_F,
    F_NBEST_X,
    F_NBEST_Y,
    F_NWORST_F,
    F_NWORST_X,
    F_NWORST_Y,
    N_FEATURES,
)
from swarmcore.strategies import make
from swarmcore.world import World

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


# -- strategies: a hand-set episode of a few robots, and states logged from real ones --


KEY = np.uint64(0x1234_5678_9ABC_DEF0)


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
