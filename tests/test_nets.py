"""The network of Fig. 4 and its training (paper §4.2.2-4.2.3): shapes, init, Eq. 3, SAE,
determinism, kill-and-resume, weights files."""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

from swarmcore.data import Dataset, Samples, normalisation, save_dataset
from swarmcore.errors import ParameterError, WeightsError
from swarmcore.nets import (
    FNN,
    KEEP_PROB,
    LAYERS,
    Policy,
    TrainConfig,
    Weights,
    learning_rate,
    load_weights,
    save_weights,
    targets,
    wrap,
)
from swarmcore.training import stacked_linear, train, train_ensemble


def _toy_samples(n: int, seed: int) -> Samples:
    """A learnable target: heading and state are smooth functions of a few features."""
    g = np.random.default_rng(seed)
    x = g.normal(size=(n, 30)) * np.linspace(0.5, 20.0, 30) + np.linspace(-5.0, 5.0, 30)
    heading = wrap(np.pi * np.tanh(0.08 * x[:, 3] + 0.1 * x[:, 0]))
    state = np.clip(np.rint(x[:, 5] / 10.0), -1, 1)
    z16 = np.zeros(n, np.int16)
    return Samples(
        features=x.astype(np.float32), heading=heading.astype(np.float32),
        state=state.astype(np.int8), map=np.zeros(n, np.int32), run=np.zeros(n, np.int32),
        iteration=z16 + 1, robot=z16,
    )  # fmt: skip


@pytest.fixture(scope="module")
def toy() -> Dataset:
    tr, va, te = _toy_samples(6000, 1), _toy_samples(2000, 2), _toy_samples(2000, 3)
    mean, std = normalisation(tr.features)
    return Dataset(train=tr, validation=va, test=te, mean=mean, std=std, info={})


def _same(a: Weights, b: Weights) -> bool:
    return all(
        np.array_equal(wa, wb) and np.array_equal(ba, bb)
        for (wa, ba), (wb, bb) in zip(a.layers, b.layers, strict=True)
    )


def test_network_shapes_and_types():
    for act in ("relu", "selu"):
        net = FNN(act)
        shapes = [tuple(lin.weight.shape) for lin in net.layers]
        assert shapes == [(128, 30), (256, 128), (256, 256), (128, 256), (2, 128)]
        assert net(torch.zeros(7, 30)).shape == (7, 2)
        assert net.dropout.keep == KEEP_PROB[act]
    assert isinstance(FNN("selu").act, torch.nn.SELU) and isinstance(FNN("relu").act, torch.nn.ReLU)
    assert KEEP_PROB == {"relu": 0.98, "selu": 0.97}
    assert LAYERS == (30, 128, 256, 256, 128, 2)


def test_initial_weights_have_variance_one_over_fan_in():
    torch.manual_seed(0)
    nets = [FNN("relu") for _ in range(8)]
    for k, fan_in in enumerate(LAYERS[:-1]):
        w = torch.cat([n.layers[k].weight.detach().flatten() for n in nets]).double()
        m = w.numel()
        # the sample variance of m normal values has relative standard error sqrt(2 / m)
        assert abs(float(w.var()) * fan_in - 1.0) < 5 * math.sqrt(2.0 / m)
        assert abs(float(w.mean())) < 5 / math.sqrt(fan_in * m)
        assert all(float(n.layers[k].bias.detach().abs().max()) == 0.0 for n in nets)


def test_dropout_keeps_the_requested_share():
    net = FNN("selu")
    net.dropout.rng = np.random.default_rng(0)
    x = torch.ones(400, 1000)
    y = net.dropout(x)
    assert abs(float((y > 0).float().mean()) - 0.97) < 0.002
    assert float(y.max()) == pytest.approx(1 / 0.97)
    net.eval()
    assert torch.equal(net.dropout(x), x)


def test_learning_rate_follows_eq_3():
    assert learning_rate(0) == pytest.approx(3e-3)
    assert learning_rate(100_000) == pytest.approx(1e-6 + (3e-3 - 1e-6) / math.e)
    assert learning_rate(300_000) == pytest.approx(1e-6 + (3e-3 - 1e-6) * math.exp(-3))
    assert learning_rate(10**7) == pytest.approx(1e-6)
    assert learning_rate(50, lr_max=1.0, lr_min=0.0, decay=50) == pytest.approx(1 / math.e)


def test_short_training_lowers_validation_mse(toy):
    untrained = train(toy, TrainConfig(max_steps=1, eval_every=1))
    trained = train(toy, TrainConfig(max_steps=150, eval_every=50))
    assert trained.validation_error < 0.5 * untrained.validation_error
    # better than the best constant, too: the targets' variance
    assert trained.validation_error < 0.5 * float(targets(toy.validation).var(axis=0).mean())
    assert trained.best_step in (50, 100, 150)
    assert [s for s, _ in trained.history] == [50, 100, 150]
    assert trained.validation_error == pytest.approx(min(e for _, e in trained.history))
    assert trained.test_error < 0.5 * untrained.test_error
    assert set(trained.per_output) == {"train", "validation", "test"}


def test_sae_pretraining_lowers_reconstruction_error(toy):
    res = train(toy, TrainConfig(net_type="SeLU_SAE", max_steps=10, eval_every=10, sae_steps=100))
    assert [e["layer"] for e in res.sae] == [0, 1, 2, 3]
    for e in res.sae:
        assert e["after"] < 0.5 * e["before"], e
    assert res.steps == 4 * 100 + 10


def test_training_is_deterministic(toy, tmp_path):
    cfg = TrainConfig(net_type="ReLU_NoSAE", seed=5, max_steps=60, eval_every=20)
    a = train(toy, cfg, out=tmp_path / "a.pt")
    b = train(toy, cfg, out=tmp_path / "b.pt")
    c = train(toy, TrainConfig(seed=6, max_steps=60, eval_every=20), out=tmp_path / "c.pt")
    wa, wb, wc = (load_weights(tmp_path / f"{k}.pt") for k in "abc")
    assert _same(wa, wb) and a.history == b.history
    assert not _same(wa, wc) and a.history != c.history


def _is_flushed() -> bool:
    """Whether this thread treats a float32 denormal as zero (DAZ)."""
    return float(torch.tensor([1e-39], dtype=torch.float32)[0] * 1.0) == 0.0


def test_training_runs_flushed_and_restores_ieee_arithmetic(toy):
    seen = []
    train(
        toy, TrainConfig(max_steps=3, eval_every=3), callback=lambda *_: seen.append(_is_flushed())
    )
    assert seen == [True, True, True]
    assert not _is_flushed()


def test_the_policy_flushes_denormals_and_restores_ieee_arithmetic():
    """A chain of products whose first gives a denormal (1e-30 * 1e-10): flushed to zero, so
    the output is 0 where IEEE arithmetic gives 1e-40 * 1e30 = 1e-10; afterwards the thread
    is IEEE again (the simulator's numba kernels run in the same thread)."""
    net = FNN("relu")
    with torch.no_grad():
        for lin in net.layers:
            lin.weight.zero_()
            lin.bias.zero_()
        net.layers[0].weight[0, 0] = 1e-30
        for lin in net.layers[1:-1]:
            lin.weight[0, 0] = 1.0
        net.layers[-1].weight[0, 0] = 1e30
    policy = Policy(Weights.from_network(net, np.zeros(30), np.ones(30)))
    x = torch.zeros(4, 30)
    x[:, 0] = 1e-10
    assert not _is_flushed()
    assert torch.equal(policy.forward(x), torch.zeros(4, 2))
    assert not _is_flushed()
    with torch.no_grad():  # the same chain in IEEE arithmetic
        ieee = net.eval()(x)[:, 0]
    assert torch.all(ieee > 0.5e-10)


class _Kill(Exception):
    pass


@pytest.mark.parametrize(
    ("net_type", "kill_phase", "kill_step"),
    [("ReLU_NoSAE", "supervised", 47), ("SeLU_SAE", "sae2", 13), ("SeLU_SAE", "supervised", 30)],
)
def test_kill_and_resume_gives_identical_weights(
    toy, tmp_path, net_type, kill_phase, kill_step, caplog
):
    cfg = TrainConfig(net_type=net_type, seed=2, max_steps=60, eval_every=20, sae_steps=20)
    ref = train(toy, cfg, out=tmp_path / "ref.pt")

    def kill(phase: str, step: int) -> None:
        if phase == kill_phase and step == kill_step:
            raise _Kill

    ck = tmp_path / "ck.pt"
    with pytest.raises(_Kill):
        train(toy, cfg, out=tmp_path / "res.pt", checkpoint=ck, callback=kill)
    assert ck.exists() and not (tmp_path / "res.pt").exists()
    with caplog.at_level("INFO", logger="swarmcore.training"):
        res = train(toy, cfg, out=tmp_path / "res.pt", checkpoint=ck)
    # the last checkpoint before the kill: the step eval_every divides
    step = kill_step - kill_step % cfg.eval_every
    assert f"resumed from {ck}: {kill_phase}, step {step} " in caplog.text
    assert _same(load_weights(tmp_path / "ref.pt"), load_weights(tmp_path / "res.pt"))
    assert res.history == ref.history and res.sae == ref.sae
    assert res.validation_error == ref.validation_error and res.steps == ref.steps


def test_sigkilled_training_resumes_from_its_checkpoint(toy, tmp_path):
    """A real kill -9 at an arbitrary moment after the first checkpoint, then a resume.

    The killed run sleeps 20 ms per step (which changes nothing in its results) so that the
    kill lands mid-run even on a loaded machine."""
    data = save_dataset(toy, tmp_path / "toy.npz", compress=False)
    cfg = dict(seed=4, max_steps=150, eval_every=10)
    ck, out = tmp_path / "ck.pt", tmp_path / "killed.pt"
    code = (
        "from swarmcore.data import load_dataset\n"
        "from swarmcore.nets import TrainConfig\n"
        "from swarmcore.training import train\n"
        "import time\n"
        f"train(load_dataset({str(data)!r}), TrainConfig(**{cfg!r}), out={str(out)!r}, "
        f"checkpoint={str(ck)!r}, callback=lambda phase, step: time.sleep(0.02))\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code], env={**os.environ, "OMP_NUM_THREADS": "1"}
    )
    try:
        deadline = time.monotonic() + 60
        while not ck.exists() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
        time.sleep(0.5)  # ~20 steps later: between two checkpoints, with luck mid-write
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    assert ck.exists() and not out.exists(), "the run ended before it could be killed"
    train(toy, TrainConfig(**cfg), out=out, checkpoint=ck)
    train(toy, TrainConfig(**cfg), out=tmp_path / "ref.pt")
    assert _same(load_weights(out), load_weights(tmp_path / "ref.pt"))


@pytest.mark.parametrize("net_type", ["ReLU_NoSAE", "SeLU_SAE"])
def test_an_ensemble_trains_each_network_as_it_is_trained_alone(toy, tmp_path, net_type):
    """The batched trainer's contract: network k of an ensemble ends bitwise where the same
    config trained alone ends (weights, errors, history, SAE record). Wrapped errors with the
    heading bound and patience on, so that every branch of the step runs; 5 networks, so the
    stacked tensors' sizes are not those of one network's (Adam's kernel treats a tensor's
    last elements apart)."""
    kw = dict(
        net_type=net_type, max_steps=50, eval_every=10, sae_steps=15, lr_decay=20,
        heading_error="wrapped", heading_frame="velocity", patience=1, lr_max=0.1,
    )  # fmt: skip
    configs = [TrainConfig(seed=s, **kw) for s in (3, 0, 7, 1, 2)]
    outs = [tmp_path / f"ens{c.seed}.pt" for c in configs]
    together = train_ensemble(toy, configs, outs=outs)
    for c, out, res in zip(configs, outs, together, strict=True):
        alone = train(toy, c, out=tmp_path / f"alone{c.seed}.pt")
        assert _same(load_weights(out), load_weights(tmp_path / f"alone{c.seed}.pt")), c.seed
        assert res.history == alone.history and res.sae == alone.sae
        assert res.per_output == alone.per_output and res.best_step == alone.best_step
        assert res.ensemble == 5 and alone.ensemble == 1
    # the networks differ from each other (each its own streams); patience stopped some early
    assert len({load_weights(o).layers[0][0].tobytes() for o in outs}) == 5
    assert any(len(r.history) < 5 for r in together)


def test_a_stacked_layer_is_each_networks_layer_to_the_last_bit():
    g = torch.Generator().manual_seed(0)
    layers = [torch.nn.Linear(30, 128) for _ in range(3)]
    x = torch.randn(3, 500, 30, generator=g)
    gy = torch.randn(3, 500, 128, generator=g)
    out = stacked_linear(layers, x)
    out.backward(gy)
    grads = [(lin.weight.grad.clone(), lin.bias.grad.clone()) for lin in layers]
    for k, lin in enumerate(layers):
        lin.zero_grad()
        y = torch.nn.functional.linear(x[k], lin.weight, lin.bias)
        y.backward(gy[k])
        assert torch.equal(y, out[k])
        assert torch.equal(lin.weight.grad, grads[k][0]) and torch.equal(lin.bias.grad, grads[k][1])


@pytest.mark.parametrize(("kill_phase", "kill_step"), [("sae1", 7), ("supervised", 25)])
def test_a_killed_ensemble_resumes_to_the_uninterrupted_weights(
    toy, tmp_path, kill_phase, kill_step
):
    configs = [
        TrainConfig(net_type="ReLU_SAE", seed=s, max_steps=40, eval_every=10, sae_steps=10)
        for s in (4, 5, 6)
    ]
    ref = train_ensemble(toy, configs, outs=[tmp_path / f"ref{c.seed}.pt" for c in configs])

    def kill(phase: str, step: int) -> None:
        if phase == kill_phase and step == kill_step:
            raise _Kill

    ck, outs = tmp_path / "ck.pt", [tmp_path / f"res{c.seed}.pt" for c in configs]
    with pytest.raises(_Kill):
        train_ensemble(toy, configs, outs=outs, checkpoint=ck, callback=kill)
    assert ck.exists() and not any(o.exists() for o in outs)
    res = train_ensemble(toy, configs, outs=outs, checkpoint=ck)
    for c, a, b in zip(configs, ref, res, strict=True):
        assert _same(
            load_weights(tmp_path / f"ref{c.seed}.pt"), load_weights(tmp_path / f"res{c.seed}.pt")
        )
        assert a.history == b.history and a.sae == b.sae
    with pytest.raises(WeightsError, match="3 networks, not 2"):
        train_ensemble(toy, configs[:2], checkpoint=ck)


@pytest.mark.parametrize(
    ("configs", "message"),
    [
        ([TrainConfig(seed=1), TrainConfig(seed=1)], "distinct seeds"),
        ([TrainConfig(seed=1), TrainConfig(seed=2, batch=100)], "differ in batch"),
        ([TrainConfig(), TrainConfig(net_type="SeLU_NoSAE", seed=1)], "differ in net_type"),
        ([], "no networks"),
    ],
)
def test_an_ensemble_of_unlike_networks_is_refused(toy, configs, message):
    with pytest.raises(ParameterError, match=message):
        train_ensemble(toy, configs)


def test_a_checkpoint_of_another_config_is_refused(toy, tmp_path):
    ck = tmp_path / "ck.pt"
    train(toy, TrainConfig(max_steps=20, eval_every=10), checkpoint=ck)
    with pytest.raises(WeightsError, match="another seed"):
        train(toy, TrainConfig(seed=9, max_steps=20, eval_every=10), checkpoint=ck)


def test_weights_round_trip_without_pickle(toy, tmp_path):
    net = FNN("selu").eval()
    w = Weights.from_network(net, toy.mean, toy.std)
    path = save_weights(tmp_path / "w.pt", w)
    raw = torch.load(path, weights_only=True)  # plain tensors only
    assert all(isinstance(v, torch.Tensor) for v in raw.values())
    back = load_weights(path)
    assert back.activation == "selu" and _same(w, back)
    assert np.array_equal(back.mean, toy.mean) and np.array_equal(back.std, toy.std)
    x = torch.randn(5, 30)
    assert torch.equal(back.network()(x), net(x))
    # the bytes depend on the weights only, not on the file's (or its temporary file's) name
    other = save_weights(tmp_path / "sub" / "other_name.pt", w)
    assert other.read_bytes() == path.read_bytes()


def test_bad_weights_files_give_one_clear_line(tmp_path):
    good = save_weights(
        tmp_path / "good.pt", Weights.from_network(FNN(), np.zeros(30), np.ones(30))
    )
    cases = {}
    cases["missing.pt"] = "no such file"
    trunc = tmp_path / "truncated.pt"
    trunc.write_bytes(good.read_bytes()[:2000])
    cases["truncated.pt"] = "not a readable torch file"
    (tmp_path / "text.pt").write_text("hello\n")
    cases["text.pt"] = "not a readable torch file"
    tensors = torch.load(good, weights_only=True)
    shape = dict(tensors)
    shape["layers.2.weight"] = torch.zeros(128, 256)
    torch.save(shape, tmp_path / "shape.pt")
    cases["shape.pt"] = r"'layers.2.weight' has shape \[128, 256\].*needs \[256, 256\]"
    gone = {k: v for k, v in tensors.items() if k != "input_std"}
    torch.save(gone, tmp_path / "gone.pt")
    cases["gone.pt"] = "'input_std' is missing"
    torch.save([1, 2], tmp_path / "list.pt")
    cases["list.pt"] = "not a dict"
    nan = dict(tensors)
    nan["layers.0.bias"] = torch.full((128,), float("nan"))
    torch.save(nan, tmp_path / "nan.pt")
    cases["nan.pt"] = "NaN"
    frame = dict(tensors)
    frame["heading_frame"] = torch.tensor(7)
    torch.save(frame, tmp_path / "frame.pt")
    cases["frame.pt"] = "heading frame code 7 is not known"
    for name, pattern in cases.items():
        path = tmp_path / name
        with pytest.raises(WeightsError) as info:
            load_weights(path)
        msg = str(info.value)
        assert "\n" not in msg and str(path) in msg, msg
        assert re.search(pattern, msg), msg


def test_head_vector_is_the_output_layer():
    w = Weights.from_network(FNN(), np.zeros(30), np.ones(30))
    v = w.head()
    assert v.shape == (258,)
    assert np.array_equal(v[:256].reshape(2, 128), w.layers[-1][0])
    moved = w.with_head(v + 1.0)
    assert np.allclose(moved.head(), v + 1.0) and np.array_equal(w.head(), v)
    assert _same(Weights(w.activation, w.layers[:-1] + [moved.layers[-1]], w.mean, w.std), moved)
    with pytest.raises(ValueError, match="258"):
        w.with_head(np.zeros(10))


def test_wrapped_heading_error_is_the_angular_difference():
    from swarmcore.training import _difference

    pred = torch.tensor([[0.99, 0.2], [-0.5, 0.0]])
    y = torch.tensor([[-0.99, 0.0], [0.5, 1.0]])  # headings / pi: 0.99 pi vs -0.99 pi
    plain = _difference(pred, y, None)
    wrapped = _difference(pred, y, 2.0)
    assert torch.allclose(plain, torch.tensor([[1.98, 0.2], [-1.0, -1.0]]))
    assert torch.allclose(wrapped, torch.tensor([[-0.02, 0.2], [-1.0, -1.0]]), atol=1e-6)
    with pytest.raises(ValueError, match="heading_error"):
        TrainConfig(heading_error="circular")


def test_learning_rate_with_the_decay_scaled_to_the_budget():
    # The default scale's recipe: lr_decay = max_steps / 8 (30k steps -> 3750).
    assert learning_rate(0, decay=3750) == pytest.approx(3e-3)
    assert learning_rate(3750, decay=3750) == pytest.approx(1e-6 + 2.999e-3 / math.e)
    assert learning_rate(15_000, decay=3750) == pytest.approx(1e-6 + 2.999e-3 * math.exp(-4))
    assert learning_rate(30_000, decay=3750) == pytest.approx(2.006052e-6, rel=1e-6)
    # the paper's decay stays near lr_max over such a budget
    assert learning_rate(30_000) == pytest.approx(2.22271e-3, rel=1e-5)


def test_training_follows_the_configured_decay(toy, tmp_path):
    # lr_min 0 and a vanishing decay: only the first step (count 0, lr = lr_max) moves the
    # weights, so 1 step and 25 steps end on the same network; with the paper's decay not.
    frozen = dict(lr_min=0.0, lr_decay=1e-9, eval_every=1000)
    train(toy, TrainConfig(max_steps=1, **frozen), out=tmp_path / "one.pt")
    train(toy, TrainConfig(max_steps=25, **frozen), out=tmp_path / "many.pt")
    train(toy, TrainConfig(max_steps=25, eval_every=1000), out=tmp_path / "paper.pt")
    one, many, paper = (load_weights(tmp_path / f"{k}.pt") for k in ("one", "many", "paper"))
    assert _same(one, many)
    assert not _same(one, paper)


def test_wrapped_heading_error_in_radians():
    from swarmcore.training import _difference

    pred = torch.tensor([[3.0, 0.0], [-3.1, 1.0], [0.5, -1.0], [math.pi, 0.0]])
    y = torch.tensor([[-3.0, 0.0], [3.1, 0.0], [0.2, -1.0], [-math.pi, 0.0]])
    d = _difference(pred, y, 2.0 * math.pi)  # heading_scale 1: the period is 2 pi
    want = [[6.0 - 2 * math.pi, 0.0], [2 * math.pi - 6.2, 1.0], [0.3, 0.0], [0.0, 0.0]]
    assert torch.allclose(d, torch.tensor(want), atol=1e-5)


@pytest.mark.parametrize("frame", ["absolute", "velocity"])
def test_wrapped_errors_match_the_policy_headings(toy, tmp_path, frame):
    """The reported heading error with heading_error="wrapped" is the angular error of the
    decisions the mlp strategy takes (Policy decodes the frame and wraps into (-pi, pi])."""
    from swarmcore.nets import Policy

    res = train(
        toy, TrainConfig(max_steps=30, eval_every=10, heading_error="wrapped", heading_frame=frame),
        out=tmp_path / "w.pt",
    )  # fmt: skip
    assert load_weights(tmp_path / "w.pt").heading_frame == frame
    heading, _ = Policy(load_weights(tmp_path / "w.pt")).decide(
        toy.validation.features.astype(np.float64)
    )
    d = np.angle(np.exp(1j * (heading - toy.validation.heading.astype(np.float64))))
    want = float(np.mean((d / np.pi) ** 2))
    assert res.per_output["validation"][0] == pytest.approx(want, rel=1e-4)
    assert res.errors_radians["validation"] == pytest.approx(
        (res.per_output["validation"][0] * np.pi**2 + res.per_output["validation"][1]) / 2
    )


def test_the_wrapped_error_holds_the_heading_output_in_its_period(toy, tmp_path, monkeypatch):
    """Without the branch penalty a SELU network drifts across periods and never learns the
    heading (its error that of a uniform guess, 1/3); with it the output stays within [-4, 4]."""
    import swarmcore.training as training

    def heading_outputs(path):
        net = load_weights(path).network().eval()
        x = (toy.validation.features - toy.mean) / toy.std
        with torch.no_grad():
            return net(torch.from_numpy(x.astype(np.float32)))[:, 0].numpy()

    cfg = TrainConfig(net_type="SeLU_NoSAE", max_steps=800, eval_every=100, heading_error="wrapped")
    held = train(toy, cfg, out=tmp_path / "held.pt")
    monkeypatch.setattr(training, "_branch_penalty", lambda pred, period, bound: 0.0)
    free = train(toy, cfg, out=tmp_path / "free.pt")
    assert held.per_output["validation"][0] < 0.02
    assert free.per_output["validation"][0] > 0.2
    assert np.abs(heading_outputs(tmp_path / "held.pt")).max() < 4.1
    assert np.abs(heading_outputs(tmp_path / "free.pt")).max() > 10.0


def test_only_the_selu_networks_have_the_bound(toy, monkeypatch):
    import swarmcore.training as training

    seen: dict[str, set] = {}
    real = training._branch_penalty
    net_type = {"now": ""}

    def spy(pred, period, bound):
        seen.setdefault(net_type["now"], set()).add(bound)
        return real(pred, period, bound)

    monkeypatch.setattr(training, "_branch_penalty", spy)
    for t in ("ReLU_NoSAE", "SeLU_NoSAE"):
        net_type["now"] = t
        train(toy, TrainConfig(net_type=t, max_steps=3, eval_every=3, heading_error="wrapped"))
    assert seen == {"ReLU_NoSAE": {None}, "SeLU_NoSAE": {2.0}}
    pred = torch.tensor([[4.5, 0.0], [-3.0, 1.0], [-5.0, 0.0]])
    assert real(pred, 2.0, None) == 0.0 and real(pred, None, 2.0) == 0.0
    assert float(real(pred, 2.0, 2.0)) == pytest.approx((0.5**2 + 0.0 + 1.0**2) / 3)


def _features(vx: list[float], vy: list[float]) -> np.ndarray:
    f = np.zeros((len(vx), 30), np.float32)
    f[:, 2], f[:, 3] = vx, vy
    return f


def test_the_velocity_frame_makes_the_heading_a_turn():
    """Hand-worked: the heading target is the turn from the last displacement, wrapped, and
    +x is the reference of a robot that did not move."""
    f = _features([1.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, -2.0])
    heading = np.array([np.pi / 2, -3.0, 1.0, np.pi], np.float32)
    z = np.zeros(4, np.int16)
    s = Samples(f, heading, np.array([-1, 1, 0, -1], np.int8), z.astype(np.int32),
                z.astype(np.int32), z + 1, z)  # fmt: skip
    want_turn = [np.pi / 4, np.pi - 3.0, 1.0, -np.pi / 2]  # -3 from pi: +0.14; pi from -pi/2
    y = targets(s, np.pi, "velocity")
    assert np.allclose(y[:, 0] * np.pi, want_turn, atol=1e-6)
    assert np.array_equal(y[:, 1], [-1, 1, 0, -1])
    assert np.allclose(targets(s, np.pi)[:, 0] * np.pi, heading, atol=1e-6)  # absolute


def test_the_policy_decodes_the_velocity_frame(tmp_path):
    """A network whose outputs are constant (turn 0.25 pi, state 0.9) heads 45 degrees left
    of each robot's last displacement, or at 45 degrees when it did not move; the frame
    survives the weights file, and a file without it (written before) reads as absolute."""
    from swarmcore.nets import Policy

    w = Weights.from_network(FNN(), np.zeros(30), np.ones(30))
    *hidden, (wo, bo) = w.layers
    w.layers = [*hidden, (np.zeros_like(wo), np.array([0.25, 0.9], np.float32))]
    w.heading_frame = "velocity"
    back = load_weights(save_weights(tmp_path / "v.pt", w))
    assert back.heading_frame == "velocity"
    f = _features([0.0, -3.0, 0.0], [2.0, 0.0, 0.0]).astype(np.float64)
    heading, state = Policy(back).decide(f)
    assert np.allclose(heading, [0.75 * np.pi, -0.75 * np.pi, 0.25 * np.pi])
    assert np.array_equal(state, [1, 1, 1])
    old = {k: v for k, v in torch.load(tmp_path / "v.pt", weights_only=True).items()
           if k != "heading_frame"}  # fmt: skip
    torch.save(old, tmp_path / "old.pt")
    assert load_weights(tmp_path / "old.pt").heading_frame == "absolute"
    heading, _ = Policy(load_weights(tmp_path / "old.pt")).decide(f)
    assert np.allclose(heading, 0.25 * np.pi)
    with pytest.raises(ValueError, match="heading_frame='map'.*absolute, velocity"):
        TrainConfig(heading_frame="map")


@pytest.mark.parametrize("activation", ["relu", "selu"])
def test_error_pass_equals_the_module_in_eval_mode(activation):
    from swarmcore.training import _difference, _mse

    torch.manual_seed(3)
    net = FNN(activation)
    with torch.no_grad():  # biases away from 0, so that a missing one shows
        for lin in net.layers:
            lin.bias.normal_(0.0, 0.3)
    x = torch.randn(1001, LAYERS[0])
    y = torch.randn(1001, 2)
    net.train()
    got = _mse(net, x, y, 2.0 * math.pi, rows=256)  # chunks of 256 and a last one of 233
    assert net.training  # the pass leaves the module's mode alone
    with torch.no_grad():
        want = (_difference(net.eval()(x), y, 2.0 * math.pi).double() ** 2).mean(dim=0)
    assert got.dtype == torch.float64 and got.shape == (2,)
    np.testing.assert_allclose(got.numpy(), want.numpy(), rtol=1e-12)


def test_an_unknown_or_absent_device_is_refused_in_one_line(toy):
    with pytest.raises(ParameterError, match=r"device='tpu' is not known \(allowed: cpu, cuda\)"):
        TrainConfig(device="tpu")
    if torch.cuda.is_available():
        pytest.skip("this machine has a GPU")
    with pytest.raises(ParameterError, match="sees no CUDA device"):
        train(toy, TrainConfig(max_steps=2, eval_every=1, device="cuda"))
    with pytest.raises(ParameterError, match="sees no GPU"):
        Policy(Weights.from_network(FNN("relu"), toy.mean, toy.std), device="cuda")
