"""The learning stages as artefacts (swarmcore.learning): Table 3, the choice of RNS, evolution."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import torch

from swarmcore import learning
from swarmcore.errors import ParameterError
from swarmcore.gfwa import run_budget
from swarmcore.nets import FNN, Weights, load_weights, save_weights
from swarmcore.world import World


def write_training(path, net_type, seed, vali=0.1):
    rec = {
        "net_type": net_type, "seed": seed, "train_error": vali / 2, "validation_error": vali,
        "test_error": vali * 1.1, "errors_radians": {"train": 1.0, "validation": 2.0, "test": 3.0},
        "best_step": 10, "steps": 20, "seconds": 1.5,
    }  # fmt: skip
    path.write_text(json.dumps(rec))
    return path


def write_cell(path, iterations, censored=None):
    n = len(iterations)
    pd.DataFrame(
        {"map": range(n), "run": 0, "iterations": iterations,
         "censored": censored if censored is not None else [False] * n}
    ).to_csv(path, index=False)  # fmt: skip
    return path


def tiny_weights(seed=0):
    """A random network whose state output is near 0 (processing): its robots wander at random
    headings and collect what they come across, so its fitness varies with its last layer."""
    torch.manual_seed(seed)
    w = Weights.from_network(FNN("relu"), np.zeros(30), np.ones(30))
    head = w.head()
    head[128:256] *= 0.1  # the state row of the output weights (layout of Weights.head)
    head[-1] = 0.0
    return w.with_head(head)


def test_select_takes_the_lowest_mi_of_the_type_and_the_lower_seed_on_a_tie(tmp_path):
    runs = [("ReLU_NoSAE", 0, [150, 170]), ("ReLU_NoSAE", 1, [140, 160]),
            ("ReLU_NoSAE", 2, [160, 140]), ("SeLU_NoSAE", 0, [100, 100])]  # fmt: skip
    weights, trainings, cells = [], [], []
    for k, (t, s, its) in enumerate(runs):
        w = tmp_path / f"w{k}.pt"
        w.write_bytes(f"weights {k}".encode())
        weights.append(w)
        trainings.append(write_training(tmp_path / f"t{k}.json", t, s))
        cells.append(write_cell(tmp_path / f"c{k}.csv", its))
    out, summary = tmp_path / "rns.pt", tmp_path / "rns.json"
    rec = learning.select_network(
        {"network": "ReLU_NoSAE"}, weights, trainings, cells, out, summary
    )
    # seeds 1 and 2 tie at mI 150 (the SeLU network is better but of another type)
    assert rec["chosen_seed"] == 1 and rec["chosen_mI"] == 150.0
    assert out.read_bytes() == b"weights 1"
    assert json.loads(summary.read_text())["chosen_seed"] == 1
    with pytest.raises(ParameterError, match="no network of type 'ReLU_SAE'"):
        learning.select_network({"network": "ReLU_SAE"}, weights, trainings, cells, out, summary)


def test_table3_averages_each_type_and_puts_the_papers_row_beside(tmp_path):
    paper = tmp_path / "paper.csv"
    paper.write_text(
        "network,activation,sae,train_error,vali_error,test_error,mI,dI\n"
        "SeLU_NoSAE,selu,false,0.2,0.3,0.3,160,20\nReLU_NoSAE,relu,false,0.2,0.4,0.4,200,40\n"
    )
    trainings = [
        write_training(tmp_path / "a.json", "ReLU_NoSAE", 0, vali=0.1),
        write_training(tmp_path / "b.json", "ReLU_NoSAE", 1, vali=0.3),
        write_training(tmp_path / "c.json", "SeLU_NoSAE", 0, vali=0.5),
    ]
    cells = [
        write_cell(tmp_path / "a.csv", [100, 300]),  # mI 200
        write_cell(tmp_path / "b.csv", [200, 200, 200, 3000], [0, 0, 0, 1]),  # mI 900
        write_cell(tmp_path / "c.csv", [160, 160]),
    ]
    df = learning.network_table(trainings, cells, paper, tmp_path / "t3.csv", tmp_path / "n.csv")
    assert list(df["network"]) == ["SeLU_NoSAE", "ReLU_NoSAE"]  # the paper's row order
    relu = df.set_index("network").loc["ReLU_NoSAE"]
    assert relu["networks"] == 2 and relu["episodes"] == 6
    assert relu["vali_error"] == pytest.approx(0.2)
    assert relu["mI"] == pytest.approx(550.0) and relu["best_mI"] == 200.0
    assert relu["censored"] == pytest.approx(0.5) and relu["rel_mI"] == pytest.approx(175.0)
    assert relu["paper_vali_error"] == 0.4
    per = pd.read_csv(tmp_path / "n.csv")
    assert len(per) == 3 and set(per["seed"]) == {0, 1}
    # a rebuild gives the same bytes: the trainings' wall times are not part of the tables
    first = {n: (tmp_path / n).read_bytes() for n in ("t3.csv", "n.csv")}
    for t in trainings:
        rec = json.loads(t.read_text())
        t.write_text(json.dumps({**rec, "seconds": rec["seconds"] + 7.25}))
    learning.network_table(trainings, cells, paper, tmp_path / "t3.csv", tmp_path / "n.csv")
    assert {n: (tmp_path / n).read_bytes() for n in first} == first


def test_train_config_refuses_unknown_keys_and_keeps_the_papers_defaults():
    cfg = learning.train_config({"network": "ReLU_NoSAE/0", "net_type": "ReLU_NoSAE", "seed": 3})
    assert cfg.seed == 3 and cfg.batch == 500 and cfg.max_steps == 1_000_000
    with pytest.raises(ParameterError, match="unknown key 'lr'"):
        learning.train_config({"net_type": "ReLU_NoSAE", "lr": 1e-3})


def test_remeasured_generations_include_both_ends():
    assert learning.remeasure_generations(20, 5) == [0, 5, 10, 15, 20]
    assert learning.remeasure_generations(2, 5) == [0, 1, 2]
    assert learning.remeasure_generations(3, 2) == [0, 3]


#: A small map, so that wandering robots find targets within a few dozen iterations.
WORLD = {"size": 120.0, "robots": 8, "targets": 3, "collect": 1, "obstacles": 0, "max_iters": 80}


def test_fitness_does_not_depend_on_the_workers():
    w = tiny_weights()
    x = w.head()
    X = x + np.random.default_rng(0).uniform(-0.01, 0.01, (5, x.size))
    one = learning._Fitness(w, World(**WORLD), 2, 2, 5, workers=1)(X)
    two = learning._Fitness(w, World(**WORLD), 2, 2, 5, workers=2)(X)
    assert np.array_equal(one, two) and one.shape == (5,) and len(set(one)) > 1


def spec(optimiser="gfwa", generations=3):
    return {
        "optimiser": optimiser, "budget": 1 + generations * 5, "amplitude": 0.01, "sparks": 4,
        "sigma": 0.25, "seed": 7, "world": WORLD,
        "fitness": {"seed": 2, "maps": 1, "runs_per_map": 2},
        "remeasure": {"seed": 0, "maps": 2, "runs_per_map": 2, "points": 2},
    }  # fmt: skip


class Killed(RuntimeError):
    pass


def test_a_killed_evolution_resumes_to_the_same_rnse(tmp_path, monkeypatch, caplog):
    src = save_weights(tmp_path / "rns.pt", tiny_weights(1))
    ref = tmp_path / "ref"
    ref.mkdir()
    rec = learning.evolve(
        spec(), src, ref / "w.pt", ref / "h.csv", ref / "s.json", checkpoint=ref / "ck.json"
    )
    assert not (ref / "ck.json").exists()  # removed once the outputs are written
    assert rec["evaluations"] == 16 and rec["generations"] == 3

    run = tmp_path / "run"
    run.mkdir()
    real = learning._Fitness.__call__
    calls = {"n": 0}

    def dies_at_the_fifth_call(self, X, block=0, blocks=1):
        calls["n"] += 1
        if calls["n"] == 5:  # in generation 2, between its sparks and its guiding spark
            raise Killed
        return real(self, X, block, blocks)

    monkeypatch.setattr(learning._Fitness, "__call__", dies_at_the_fifth_call)
    args = (spec(), src, run / "w.pt", run / "h.csv", run / "s.json")
    with pytest.raises(Killed):
        learning.evolve(*args, checkpoint=run / "ck.json")
    assert (run / "ck.json").exists() and not (run / "w.pt").exists()
    state = json.loads((run / "ck.json").read_text())
    assert state["gfwa"]["evaluations"] == 1 + 5 + 4 and len(state["incumbents"]) == 2
    monkeypatch.setattr(learning._Fitness, "__call__", real)
    with caplog.at_level("INFO", logger="swarmcore.learning"):
        learning.evolve(*args, checkpoint=run / "ck.json")
    said = f"resumed from {run / 'ck.json'}: 1 generations done, 10 of 16 evaluations"
    assert said in caplog.text
    assert np.array_equal(load_weights(run / "w.pt").head(), load_weights(ref / "w.pt").head())
    assert (run / "h.csv").read_bytes() == (ref / "h.csv").read_bytes()


def test_a_killed_sep_cma_run_replays_its_record_and_ends_as_an_uninterrupted_one(
    tmp_path, monkeypatch, caplog
):
    src = save_weights(tmp_path / "rns.pt", tiny_weights(1))
    real = learning._Fitness.__call__
    calls = {"n": 0}

    def counted(self, X, block=0, blocks=1):
        calls["n"] += 1
        if calls["n"] == calls.get("die"):
            raise Killed
        return real(self, X, block, blocks)

    monkeypatch.setattr(learning._Fitness, "__call__", counted)
    ref = tmp_path / "ref"
    ref.mkdir()
    learning.evolve(spec("sep-cma"), src, ref / "w.pt", ref / "h.csv", ref / "s.json")
    uninterrupted = calls["n"]
    assert uninterrupted == 4  # x0, then three generations

    run = tmp_path / "run"
    run.mkdir()
    args = (spec("sep-cma"), src, run / "w.pt", run / "h.csv", run / "s.json")
    calls.update(n=0, die=3)  # in generation 2
    with pytest.raises(Killed):
        learning.evolve(*args, checkpoint=run / "ck.json")
    assert len(json.loads((run / "ck.json").read_text())["calls"]) == 2
    other = tmp_path / "other"
    other.mkdir()
    (other / "ck.json").write_bytes((run / "ck.json").read_bytes())
    calls.update(n=0, die=None)
    with caplog.at_level("INFO", logger="swarmcore.learning"):
        learning.evolve(*args, checkpoint=run / "ck.json")
    assert f"resumed from {run / 'ck.json'}: 2 recorded calls to replay" in caplog.text
    assert calls["n"] == uninterrupted - 2  # the two recorded calls were not simulated again
    assert not (run / "ck.json").exists()
    assert np.array_equal(load_weights(run / "w.pt").head(), load_weights(ref / "w.pt").head())
    assert (run / "h.csv").read_bytes() == (ref / "h.csv").read_bytes()

    with pytest.raises(ParameterError, match="belongs to another run"):
        learning.evolve(
            {**spec("sep-cma"), "seed": 8}, src, other / "w.pt", other / "h.csv",
            other / "s.json", checkpoint=other / "ck.json",
        )  # fmt: skip


@pytest.mark.parametrize("protocol", ["resampled", "raced"])
@pytest.mark.parametrize("optimiser", ["gfwa", "sep-cma"])
def test_a_killed_resampled_evolution_resumes_to_the_same_rnse_on_blocks_never_reused(
    tmp_path, monkeypatch, optimiser, protocol
):
    src = save_weights(tmp_path / "rns.pt", tiny_weights(1))
    race = {"challengers": 2, "blocks": 3}
    budget = run_budget(protocol, 3, 4, 2, 3) if protocol == "raced" else 2 + 3 * 7
    sp = {**spec(optimiser, 3), "protocol": protocol, "race": race, "budget": budget}
    real = learning._Fitness.__call__
    calls: dict = {"blocks": [], "die": None}

    def counted(self, X, block=0, blocks=1):
        calls["blocks"].extend(range(block, block + blocks))
        calls["spans"].append((block, blocks, len(self.episodes(block, blocks))))
        if len(calls["spans"]) == calls["die"]:
            raise Killed
        return real(self, X, block, blocks)

    monkeypatch.setattr(learning._Fitness, "__call__", counted)
    ref = tmp_path / "ref"
    ref.mkdir()
    calls["spans"] = []
    learning.evolve(sp, src, ref / "w.pt", ref / "h.csv", ref / "s.json")
    blocks = calls["blocks"]
    # a call per block, but GFWA's sparks and guiding spark share theirs
    shared = [b for b in blocks if blocks.count(b) > 1]
    assert blocks == sorted(blocks) and blocks[0] == 0
    assert all(blocks.count(b) == 2 for b in shared) and (optimiser == "gfwa") == bool(shared)
    # a span of blocks holds their episodes: blocks x maps x runs of them (1 x 2 a block)
    assert all(n == 2 * k for _, k, n in calls["spans"])
    if protocol == "raced":  # GFWA's races and final on 3 blocks; sep-CMA's generations on
        # the 2 that GFWA's 4 + 1 + 3 x 3 = 14 evaluations pay for a population of 5 and the mean
        assert {k for _, k, _ in calls["spans"][1:]} == ({1, 3} if optimiser == "gfwa" else {2})

    run = tmp_path / "run"
    run.mkdir()
    args = (sp, src, run / "w.pt", run / "h.csv", run / "s.json")
    calls.update(blocks=[], spans=[], die=4)
    with pytest.raises(Killed):
        learning.evolve(*args, checkpoint=run / "ck.json")
    calls.update(blocks=[], spans=[], die=None)
    learning.evolve(*args, checkpoint=run / "ck.json")
    assert np.array_equal(load_weights(run / "w.pt").head(), load_weights(ref / "w.pt").head())
    assert (run / "h.csv").read_bytes() == (ref / "h.csv").read_bytes()
    assert (run / "s.json").read_bytes() == (ref / "s.json").read_bytes()


def test_evolution_history_has_the_fresh_remeasurements_and_never_reports_the_recorded_best(
    tmp_path,
):
    src = save_weights(tmp_path / "rns.pt", tiny_weights(2))
    for opt in ("gfwa", "sep-cma"):
        rec = learning.evolve(
            spec(opt), src, tmp_path / "w.pt", tmp_path / "h.csv", tmp_path / "s.json"
        )
        h = pd.read_csv(tmp_path / "h.csv")
        assert list(h["generation"]) == [0, 1, 2, 3]
        assert h["best"].is_monotonic_decreasing  # the incumbent's recorded value
        fresh = h.dropna(subset=["fresh_mI"])
        assert list(fresh["generation"]) == [0, 3]
        assert rec["fresh_final_mI"] == fresh["fresh_mI"].iloc[-1]
        # each re-measurement with its interval, clustered by map, around it
        assert (fresh["fresh_ci_low"] <= fresh["fresh_mI"]).all()
        assert (fresh["fresh_mI"] <= fresh["fresh_ci_high"]).all()
        assert h.drop(fresh.index)[["fresh_ci_low", "fresh_ci_high"]].isna().all().all()
        # the saved network is the incumbent of the last generation
        final = load_weights(tmp_path / "w.pt")
        fit = learning._Fitness(final, World(**WORLD), 1, 2, 2, workers=1)
        assert fit(final.head()[None, :])[0] == pytest.approx(rec["recorded_best"])
    with pytest.raises(ParameterError, match="optimiser='cma'"):
        learning.evolve(
            spec("cma"), src, tmp_path / "w.pt", tmp_path / "h.csv", tmp_path / "s.json"
        )


def test_a_group_job_gives_every_network_the_bytes_of_a_job_of_its_own(tmp_path):
    """train.group is a schedule: the networks of one job (two types, one of them two
    seeds) come out of it, through their own artefacts, as the same weights files as one
    training each; the records are theirs."""
    from swarmcore.data import save_dataset
    from swarmcore.dataset import build_dataset
    from swarmcore.nets import TrainConfig
    from swarmcore.training import train

    data = build_dataset(3000, seed=21, workers=1)
    path = save_dataset(data, tmp_path / "data.npz", compress=False)
    recipe = {"max_steps": 40, "eval_every": 20, "sae_steps": 10, "batch": 100}
    names = ["ReLU_NoSAE/0", "SeLU_SAE/0", "ReLU_NoSAE/1"]
    spec = {"networks": names, "device": "cpu", **recipe}
    records = learning.train_group(spec, path, tmp_path / "networks.pt", tmp_path / "t.json")
    assert [r["network"] for r in records] == names
    assert not list(tmp_path.glob("checkpoint-*"))
    for name in names:
        net_type, _, seed = name.partition("/")
        one = {"network": name, "net_type": net_type, "seed": int(seed), **recipe}
        out = tmp_path / f"{net_type}-{seed}.pt"
        rec = learning.extract_network(one, tmp_path / "networks.pt", tmp_path / "t.json", out,
                                       tmp_path / f"{net_type}-{seed}.json")  # fmt: skip
        alone = train(data, TrainConfig(net_type=net_type, seed=int(seed), **recipe),
                      out=tmp_path / "alone.pt")  # fmt: skip
        assert out.read_bytes() == (tmp_path / "alone.pt").read_bytes(), name
        assert rec["validation_error"] == alone.validation_error and rec["network"] == name
        assert rec["ensemble"] == (2 if net_type == "ReLU_NoSAE" else 1)
    with pytest.raises(ParameterError, match="'SeLU_SAE/3' is not among"):
        learning.extract_network({"network": "SeLU_SAE/3"}, tmp_path / "networks.pt",
                                 tmp_path / "t.json", out, tmp_path / "x.json")  # fmt: skip


def test_a_networks_file_is_checked_as_a_weights_file_is(tmp_path):
    from swarmcore.errors import WeightsError
    from swarmcore.nets import load_networks, save_networks

    torch.manual_seed(0)
    w = Weights.from_network(FNN("relu"), np.zeros(30), np.ones(30))
    save_networks(tmp_path / "n.pt", {"ReLU_NoSAE/0": w, "ReLU_NoSAE/1": w})
    assert list(load_networks(tmp_path / "n.pt")) == ["ReLU_NoSAE/0", "ReLU_NoSAE/1"]
    flat = torch.load(tmp_path / "n.pt", weights_only=True)
    flat["ReLU_NoSAE/1/layers.2.weight"] = torch.zeros(3, 3)
    torch.save(flat, tmp_path / "bad.pt")
    with pytest.raises(WeightsError, match="network ReLU_NoSAE/1: tensor 'layers.2.weight' has"):
        load_networks(tmp_path / "bad.pt")
    with pytest.raises(ParameterError, match="is not '<type>/<seed>'"):
        save_networks(tmp_path / "x.pt", {"plain": w})
