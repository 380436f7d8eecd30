"""DAgger on the network's own states (swarmcore.dagger, beyond the paper): the expert's
labels, the visits, the fine-tuning and a whole run, against hand-worked cases and PFSMS."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from swarmcore import dagger, learning
from swarmcore.data import Samples, is_search_sample, save_dataset
from swarmcore.dataset import build_dataset, record
from swarmcore.engine import Episodes, run_batch
from swarmcore.errors import ParameterError
from swarmcore.nets import load_weights, save_weights
from swarmcore.recipe import TrainConfig
from swarmcore.strategies.mlp import MLP
from swarmcore.strategies.pfsms import PFSMS
from swarmcore.training import train
from swarmcore.world import World

WORLD = World(robots=20, targets=5, max_iters=400)
RECIPE = TrainConfig(max_steps=100, batch=100, eval_every=100, heading_error="wrapped")


@pytest.fixture(scope="module")
def data():
    return build_dataset(3000, seed=31, world=WORLD, workers=1, maps_per_task=10)


@pytest.fixture(scope="module")
def net(data, tmp_path_factory):
    """A network of 100 training steps: it imitates PFSMS a little, and errs often."""
    out = tmp_path_factory.mktemp("net") / "net.pt"
    train(data, replace(RECIPE, seed=4), out=out)
    return load_weights(out)


def test_the_expert_labels_are_pfsms_decisions_in_the_simulation_itself():
    seen = []

    def rec(step):
        live = np.flatnonzero(step.active)
        seen.append((step.feat[live].reshape(-1, 30).copy(), step.heading[live].ravel().copy(),
                     step.next_state[live].ravel().copy()))  # fmt: skip

    run_batch(PFSMS(), WORLD, Episodes.grid(4, 2, 2), 4, recorder=rec)
    feat, heading, state = (np.concatenate(c) for c in zip(*seen, strict=True))
    h, s = dagger.expert_labels(feat, WORLD)
    assert len(feat) > 10_000
    np.testing.assert_array_equal(h, heading)
    np.testing.assert_array_equal(s, state)


def test_heading_differences_wrap_around_the_circle():
    a = np.array([math.pi - 0.1, 0.0, 3.0, 1.0, -math.pi])
    b = np.array([-math.pi + 0.1, 0.0, -3.0, -1.0, math.pi])
    np.testing.assert_allclose(
        dagger.heading_difference(a, b), [0.2, 0.0, 2 * math.pi - 6.0, 2.0, 0.0], atol=1e-12
    )
    d = dagger.Disagreement.of(a, np.array([1, 0, -1, 0, 1]), b, np.array([1, 1, -1, 0, 0]))
    assert d.rows == 5 and d.state == 2
    assert d.rates() == pytest.approx(((0.2 + 2 * math.pi - 6.0 + 2.0) / 5, 0.4))
    assert math.isnan(dagger.Disagreement().rates()[0])
    assert (d + d).rows == 10 and (d + d).state == 4


def test_the_episodes_of_a_run_index_are_those_of_the_grid():
    grid = Episodes.grid(7, 3, 4, first_map=5)
    maps = np.array([6, 5, 7])
    eps = dagger.episodes_on(7, maps, 2)
    for m, k in zip(eps.maps, eps.keys, strict=True):
        (row,) = np.flatnonzero((grid.maps == m) & (grid.runs == 2))
        assert k == grid.keys[row]
    assert list(eps.runs) == [2, 2, 2]


def test_a_visit_runs_the_learner_on_training_maps_only_and_balances_as_stage_1(data, net):
    learner = MLP(params={"weights": net})
    kw = dict(run=1, samples=800, share=0.5, per_episode=60, max_iteration=199, maps_per_task=5)
    s, seen, episodes = dagger.visit(learner, WORLD, data, **kw)
    assert len(s) == 800 and is_search_sample(s.features).sum() == 400
    train = set(dagger.training_maps(data).tolist())
    assert set(s.map.tolist()) <= train
    held_out = set(data.validation.map.tolist()) | set(data.test.map.tolist())
    assert not set(s.map.tolist()) & held_out
    assert set(s.run.tolist()) == {1}
    assert episodes % 5 == 0 and seen.rows == pytest.approx(60 * episodes, rel=0.2)
    # the labels are PFSMS's on the stored rows, and the learner disagrees with them
    h, st = dagger.expert_labels(s.features, WORLD)
    np.testing.assert_array_equal(s.heading, h.astype(np.float32))
    np.testing.assert_array_equal(s.state, st)
    assert seen.rates()[1] > 0.01 and seen.rates()[0] > 0.05
    # the same samples whatever the number of workers
    s2, seen2, episodes2 = dagger.visit(learner, WORLD, data, **kw, workers=2)
    assert episodes2 == episodes and seen2 == seen
    for f in ("features", "heading", "state", "map", "robot", "iteration"):
        np.testing.assert_array_equal(getattr(s, f), getattr(s2, f))


def test_pfsms_visiting_its_own_states_agrees_with_its_labels(data):
    s, seen, _ = dagger.visit(
        PFSMS(), WORLD, data, run=1, samples=300, share=0.5, per_episode=60, max_iteration=199,
        maps_per_task=5,
    )  # fmt: skip
    heading, state = seen.rates()
    # only the rounding of the stored rows to float32 separates the two: a few rows whose
    # branch flips (measured 0.004 rad on average, against 0.07 for RNS at the default scale)
    assert state < 0.01 and heading < 0.01
    h, _ = dagger.expert_labels(s.features, WORLD)
    assert len(s) == 300 and np.array_equal(s.heading, h.astype(np.float32))


def test_a_visit_that_runs_out_of_training_maps_says_so(data, net):
    with pytest.raises(ParameterError, match="too few samples for a round"):
        dagger.visit(
            MLP(params={"weights": net}), WORLD, data, run=1, samples=10**7, share=0.5,
            per_episode=5, max_iteration=199, maps_per_task=200,
        )  # fmt: skip


def test_fine_tuning_is_reproducible_learns_and_zero_steps_change_nothing(data, net):
    same = dagger.fine_tune(net, data, RECIPE, steps=0, start=0, seed=0)
    for (w, b), (w0, b0) in zip(same.layers, net.layers, strict=True):
        np.testing.assert_array_equal(w, w0)
        np.testing.assert_array_equal(b, b0)
    a = dagger.fine_tune(net, data, RECIPE, steps=60, start=0, seed=0)
    b = dagger.fine_tune(net, data, RECIPE, steps=60, start=0, seed=0)
    c = dagger.fine_tune(net, data, RECIPE, steps=60, start=0, seed=0, round_=1)
    assert all(np.array_equal(x[0], y[0]) for x, y in zip(a.layers, b.layers, strict=True))
    assert not np.array_equal(a.layers[0][0], c.layers[0][0])
    on_train = replace(data, validation=data.train)
    assert dagger.validation_error(a, on_train, RECIPE) < dagger.validation_error(
        net, on_train, RECIPE
    )
    np.testing.assert_array_equal(a.mean, net.mean)


def test_a_late_start_of_eq3_barely_moves_the_network(data, net):
    early = dagger.fine_tune(net, data, RECIPE, steps=30, start=0, seed=0)
    late = dagger.fine_tune(net, data, RECIPE, steps=30, start=10**7, seed=0)  # lr_min
    moved = [float(np.abs(w - w0).max()) for (w, _), (w0, _) in
             ((early.layers[0], net.layers[0]), (late.layers[0], net.layers[0]))]  # fmt: skip
    assert moved[1] < moved[0] / 100


def _spec(**over):
    spec = {
        "rounds": 2, "samples": 400, "per_episode": 60, "mode": "finetune", "steps": 20,
        "threads": 1, "seed": 0,
        "evaluation": {"seed": 0, "maps": 2, "runs_per_map": 2, "first_map": 3},
        "recipe": {"net_type": "ReLU_NoSAE", "max_steps": 100, "batch": 100, "eval_every": 100,
                   "heading_error": "wrapped"},
        "world": WORLD.as_dict(),
    }  # fmt: skip
    spec.update(over)
    return spec


def _run(tmp_path, data, net, name, workers=1, checkpoint=False, **over):
    folder = tmp_path / name
    folder.mkdir(exist_ok=True)
    ds = tmp_path / "dataset.npz"
    if not ds.exists():
        save_dataset(data, ds)
    save_weights(tmp_path / "rns.pt", net)
    (tmp_path / "selection.json").write_text(json.dumps({"chosen_seed": 4}))
    outs = [folder / "weights.pt", folder / "rounds.csv", folder / "summary.json"]
    rec = learning.dagger(
        _spec(**over), ds, tmp_path / "rns.pt", tmp_path / "selection.json", *outs,
        workers=workers, checkpoint=folder if checkpoint else None,
    )  # fmt: skip
    return rec, outs


def test_a_dagger_run_writes_its_rounds_and_repeats_itself_whatever_the_workers(
    tmp_path, data, net
):
    rec, (w, rounds, summary) = _run(tmp_path, data, net, "one")
    df = pd.read_csv(rounds)
    assert list(df.columns) == list(learning.DAGGER_COLUMNS)
    assert list(df["network"]) == [0, 1, 2]
    # network 0 is RNS itself: its validation error is the one its training recorded
    assert df["validation_error"].iloc[0] == pytest.approx(
        dagger.validation_error(net, data, TrainConfig(**{**_spec()["recipe"], "seed": 4}))
    )
    assert list(df["added"]) == [0, 400, 800]
    assert list(df["aggregate"]) == [len(data.train) + k * 400 for k in range(3)]
    assert df["visit_state_error"].iloc[:2].notna().all() and np.isnan(df["visit_state_error"][2])
    assert (df["pfsms_mI"] == df["pfsms_mI"][0]).all() and (df["bound"] < df["pfsms_mI"]).all()
    assert (df["ci_low"] <= df["mI"]).all() and (df["mI"] <= df["ci_high"]).all()
    assert rec["rns_seed"] == 4 and len(json.loads(summary.read_text())["seconds"]) == 3
    out = load_weights(w)  # a weights file, no pickle
    assert not np.array_equal(out.layers[0][0], net.layers[0][0])
    _, (w2, rounds2, _) = _run(tmp_path, data, net, "two", workers=2)
    assert w2.read_bytes() == w.read_bytes()
    assert rounds2.read_bytes() == rounds.read_bytes()


def test_retraining_is_stage_1s_recipe_afresh_on_the_aggregate_whatever_its_threads(
    tmp_path, data, net
):
    # the stage's trainings on 2 torch threads, the reference on stage 1's one: a ReLU
    # network's supervised steps are bitwise the same (docs/dagger.md §2); batch 500, the
    # default's, whose activations are large enough for ATen to split them among threads
    recipe = {**_spec()["recipe"], "batch": 500}
    _, (w, rounds, _) = _run(
        tmp_path, data, net, "re", mode="retrain", rounds=1, threads=2, recipe=recipe
    )
    assert list(pd.read_csv(rounds)["mode"]) == ["retrain", "retrain"]
    new, _, _ = dagger.visit(
        MLP(params={"weights": net}), WORLD, data, run=1, samples=400, share=0.5,
        per_episode=60, max_iteration=199,
    )  # fmt: skip
    aggregate = replace(data, train=Samples.concat([data.train, new]))
    fresh = dagger.retrain(aggregate, TrainConfig(**{**recipe, "seed": 4, "threads": 1}))
    for (a, b), (a0, b0) in zip(load_weights(w).layers, fresh.layers, strict=True):
        np.testing.assert_array_equal(a, a0)
        np.testing.assert_array_equal(b, b0)


class Killed(Exception):
    pass


def test_a_killed_dagger_run_resumes_to_the_bytes_of_an_uninterrupted_one(
    tmp_path, data, net, monkeypatch
):
    from swarmcore import training

    over = {"mode": "retrain", "recipe": {**_spec()["recipe"], "eval_every": 50}}
    _, (w, rounds, _) = _run(tmp_path, data, net, "whole", **over)
    folder = tmp_path / "killed"
    real_visit, visits = dagger.visit, []

    def dies_in_round_2(*args, **kw):
        visits.append(1)
        if len(visits) == 2:
            raise Killed
        return real_visit(*args, **kw)

    monkeypatch.setattr(dagger, "visit", dies_in_round_2)
    with pytest.raises(Killed):
        _run(tmp_path, data, net, "killed", checkpoint=True, **over)
    assert json.loads((folder / "checkpoint.json").read_text())["rounds_done"] == 1
    monkeypatch.undo()
    real_save = training._save_checkpoint

    def dies_after_saving(path, ck):
        real_save(path, ck)
        raise Killed

    # resumed after round 1, then killed at round 2's first trainer checkpoint (step 50)
    monkeypatch.setattr(training, "_save_checkpoint", dies_after_saving)
    with pytest.raises(Killed):
        _run(tmp_path, data, net, "killed", checkpoint=True, **over)
    assert (folder / "checkpoint.training2.pt").is_file()
    monkeypatch.undo()
    _, (w2, rounds2, _) = _run(tmp_path, data, net, "killed", checkpoint=True, **over)
    assert w2.read_bytes() == w.read_bytes()
    assert rounds2.read_bytes() == rounds.read_bytes()
    assert not list(folder.glob("checkpoint.*"))  # emptied once the outputs are written


def test_a_dagger_checkpoint_of_another_run_is_refused(tmp_path, data, net):
    ck = dagger.RunCheckpoint(tmp_path, {"config": {"rounds": 2}})
    ck.save([{"network": 0}], data.test, net, data)
    with pytest.raises(ParameterError, match="of another DAgger run; delete it"):
        dagger.RunCheckpoint(tmp_path, {"config": {"rounds": 3}}).load()
    rows, added, current = ck.load()
    assert rows == [{"network": 0}] and len(added[0]) == len(data.test)
    np.testing.assert_array_equal(current.layers[0][0], net.layers[0][0])


def test_bad_dagger_settings_name_the_field():
    with pytest.raises(ParameterError, match="dagger.mode='scratch' is not known"):
        dagger.DaggerConfig(mode="scratch")
    with pytest.raises(ParameterError, match="dagger.rounds=0 is out of range"):
        dagger.DaggerConfig(rounds=0)
    with pytest.raises(ParameterError, match="dagger.evaluation: at least 2 maps"):
        dagger.DaggerConfig(evaluation=(0, 1, 5, 0))


def test_visited_samples_record_what_the_learner_did_before_relabelling(data):
    # record() keeps the learner's decisions; the visit replaces them by PFSMS's
    eps = dagger.episodes_on(int(data.info["seed"]), dagger.training_maps(data)[:3], 1)
    s, _ = record(PFSMS(), WORLD, eps, int(data.info["seed"]), per_episode=40, max_iteration=50)
    h, st = dagger.expert_labels(s.features, WORLD)
    assert np.mean(st == s.state) > 0.99
    assert np.median(dagger.heading_difference(h, s.heading)) < 1e-5
