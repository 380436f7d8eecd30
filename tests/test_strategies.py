"""Every comparison strategy RPSO, A-RPSO, IGES and TFS (paper §2, §5.1): the registry and
its parameters, logged states, whole episodes with obstacles, determinism across worker
counts, and the command line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import _logged

import swarmcore
from swarmcore import cli
from swarmcore.engine import Episodes, run_batch
from swarmcore.states import DIFFUSION, PROCESSING, SEARCH
from swarmcore.strategies import REGISTRY, make, names
from swarmcore.world import World, make_map

BASELINES = ["rpso", "arpso", "iges", "tfs"]


def test_registered_with_the_papers_parameters():
    assert set(BASELINES) <= set(names()) and set(BASELINES) <= set(REGISTRY)
    assert {k: make("rpso").params[k] for k in ("w", "c1", "c2", "c3")} == {
        "w": 3.0, "c1": 1.0, "c2": 2.0, "c3": 0.1,
    }  # fmt: skip
    assert {k: make("arpso").params[k] for k in ("w_ini", "c1", "c2", "alpha", "beta", "c3")} == {
        "w_ini": 1.0, "c1": 0.6, "c2": 0.4, "alpha": 0.3, "beta": 0.7, "c3": 0.1,
    }  # fmt: skip
    assert make("iges").params["size"] == 5
    assert make("tfs", side=12.0).params["side"] == 12.0
    for name in BASELINES:
        with pytest.raises(ValueError, match="unknown parameter"):
            make(name, not_a_parameter=1)


def test_logged_states_of_all_baselines_are_valid():
    for name in BASELINES:
        for *_, heading, state, speed, _ in _logged(name, every=3):
            assert np.all((heading > -math.pi - 1e-12) & (heading <= math.pi + 1e-12))
            assert set(np.unique(state)) <= {SEARCH, PROCESSING, DIFFUSION}
            assert np.all((speed >= 0.0) & (speed <= 5.0))


@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize("look", [1.0, 4.0])
def test_no_robot_ever_inside_an_obstacle(name, look):
    world = World(robots=50, obstacles=100, max_iters=600, obstacle_lookahead=look)
    eps = Episodes.grid(3, 2, 2)
    cells = {int(m): make_map(world, 3, int(m)).obstacles for m in np.unique(eps.maps)}
    maps = eps.maps.copy()
    worst = [np.inf]
    checked = [0]

    def rec(step):
        for r in np.flatnonzero(step.active):
            c = cells[int(maps[step.episode[r]])]
            # Robot body (1 x 1 around the centre) against each cell: overlap iff both
            # centre offsets are < 1 (the cell's centre is its corner + 0.5).
            dx = np.abs(step.x[r][:, None] - (c[:, 0] + 0.5)[None, :])
            dy = np.abs(step.y[r][:, None] - (c[:, 1] + 0.5)[None, :])
            gap = np.maximum(dx, dy).min()
            worst[0] = min(worst[0], gap)
            checked[0] += 1

    iters, _ = run_batch(make(name), world, eps, 3, recorder=rec)
    assert checked[0] == int(iters.sum())
    assert worst[0] >= 1.0 - 1e-9, worst[0]
    assert worst[0] < 3.0  # robots did come close to obstacles, so the rule was exercised


@pytest.mark.parametrize("name", BASELINES)
def test_one_and_two_workers_give_identical_episodes(name):
    kw = dict(robots=25, targets=4, maps=3, runs_per_map=3, seed=4, max_iters=1500)
    a = swarmcore.simulate(name, workers=1, **kw)
    b = swarmcore.simulate(name, workers=2, **kw)
    assert a.iterations.tolist() == b.iterations.tolist()
    assert a.censored.sum() == 0
    # And a different batching: the last map alone gives the same three episodes.
    world = World(robots=25, targets=4, max_iters=1500)
    alone, _ = run_batch(make(name), world, Episodes.grid(4, 3, 3).take(slice(6, 9)), 4)
    assert alone.tolist() == a.iterations[6:].tolist()


def test_simulate_cli_runs_each_baseline(capsys):
    for name in BASELINES:
        rc = cli.main(["simulate", "--strategy", name, "--robots", "12", "--targets", "2",
                       "--maps", "1", "--runs-per-map", "2", "--workers", "1"])  # fmt: skip
        assert rc == 0
        out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        assert out["strategy"] == name and out["episodes"] == 2
