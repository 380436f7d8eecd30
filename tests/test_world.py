"""The world of §3.2: ring fitness, targets per map seed, start grid, obstacle placement,
parameter checks."""

import math

import numpy as np
import pytest
import reference as ref

from swarmcore import rng, world
from swarmcore.errors import ParameterError
from swarmcore.world import MAP_LABEL, World, fitness_at, make_map, obstacle_room, start_grid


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


@pytest.mark.parametrize(
    "kw", [{"obstacles": 100}, {"obstacles": 3000, "robots": 200}, {"size": 60.0, "obstacles": 40}]
)
def test_bounded_placement_draws_what_the_unbounded_loop_drew(kw):
    # the bound must not move a single obstacle of a world the paper's settings give
    w = World(**kw)
    for index in (0, 5):
        g = rng.stream(11, MAP_LABEL, index)
        g.uniform(0.0, w.size, size=(w.targets, 2))  # the targets come first
        assert np.array_equal(make_map(w, 11, index).obstacles, ref.obstacle_cells(w, g))


def test_room_for_obstacles_is_the_draw_square_less_the_start_box():
    # one robot at (50.5, 50.5), step 5: a corner in [50.5 - 6 - 1, 50.5 + 6] on both axes
    # (13 x 13) would put a cell within a step of it; the draws cover [0, 100]^2
    w = World(size=101.0, robots=1)
    assert obstacle_room(w) == pytest.approx(100.0 * 100.0 - 13.0 * 13.0)
    assert World(size=101.0, robots=1, obstacles=9831).obstacles == 9831
    with pytest.raises(ParameterError, match=r"obstacles=9832: .* leaves 9831 free cells"):
        World(size=101.0, robots=1, obstacles=9832)


def test_a_start_grid_that_leaves_no_room_refuses_obstacles():
    # 100 robots 4 apart on a 50-wide map: the box covers every corner the draws can give
    with pytest.raises(ParameterError, match="obstacles=1: .* leaves 0 free cells"):
        World(size=50.0, robots=100, grid_spacing=4.0, obstacles=1)
    assert World(size=50.0, robots=100, grid_spacing=4.0).obstacles == 0


def test_a_start_grid_wider_than_the_map_is_refused():
    # 400 robots: 20 columns, 19 gaps
    assert World(robots=400, grid_spacing=1000.0 / 19).robots == 400
    with pytest.raises(ParameterError, match="grid_spacing=53.0: .* 1007 wide"):
        World(robots=400, grid_spacing=53.0)


def test_placement_gives_up_after_its_budget(monkeypatch):
    monkeypatch.setattr(world, "MAX_DRAWS_FACTOR", 0)
    with pytest.raises(ParameterError, match="obstacles=5: only 0 placed in 0 draws"):
        make_map(World(obstacles=5), 0, 0)
