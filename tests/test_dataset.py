"""The stage-1 data set (paper §4.2.1): sampling, balancing, split by map, normalisation."""

from __future__ import annotations

import time

import numpy as np
import pytest

from swarmcore import rng
from swarmcore.data import (
    SPLITS,
    Samples,
    is_search_sample,
    load_dataset,
    normalisation,
    save_dataset,
)
from swarmcore.dataset import build_dataset, sample_plan
from swarmcore.engine import Episodes, run_batch
from swarmcore.errors import DatasetError, ParameterError
from swarmcore.sensing import N_FEATURES
from swarmcore.strategies import make
from swarmcore.world import RUN_LABEL, World

SEED = 3
N = 20_000


@pytest.fixture(scope="module")
def ds():
    return build_dataset(N, seed=SEED, workers=2)


def _all(ds) -> Samples:
    return Samples.concat([ds.split(s) for s in SPLITS])


def test_sample_plan_is_uniform_over_iterations_and_robots():
    maps = np.arange(400)
    rows, its, robs, prio = sample_plan(
        5, maps, np.zeros_like(maps), robots=50, per_episode=100, max_iteration=199
    )
    assert its.min() >= 1 and its.max() <= 199
    assert robs.min() >= 0 and robs.max() <= 49
    assert np.all(np.diff(its) >= 0)  # sorted by iteration for the recorder
    # distinct (iteration, robot) pairs within each episode
    cell = rows * 100_000 + its * 100 + robs
    assert len(np.unique(cell)) == len(cell)
    # uniform: 40k draws, means and a coarse histogram within sampling error
    assert abs(its.mean() - 100.0) < 1.5 and abs(robs.mean() - 24.5) < 0.5
    counts = np.bincount((its - 1) // 20, minlength=10)[:9]  # nine full bins of 20 iterations
    expected = len(its) * 20 / 199
    assert np.all(np.abs(counts - expected) < 5 * np.sqrt(expected))
    assert np.all((prio >= 0) & (prio < 1))
    # an episode's draws depend on (seed, map, run) only, not on the batch it is in
    r2, i2, b2, _ = sample_plan(5, maps[7:8], np.zeros(1, int), robots=50, per_episode=100,
                                max_iteration=199)  # fmt: skip
    mine = np.sort(its[rows == 7] * 100 + robs[rows == 7])
    assert np.array_equal(mine, np.sort(i2 * 100 + b2))


def test_samples_stay_within_iterations_and_robots(ds):
    s = _all(ds)
    assert len(s) == N
    assert s.iteration.min() >= 1 and s.iteration.max() <= 199
    assert s.robot.min() >= 0 and s.robot.max() <= 49
    assert s.features.dtype == np.float32 and s.features.shape == (N, N_FEATURES)
    assert s.heading.dtype == np.float32 and s.state.dtype == np.int8
    assert np.all(s.heading > -np.pi) and np.all(s.heading <= np.pi)
    assert set(np.unique(s.state)) <= {-1, 0, 1}


def test_split_by_map_has_no_shared_map_and_3_1_1_proportions(ds):
    maps = [set(ds.split(s).map.tolist()) for s in SPLITS]
    assert not (maps[0] & maps[1]) and not (maps[0] & maps[2]) and not (maps[1] & maps[2])
    n_maps = ds.info["maps"]
    n_train, n_val = round(n_maps * 0.6), round(n_maps * 0.8) - round(n_maps * 0.6)
    assert ds.info["maps_per_split"] == [n_train, n_val, n_maps - n_train - n_val]
    sizes = np.array([len(ds.split(s)) for s in SPLITS]) / N
    assert np.allclose(sizes, [0.6, 0.2, 0.2], atol=0.03)


def test_balancing_reaches_the_requested_share(ds):
    s = _all(ds)
    assert is_search_sample(s.features).sum() == N // 2
    assert ds.info["balanced_share"] == pytest.approx(0.5)
    assert 0.05 < ds.info["raw_share"] < 0.3  # our PFSMS: ~0.14 (the paper: about 1/5)
    for share in ds.info["search_share_per_split"]:
        assert abs(share - 0.5) < 0.05
    # no sample appears twice when subsampling
    key = s.map.astype(np.int64) * 100_000 + s.iteration.astype(np.int64) * 100 + s.robot
    assert len(np.unique(key)) == N


def test_oversampling_keeps_every_search_sample_and_is_worker_independent():
    one = build_dataset(3000, seed=11, share=0.3, balance="oversample", workers=1)
    two = build_dataset(3000, seed=11, share=0.3, balance="oversample", workers=2)
    for split in SPLITS:
        a, b = one.split(split), two.split(split)
        assert np.array_equal(a.features, b.features) and np.array_equal(a.map, b.map)
    s = _all(one)
    search = is_search_sample(s.features)
    assert search.sum() == 900
    key = s.map.astype(np.int64) * 100_000 + s.iteration.astype(np.int64) * 100 + s.robot
    unique = len(np.unique(key[search]))
    assert unique == one.info["unique_search_samples"] == one.info["raw_search_samples"] < 900
    assert len(np.unique(key[~search])) == 2100  # the others are never repeated


def test_data_file_bytes_depend_on_the_data_only(tmp_path, monkeypatch):
    """Built with 1 or 2 workers and written at another time of day: the same file."""
    one = build_dataset(600, seed=5, workers=1)
    two = build_dataset(600, seed=5, workers=2)
    assert one.info["workers"] != two.info["workers"]
    a = save_dataset(one, tmp_path / "one.npz")
    later = time.localtime(time.time() + 86400 + 3600)
    monkeypatch.setattr(time, "localtime", lambda *_: later)
    b = save_dataset(two, tmp_path / "two.npz")
    assert a.read_bytes() == b.read_bytes()
    back = load_dataset(b)
    assert "seconds" not in back.info and back.info["raw_share"] == two.info["raw_share"]


def test_normalisation_uses_the_training_split_only(ds):
    mean, std = normalisation(ds.train.features)
    assert np.array_equal(ds.mean, mean) and np.array_equal(ds.std, std)
    x = ds.train.features.astype(np.float64)
    assert np.allclose(ds.mean, x.mean(axis=0), rtol=1e-5, atol=1e-5)
    assert np.allclose(ds.std, x.std(axis=0), rtol=1e-5, atol=1e-5)
    every = np.concatenate([ds.split(s).features for s in SPLITS]).astype(np.float64)
    assert not np.allclose(ds.mean, every.mean(axis=0), rtol=1e-6, atol=1e-7)


def _engine_decisions(world: World, seed: int, maps: np.ndarray, keep) -> dict[tuple, tuple]:
    """(map, iteration, robot) -> (features, heading, next state) of PFSMS's live robots, run 0
    on each of ``maps``, for the keys ``keep`` accepts."""
    keys = np.array([rng.episode_keys(seed, RUN_LABEL, int(m), count=1)[0] for m in maps])
    eps = Episodes(maps=maps, runs=np.zeros(len(maps), int), keys=keys)
    got: dict[tuple, tuple] = {}

    def recorder(step):
        for live, b in enumerate(step.episode):
            if not step.active[live]:
                continue
            for robot in range(step.feat.shape[1]):
                k = (int(maps[b]), step.it, robot)
                if keep(k):
                    got[k] = (step.feat[live, robot].astype(np.float32),
                              step.heading[live, robot], step.next_state[live, robot])  # fmt: skip

    run_batch(make("pfsms"), world, eps, seed, recorder=recorder)
    return got


def test_saved_features_equal_the_engines(ds):
    """Re-run some recorded episodes and compare with the engine's features and PFSMS's action."""
    s = ds.validation
    pick = np.unique(s.map)[:6]
    rows = np.flatnonzero(np.isin(s.map, pick))
    want = {(int(s.map[r]), int(s.iteration[r]), int(s.robot[r])): r for r in rows}
    got = _engine_decisions(World(max_iters=199), SEED, pick, want.__contains__)
    assert set(got) == set(want) and len(want) > 20
    for k, r in want.items():
        feat, heading, state = got[k]
        assert np.array_equal(s.features[r], feat.astype(np.float32))
        assert s.heading[r] == pytest.approx(heading, abs=1e-6)
        assert s.state[r] == state


def test_save_and_load_round_trip_and_bad_files(ds, tmp_path):
    path = save_dataset(ds, tmp_path / "data.npz")
    back = load_dataset(path)
    for split in SPLITS:
        a, b = ds.split(split), back.split(split)
        for col in ("features", "heading", "state", "map", "run", "iteration", "robot"):
            assert np.array_equal(getattr(a, col), getattr(b, col))
            assert getattr(a, col).dtype == getattr(b, col).dtype
    assert np.array_equal(back.mean, ds.mean) and back.info["raw_share"] == ds.info["raw_share"]
    assert not list(tmp_path.glob(".*tmp*"))  # the atomic write left nothing behind
    with pytest.raises(DatasetError, match="no such file"):
        load_dataset(tmp_path / "missing.npz")
    bad = tmp_path / "truncated.npz"
    bad.write_bytes(path.read_bytes()[:5000])
    with pytest.raises(DatasetError, match="truncated.npz"):
        load_dataset(bad)


def test_first_decisions_add_every_robots_first_step_to_the_training_split_only():
    base = build_dataset(3000, seed=5, workers=1)
    more = build_dataset(3000, seed=5, workers=1, first_samples=50, first_robots=(4, 9, 16))
    for split in ("validation", "test"):
        a, b = base.split(split), more.split(split)
        assert np.array_equal(a.features, b.features) and np.array_equal(a.map, b.map)
    assert np.array_equal(base.mean, more.mean) and np.array_equal(base.std, more.std)
    n = len(base.train)
    assert np.array_equal(more.train.features[:n], base.train.features)
    extra = more.train.take(np.arange(n, len(more.train)))
    assert len(extra) == 50 == more.info["first_decisions"]["samples"]
    assert (extra.iteration == 1).all()
    # 17, 17 and 16 decisions: 5, 2 and 1 consecutive maps after the data set's own.
    first = base.info["maps"]
    blocks = {4: (first, 5, 17), 9: (first + 5, 2, 17), 16: (first + 7, 1, 16)}
    start = 0
    for robots, (m0, n_maps, need) in blocks.items():
        part = extra.take(np.arange(start, start + need))
        start += need
        assert np.array_equal(np.unique(part.map), np.arange(m0, m0 + n_maps))
        assert (part.robot < robots).all()
        want = _engine_decisions(World(robots=robots, max_iters=1), 5,
                                 np.arange(m0, m0 + n_maps), lambda k: k[1] == 1)  # fmt: skip
        for i in range(need):
            feat, heading, state = want[int(part.map[i]), 1, int(part.robot[i])]
            assert np.array_equal(part.features[i], feat)
            assert part.heading[i] == pytest.approx(heading, abs=1e-6)
            assert part.state[i] == state
    held_out = np.concatenate([more.validation.map, more.test.map])
    assert not np.isin(extra.map, held_out).any()


def test_first_decisions_need_a_population():
    with pytest.raises(ParameterError, match="first_robots"):
        build_dataset(3000, seed=5, first_samples=10, first_robots=())
