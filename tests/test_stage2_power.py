"""benchmarks/stage2_heldout.py's acceptance power: a cluster bootstrap of one fresh set."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

_path = Path(__file__).resolve().parents[1] / "benchmarks" / "stage2_heldout.py"
_spec = importlib.util.spec_from_file_location("stage2_heldout", _path)
heldout = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(heldout)


def episodes(maps: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    hardness = rng.normal(160.0, 12.0, size=(maps, 1))  # maps differ, runs within a map less
    return np.rint(hardness + rng.gamma(4.0, 7.0, size=(maps, heldout.RUNS)))


def test_the_same_network_never_passes() -> None:
    rns = episodes(80, 0)
    power = heldout.acceptance_power(rns, rns.copy(), resamples=50, threshold=0.02, alpha=0.01)
    assert power == {"below": 0.0, "significant": 0.0, "both": 0.0}


def test_a_large_gain_always_passes_and_a_loss_never_counts() -> None:
    rns = episodes(80, 1)
    better = heldout.acceptance_power(rns, rns - 20.0, resamples=50, threshold=0.02, alpha=0.01)
    assert better == {"below": 1.0, "significant": 1.0, "both": 1.0}
    worse = heldout.acceptance_power(rns, rns + 20.0, resamples=50, threshold=0.02, alpha=0.01)
    assert worse["significant"] == 1.0 and worse["below"] == 0.0 and worse["both"] == 0.0


def test_an_edge_gain_passes_part_of_the_time_and_repeats_by_seed() -> None:
    rns = episodes(200, 2)
    net = rns - 3.5 + np.random.default_rng(3).normal(0.0, 20.0, size=rns.shape)
    a = heldout.acceptance_power(rns, net, resamples=200, threshold=0.02, alpha=0.01, seed=7)
    b = heldout.acceptance_power(rns, net, resamples=200, threshold=0.02, alpha=0.01, seed=7)
    assert a == b
    assert 0.05 < a["both"] < 0.95
    assert a["both"] <= min(a["below"], a["significant"])
