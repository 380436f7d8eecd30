"""The ``mlp`` strategy: a network trained briefly on PFSMS data drives the swarm."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest
import torch

import swarmcore
from swarmcore import cli
from swarmcore.dataset import build_dataset
from swarmcore.errors import WeightsError
from swarmcore.nets import FNN, Policy, TrainConfig, Weights, load_weights
from swarmcore.strategies import REGISTRY, make, names
from swarmcore.training import train


@pytest.fixture(scope="module")
def weights_file(tmp_path_factory):
    data = build_dataset(8_000, seed=21, workers=2)
    path = tmp_path_factory.mktemp("mlp") / "net.pt"
    train(data, TrainConfig(max_steps=800, eval_every=400, seed=1), out=path)
    return path


def test_mlp_is_registered_once():
    assert REGISTRY["mlp"].name == "mlp"
    assert names().count("mlp") == 1 and names() == sorted(set(names()))


def test_policy_rows_do_not_depend_on_the_batch(weights_file):
    policy = Policy(load_weights(weights_file), chunk=512)
    w = load_weights(weights_file)
    x = torch.from_numpy(
        (np.random.default_rng(0).normal(size=(3001, 30)) * w.std + w.mean).astype(np.float32)
    )
    whole = policy.forward(x)
    parts, start = [], 0
    for n in (1, 2, 7, 511, 512, 513, 1, 1400, 54):
        parts.append(policy.forward(x[start : start + n]))
        start += n
    assert start == len(x)
    assert torch.equal(torch.cat(parts), whole)
    # and it is the network of Fig. 4 on Eq. 2's normalised inputs
    net = w.network()
    ref = net((x - torch.from_numpy(w.mean)) / torch.from_numpy(w.std))
    assert torch.allclose(whole, ref.detach(), atol=1e-4, rtol=1e-4)


def test_decisions_are_wrapped_and_rounded():
    net = FNN("relu")
    with torch.no_grad():
        net.layers[-1].weight.zero_()
        net.layers[-1].bias.copy_(torch.tensor([1.5, 0.6]))  # heading 1.5 pi, state 0.6
    w = Weights.from_network(net, np.zeros(30), np.ones(30))
    heading, state = Policy(w).decide(np.zeros((3, 30)))
    assert np.allclose(heading, -0.5 * np.pi) and np.all(state == 1)
    for bias, want in ((-0.49, 0), (-0.51, -1), (-7.0, -1), (0.49, 0), (3.0, 1)):
        w.layers[-1][1][1] = bias
        assert Policy(w).decide(np.zeros((1, 30)))[1][0] == want
    w.layers[-1][1][0] = -1.0  # heading exactly -pi is reported as +pi
    assert Policy(w).decide(np.zeros((1, 30)))[0][0] == pytest.approx(np.pi)


def test_mlp_runs_episodes_to_the_end_and_workers_do_not_matter(weights_file):
    # two targets: a network this brief collects them; ten would take it thousands of steps
    kw = dict(weights=weights_file, targets=2, maps=2, runs_per_map=2, max_iters=3000, seed=4)
    one = swarmcore.simulate("mlp", workers=1, **kw)
    two = swarmcore.simulate("mlp", workers=2, **kw)
    assert np.array_equal(one.iterations, two.iterations)
    assert np.array_equal(one.censored, two.censored)
    assert one.censored.sum() <= 1
    assert np.all(one.iterations[~one.censored] < 3000)
    assert np.all(one.iterations[one.censored] == 3000)


def test_the_strategy_pickles_without_torch_objects(weights_file):
    s = make("mlp", weights=weights_file)
    s.policy()
    clone = pickle.loads(pickle.dumps(s))
    assert clone._policy is None
    assert np.array_equal(clone.weights.layers[0][0], s.weights.layers[0][0])


def test_cli_simulate_with_weights(weights_file, capsys):
    argv = ["simulate", "--strategy", "rns", "--weights", str(weights_file), "--maps", "2",
            "--runs-per-map", "1", "--targets", "3", "--workers", "2"]  # fmt: skip
    assert cli.main(argv) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["strategy"] == "rns" and out["episodes"] == 2


def test_cli_bad_weights_is_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"PK\x03\x04 truncated")
    for path in (bad, tmp_path / "missing.pt"):
        argv = ["simulate", "--strategy", "rns", "--weights", str(path), "--maps", "1"]
        assert cli.main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert "\n" not in err and str(path) in err and err.startswith("swarmcore: error:")
    with pytest.raises(WeightsError):
        make("mlp", weights=bad)
    with pytest.raises(swarmcore.ParameterError, match="weights is required"):
        make("mlp")
