"""Mechanics of the world and the engine: collection, speed, borders, caps, determinism."""

import numpy as np
import pytest
from reference import _cells_met_in_map_order

import swarmcore.engine as engine
from swarmcore.action import act
from swarmcore.engine import Episodes, run_batch, run_episodes, simulate
from swarmcore.errors import ParameterError
from swarmcore.strategies import make
from swarmcore.world import World


def _state(n, x, y):
    z = np.zeros((1, n))
    return {
        "x": np.array([x], float), "y": np.array([y], float), "vx": z.copy(), "vy": z.copy(),
        "state": np.ones((1, n), np.int8), "tstate": np.zeros((1, n), np.int64),
        "hist_x": np.zeros((1, n, 10)), "hist_y": np.zeros((1, n, 10)),
        "hist_f": np.zeros((1, n, 10)),
        "hist_n": np.zeros((1, n), np.int64), "hist_head": np.zeros((1, n), np.int64),
    }  # fmt: skip


def _act(s, seen, heading, next_state, speed, work, alive, collect, active=None):
    active = np.ones(1, np.bool_) if active is None else active
    obst = np.zeros((1, 0, 2))
    act(
        s["x"], s["y"], s["vx"], s["vy"], s["state"], s["tstate"],
        s["hist_x"], s["hist_y"], s["hist_f"], s["hist_n"], s["hist_head"],
        np.zeros_like(s["x"]), np.array([seen], np.int64), np.array([heading], float),
        np.array([next_state], np.int8), np.array([speed], float), work, alive, active, obst,
        np.zeros((1, 0), np.int64), 0,
        float(collect), 1000.0, 1.5, 1.0,
    )  # fmt: skip
    return active


@pytest.mark.parametrize("workers,iters", [(1, 6), (2, 3), (3, 2), (6, 1)])
def test_collection_work_adds_up_across_robots(workers, iters):
    n = 6
    s = _state(n, [500.0] * n, [500.0] * n)
    work = np.zeros((1, 1))
    alive = np.ones((1, 1), np.bool_)
    seen = [0] * workers + [-1] * (n - workers)
    ns = [0] * workers + [-1] * (n - workers)
    done_at = None
    for k in range(1, 10):
        active = _act(s, seen, [0.0] * n, ns, [5.0] * n, work, alive, collect=6)
        if not alive[0, 0]:
            done_at = k
            break
    assert done_at == iters
    assert not active[0]  # the only target is gone: the episode is over
    assert np.all(s["x"][0, :workers] == 500.0)  # collectors stay put


def test_processing_label_without_a_perceived_target_moves():
    s = _state(1, [500.0], [500.0])
    work = np.zeros((1, 1))
    _act(s, [-1], [0.0], [0], [5.0], work, np.ones((1, 1), np.bool_), collect=10)
    assert s["x"][0, 0] == 505.0 and work[0, 0] == 0


def test_border_reflects_position_and_heading():
    s = _state(2, [998.0, 3.0], [500.0, 2.0])
    _act(
        s,
        [-1, -1],
        [0.0, -3 * np.pi / 4],
        [-1, -1],
        [5.0, 5.0],
        np.zeros((1, 1)),
        np.ones((1, 1), np.bool_),
        10,
    )
    assert np.isclose(s["x"][0, 0], 997.0) and np.isclose(s["vx"][0, 0], -5.0)
    d = 5.0 / np.sqrt(2)
    assert np.isclose(s["x"][0, 1], abs(3.0 - d)) and np.isclose(s["y"][0, 1], abs(2.0 - d))
    assert s["vx"][0, 1] > 0 and s["vy"][0, 1] > 0


def test_history_keeps_the_last_ten_records_and_timer_counts():
    s = _state(1, [500.0], [500.0])
    for k in range(13):
        _act(
            s,
            [-1],
            [0.0],
            [-1 if k < 12 else 1],
            [5.0],
            np.zeros((1, 1)),
            np.ones((1, 1), np.bool_),
            10,
        )
    assert s["hist_n"][0, 0] == 10
    assert sorted(s["hist_x"][0, 0]) == [500.0 + 5 * k for k in range(3, 13)]
    assert s["state"][0, 0] == 1 and s["tstate"][0, 0] == 0


def _positions(world, strategy="pfsms", maps=2, runs=2):
    traj = []

    def rec(step):
        traj.append((step.episode.copy(), step.x.copy(), step.y.copy(), step.active.copy()))

    run_batch(make(strategy), world, Episodes.grid(5, maps, runs), 5, recorder=rec)
    return traj


def test_robots_never_exceed_speed_nor_leave_the_map():
    world = World(robots=40, targets=5)
    traj = _positions(world)
    moved = 0
    for (e0, x0, y0, _), (e1, x1, y1, _) in zip(traj, traj[1:], strict=False):
        rows0 = {int(r): k for k, r in enumerate(e0)}
        for k1, r in enumerate(e1):
            k0 = rows0[int(r)]
            step = np.hypot(x1[k1] - x0[k0], y1[k1] - y0[k0])
            assert step.max() <= 5.0 + 1e-9
            moved += int((step > 0).sum())
        assert x1.min() >= 0 and x1.max() <= 1000 and y1.min() >= 0 and y1.max() <= 1000
    assert moved > 0


def test_no_robot_ever_inside_an_obstacle():
    from swarmcore.world import make_map

    world = World(robots=30, targets=5, obstacles=100)
    traj = _positions(world, maps=2, runs=1)
    cells = {m: make_map(world, 5, m).obstacles for m in (0, 1)}
    maps = np.repeat([0, 1], 1)
    for rows, x, y, _ in traj:
        for k, r in enumerate(rows):
            c = cells[int(maps[r])]
            inside = (x[k][:, None] > c[None, :, 0]) & (x[k][:, None] < c[None, :, 0] + 1) & (
                y[k][:, None] > c[None, :, 1]) & (y[k][:, None] < c[None, :, 1] + 1)  # fmt: skip
            assert not inside.any()


def test_cap_censors_and_reports():
    res = simulate("pfsms", robots=10, targets=20, maps=2, runs_per_map=2, max_iters=15, workers=1)
    assert res.censored.all() and (res.iterations == 15).all()
    assert res.summary()["censored"] == 4


def test_results_do_not_depend_on_workers_batching_or_compaction(monkeypatch):
    world = World(robots=20, targets=4)
    eps = Episodes.grid(9, 3, 4)
    strat = make("pfsms")
    one, c1 = run_episodes(strat, world, eps, 9, workers=1)
    two, c2 = run_episodes(strat, world, eps, 9, workers=2)
    assert np.array_equal(one, two) and np.array_equal(c1, c2)
    alone = np.concatenate(
        [run_batch(strat, world, eps.take(slice(k, k + 1)), 9)[0] for k in range(len(eps))]
    )
    assert np.array_equal(one, alone)
    monkeypatch.setattr(engine, "COMPACT_SHARE", 0.0)
    eager, _ = run_episodes(strat, world, eps, 9, workers=1)
    monkeypatch.setattr(engine, "COMPACT_SHARE", 2.0)
    never, _ = run_episodes(strat, world, eps, 9, workers=1)
    assert np.array_equal(one, eager) and np.array_equal(one, never)


def test_same_seed_same_numbers_other_seed_other_numbers():
    a = simulate("pfsms", robots=20, targets=3, maps=2, runs_per_map=3, seed=1, workers=1)
    b = simulate("pfsms", robots=20, targets=3, maps=2, runs_per_map=3, seed=1, workers=1)
    c = simulate("pfsms", robots=20, targets=3, maps=2, runs_per_map=3, seed=2, workers=1)
    assert np.array_equal(a.iterations, b.iterations)
    assert not np.array_equal(a.iterations, c.iterations)


@pytest.mark.parametrize(
    "kw,field",
    [({"maps": 0}, "maps"), ({"runs_per_map": 0}, "runs_per_map"), ({"workers": 0}, "workers"),
     ({"robots": 0}, "robots")],
)  # fmt: skip
def test_bad_arguments_name_the_field(kw, field):
    with pytest.raises(ParameterError, match=field):
        simulate("pfsms", **{"maps": 1, "runs_per_map": 1, **kw})


def test_unknown_strategy_parameter_is_refused():
    with pytest.raises(ValueError, match="p_inni"):
        make("pfsms", p_inni=0.5)


def _step_towards(cell_x: float, look: float) -> dict:
    """One robot at (500, 500.3) stepping 5 along +x, one obstacle cell at (cell_x, 500)."""
    s = _state(1, [500.0], [500.3])
    obst = np.array([[[cell_x, 500.0]]])
    act(
        s["x"], s["y"], s["vx"], s["vy"], s["state"], s["tstate"],
        s["hist_x"], s["hist_y"], s["hist_f"], s["hist_n"], s["hist_head"],
        np.zeros((1, 1)), np.full((1, 1), -1, np.int64), np.zeros((1, 1)),
        np.full((1, 1), -1, np.int8), np.full((1, 1), 5.0), np.zeros((1, 1)),
        np.ones((1, 1), np.bool_), np.ones(1, np.bool_), obst, np.zeros((1, 1), np.int64), 1,
        10.0, 1000.0, 1.5, look,
    )  # fmt: skip
    return s


def test_avoidance_pushes_a_step_around_an_obstacle_cell():
    s = _step_towards(502.0, 1.0)
    x, y = s["x"][0, 0], s["y"][0, 0]
    assert np.isclose(np.hypot(x - 500.0, y - 500.3), 5.0)
    assert y < 500.0 - 0.5 or y > 501.0 + 0.5 or x < 502.0 - 0.5  # cleared the cell (grown by 0.5)
    assert s["vy"][0, 0] != 0.0  # deflected sideways


def test_avoidance_looks_as_many_steps_ahead_as_it_is_told():
    # The cell's near side, grown by half a robot, is at 509.5: the step (to 505) does not
    # reach it, two steps (to 510) do.
    ahead = _step_towards(510.0, 1.0)
    assert ahead["x"][0, 0] == 505.0 and ahead["y"][0, 0] == 500.3 and ahead["vy"][0, 0] == 0.0
    seen = _step_towards(510.0, 2.0)
    # pushed once, by 1.5 perpendicular to the step, away from the cell's centre (y 500.5),
    # then re-normalised to the step's length 5: and that pushed line of 10 clears the cell
    n = np.hypot(5.0, 1.5)
    assert seen["x"][0, 0] == pytest.approx(500.0 + 5.0 * 5.0 / n)
    assert seen["y"][0, 0] == pytest.approx(500.3 - 1.5 * 5.0 / n)
    with pytest.raises(ValueError, match="obstacle_lookahead=0.5 is out of range"):
        World(obstacle_lookahead=0.5)


def test_obstacle_query_finds_the_first_cell_of_the_map_list_the_step_meets():
    from swarmcore.action import _first_hit, sort_obstacles

    rng = np.random.default_rng(3)
    # Clusters of touching cells, so that one step often meets several: the one returned must
    # be the first in the map's list, whatever the x order the query reads the cells in.
    centres = rng.integers(20, 980, (12, 2))
    cells = np.concatenate([c + rng.integers(-3, 4, (9, 2)) for c in centres]).astype(float)
    cells = cells[rng.permutation(len(cells))]
    obst, oid = sort_obstacles(cells[None])
    assert np.all(np.diff(obst[0, :, 0]) >= 0) and np.array_equal(obst[0], cells[oid[0]])
    found = several = 0
    for _ in range(4000):
        c = centres[rng.integers(len(centres))]
        x0, y0 = c + rng.uniform(-9, 9, 2)
        h = rng.uniform(-np.pi, np.pi)
        dx, dy = 5.0 * np.cos(h), 5.0 * np.sin(h)
        if rng.random() < 0.1:
            dx, dy = 0.0, 0.0
        reach = 7.0 if dx or dy else 2.0
        met = _cells_met_in_map_order(x0, y0, dx, dy, cells, reach)
        got = _first_hit(x0, y0, dx, dy, obst[0], oid[0], len(cells), reach)
        assert (oid[0, got] if got >= 0 else -1) == (met[0] if met else -1)
        found += len(met) > 0
        several += len(met) > 1
    assert found > 500 and several > 200  # the cases are not vacuous
