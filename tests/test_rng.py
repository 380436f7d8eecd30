"""Counter-based random streams: range, independence from call order, key derivation."""

import numpy as np

from swarmcore.rng import episode_keys, robot_stream, uniform, uniform_at


def test_uniform_in_unit_interval_and_roughly_uniform():
    key = np.uint64(987654321)
    u = np.array(
        [uniform(key, it, i, k) for it in range(1, 60) for i in range(50) for k in range(4)]
    )
    assert (u >= 0).all() and (u < 1).all()
    hist, _ = np.histogram(u, bins=10, range=(0, 1))
    expected = len(u) / 10
    assert ((hist - expected) ** 2 / expected).sum() < 30  # chi2(9) far tail is ~27.9


def test_slots_share_the_robot_stream():
    key = np.uint64(42)
    base = robot_stream(key, 7, 3)
    assert [uniform_at(base, k) for k in range(6)] == [uniform(key, 7, 3, k) for k in range(6)]


def test_every_coordinate_changes_the_number():
    key = np.uint64(5)
    ref = uniform(key, 10, 4, 1)
    assert ref != uniform(np.uint64(6), 10, 4, 1)
    assert ref != uniform(key, 11, 4, 1)
    assert ref != uniform(key, 10, 5, 1)
    assert ref != uniform(key, 10, 4, 2)


def test_episode_keys_depend_on_declared_values_only():
    a = episode_keys(0, 1, 3, count=5)
    assert np.array_equal(a, episode_keys(0, 1, 3, count=5))
    assert np.array_equal(a[:3], episode_keys(0, 1, 3, count=3))
    assert len(set(a.tolist())) == 5
    assert not np.array_equal(a, episode_keys(1, 1, 3, count=5))
