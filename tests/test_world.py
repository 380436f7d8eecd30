"""The world of §3.2: ring fitness, targets per map seed, start grid, parameter checks."""

import math

import numpy as np
import pytest

from swarmcore.errors import ParameterError
from swarmcore.world import World, fitness_at, make_map, start_grid


def _f(x, y, targets, alive=None):
    t = np.asarray(targets, dtype=float)
    a = np.ones(len(t), dtype=np.bool_) if alive is None else np.asarray(alive, dtype=np.bool_)
    return fitness_at(x, y, t[:, 0].copy(), t[:, 1].copy(), a, 5.0, 40.0)


@pytest.mark.parametrize("d", [0.0, 0.1, 2.5, 4.999])
def test_centre_ring_is_40(d):
    assert _f(500.0 + d, 500.0, [(500.0, 500.0)]) == 40


@pytest.mark.parametrize("d", [195.0, 197.0, 199.999])
def test_outer_ring_is_1(d):
    assert _f(500.0, 500.0 + d, [(500.0, 500.0)]) == 1


@pytest.mark.parametrize("d", [200.0, 200.5, 450.0])
def test_zero_beyond_influence(d):
    assert _f(500.0 - d, 500.0, [(500.0, 500.0)]) == 0


def test_rings_are_five_wide_and_step_by_one():
    vals = [_f(100.0 + d, 100.0, [(100.0, 100.0)]) for d in np.arange(0.0, 200.0, 0.5)]
    expected = [math.ceil((200.0 - d) / 5.0) for d in np.arange(0.0, 200.0, 0.5)]
    assert vals == expected
    assert set(np.diff(vals)) <= {0, -1}


def test_overlap_takes_the_largest():
    targets = [(400.0, 500.0), (520.0, 500.0)]
    # at x=500: 100 from the first (ring 20), 20 from the second (ring 36)
    assert _f(500.0, 500.0, targets) == 36
    assert _f(500.0, 500.0, targets[:1]) == 20


def test_collected_target_leaves_no_field():
    targets = [(400.0, 500.0), (520.0, 500.0)]
    assert _f(500.0, 500.0, targets, alive=[True, False]) == 20
    assert _f(500.0, 500.0, targets, alive=[False, False]) == 0


def test_targets_fixed_by_map_seed():
    w = World(targets=10)
    a = make_map(w, seed=3, index=7).targets
    b = make_map(w, seed=3, index=7).targets
    c = make_map(w, seed=3, index=8).targets
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a.shape == (10, 2) and (a >= 0).all() and (a <= 1000).all()


@pytest.mark.parametrize("spacing", [2.0, 5.0])
def test_start_grid_is_centred_square_with_its_spacing(spacing):
    w = World(robots=50, grid_spacing=spacing)
    x, y = start_grid(w)
    assert len(x) == 50
    assert np.isclose(np.mean(np.unique(x)), 500.0)
    assert set(np.round(np.diff(np.unique(x)), 9)) == {spacing}
    assert set(np.round(np.diff(np.unique(y)), 9)) == {spacing}
    assert len(np.unique(x)) == 8 and len(np.unique(y)) == 7  # ceil(sqrt(50)) columns
    assert len(set(zip(x, y, strict=True))) == 50


def test_obstacles_stay_off_the_start_grid():
    w = World(obstacles=100)
    m = make_map(w, 0, 0)
    gx, gy = start_grid(w)
    assert m.obstacles.shape == (100, 2)
    for cx, cy in m.obstacles:
        assert not ((gx > cx - 1.5) & (gx < cx + 2.5) & (gy > cy - 1.5) & (gy < cy + 2.5)).any()


@pytest.mark.parametrize(
    "field,value", [("robots", 0), ("targets", 0), ("collect", 0), ("speed", 0.0)]
)
def test_bad_parameters_name_the_field(field, value):
    with pytest.raises(ParameterError, match=field):
        World(**{field: value})
