"""The batched trainer against one training per network, and where a step's time goes
(§4.2.3's step: batch 500, Fig. 4's network, Adam).

Without ``--breakdown``: for K = 1, 2, 4, 8, 10 (``--k``), K networks of one type trained as
one ensemble (:func:`swarmcore.training.train_ensemble`) against the same K networks trained one
after another (:func:`swarmcore.training.train`), in the same run, on one thread: the training
loop's time per step of each network (its ``ms_per_step``, without the set-up both pay once
per call), the samples per second, and their ratio (the ensemble's weights are
bitwise those of the one-by-one trainings, so this is the whole difference). Best of
``--repeats``.

With ``--threads 1 2``: one network trained on each torch thread count, its time per step and
whether its weights are bitwise the first count's (the dagger stage's ``dagger.threads``).

With ``--breakdown``: how far our step is from what the machine can do for the same
arithmetic, in one run on one thread (as a training job runs):

* ``train``: :func:`swarmcore.training.train` itself, supervised steps only, with its validation
  pass every ``eval_every`` steps and its checkpoints (``ms_per_step`` of its result);
* ``validation``: one validation pass (the whole split) on its own, and what it adds per step;
* ``bare``: forward with the dropout masks, plain MSE, backward, fused Adam, nothing else;
* ``gemm``: the same step's matrix products alone on pre-allocated tensors (each layer's
  forward product and the backward's two, grad input and grad weight, skipped for the
  first layer's input) — the step's arithmetic at the rate of this machine's sgemm;
* ``bf16``: ``bare`` under ``torch.autocast(bfloat16)``, for information (no stage uses it).

Without ``--data`` the splits are random features of the default data set's sizes (the
step's cost does not depend on the values; the validation pass depends on the split's size).

    .venv/bin/python benchmarks/bench_train.py [--k 1 2 4 8 10] [--steps 300] [--repeats 2]
    .venv/bin/python benchmarks/bench_train.py --breakdown [--data dataset.npz] [--steps 1500]
    .venv/bin/python benchmarks/bench_train.py --threads 1 2 [--data dataset.npz] [--steps 1500]

A measurement, not a test.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

from swarmcore.data import Dataset, Samples, load_dataset
from swarmcore.nets import FNN, LAYERS, flush_denormals
from swarmcore.recipe import TrainConfig
from swarmcore.training import _mse, train, train_ensemble

BATCH = TrainConfig().batch
SIZES = {"train": 962_959, "validation": 300_427, "test": 2_000}  # the default data set's


def synthetic() -> Dataset:
    rng = np.random.default_rng(0)

    def split(n: int) -> Samples:
        z = np.zeros(n, np.int32)
        return Samples(
            features=rng.standard_normal((n, LAYERS[0]), dtype=np.float32),
            heading=rng.uniform(-np.pi, np.pi, n).astype(np.float32),
            state=rng.integers(-1, 2, n).astype(np.int8),
            map=z, run=z, iteration=z.astype(np.int16) + 1, robot=z.astype(np.int16),
        )  # fmt: skip

    s = {k: split(n) for k, n in SIZES.items()}
    ones = np.ones(LAYERS[0], np.float32)
    return Dataset(**s, mean=0 * ones, std=ones, info={"synthetic": True})


def best_of(fn, repeats: int, steps: int) -> float:  # noqa: ANN001
    """Milliseconds per call of ``fn``, best of ``repeats`` runs of ``steps`` calls."""
    for _ in range(min(steps, 100)):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            fn()
        times.append(time.perf_counter() - t0)
    return 1000.0 * min(times) / steps


def bare_step(activation: str, x: torch.Tensor, y: torch.Tensor, low: bool):  # noqa: ANN201
    net = FNN(activation)
    net.dropout.rng = np.random.Generator(np.random.PCG64(1))
    opt = torch.optim.Adam(net.parameters(), lr=1e-4, fused=True)
    gen = torch.Generator().manual_seed(2)

    def step() -> None:
        idx = torch.randint(x.shape[0], (BATCH,), generator=gen)
        xb, yb = x.index_select(0, idx), y.index_select(0, idx)
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=low):
            pred = net(xb)
        loss = ((pred.float() - yb) ** 2).mean()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    return step


def gemm_step():  # noqa: ANN201
    pairs = list(zip(LAYERS[:-1], LAYERS[1:], strict=True))
    acts = [torch.randn(BATCH, n) for n in LAYERS]
    ws = [torch.randn(a, b) for a, b in pairs]
    gw = [torch.empty(a, b) for a, b in pairs]
    gx = [torch.empty(BATCH, a) for a, _ in pairs]

    def step() -> None:
        for k, w in enumerate(ws):
            torch.mm(acts[k], w, out=acts[k + 1])
        for k in reversed(range(len(ws))):
            torch.mm(acts[k].T, acts[k + 1], out=gw[k])
            if k > 0:
                torch.mm(acts[k + 1], ws[k].T, out=gx[k])

    flops = 2 * BATCH * sum(a * b for a, b in pairs) * 3 - 2 * BATCH * LAYERS[0] * LAYERS[1]
    return step, flops


def ensembles(data: Dataset, args: argparse.Namespace) -> None:
    """The K sweep: one line of JSON per K."""
    kw = dict(
        net_type=args.net_type, max_steps=args.steps, eval_every=args.steps, sae_steps=0,
        lr_decay=args.steps / 4, heading_error="wrapped", heading_frame="velocity",
    )  # fmt: skip
    for k in args.k:
        configs = [TrainConfig(seed=s, **kw) for s in range(k)]
        batched, alone = [], []
        for _ in range(args.repeats):
            # the training loop's own time per step (TrainResult.ms_per_step), without the
            # set-up that both pay once per call (normalising the splits)
            batched.append(train_ensemble(data, configs)[0].ms_per_step / k)
            alone.append(sum(train(data, c).ms_per_step for c in configs) / k)
        b_ms, a_ms = min(batched), min(alone)  # per network and step
        print(json.dumps({
            "K": k, "steps": args.steps, "batch": BATCH,
            "ensemble_ms_per_network_step": round(b_ms, 3),
            "one_by_one_ms_per_network_step": round(a_ms, 3),
            "ensemble_samples_per_s": round(BATCH / b_ms * 1000.0),
            "one_by_one_samples_per_s": round(BATCH / a_ms * 1000.0),
            "speedup": round(a_ms / b_ms, 3),
        }), flush=True)  # fmt: skip


def thread_counts(data: Dataset, args: argparse.Namespace) -> None:
    """One network trained on each of ``--threads`` torch threads (the dagger stage's
    ``dagger.threads``), alternately, best of ``--repeats``: a line of JSON per count, with
    whether its weights are bitwise those of the first count's."""
    cfg = TrainConfig(
        net_type=args.net_type, max_steps=args.steps, eval_every=args.steps, sae_steps=0,
        lr_decay=args.steps / 4, heading_error="wrapped", heading_frame="velocity",
    )  # fmt: skip
    best: dict[int, float] = {}
    weights: dict[int, bytes] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeats):
            for n in args.threads:
                out = Path(tmp) / f"w{n}.pt"
                ms = train(data, replace(cfg, threads=n), out=out).ms_per_step
                best[n] = min(best.get(n, math.inf), ms)
                weights[n] = out.read_bytes()
    first = args.threads[0]
    for n in args.threads:
        print(json.dumps({
            "threads": n, "steps": args.steps, "ms_per_step": round(best[n], 3),
            "speedup": round(best[first] / best[n], 3),
            "weights_as_on_first": weights[n] == weights[first],
        }), flush=True)  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, help="a data set npz (default: random of its sizes)")
    ap.add_argument("--net-type", default="ReLU_NoSAE")
    ap.add_argument("--breakdown", action="store_true", help="one step's parts instead")
    ap.add_argument("--k", type=int, nargs="+", default=[1, 2, 4, 8, 10])
    ap.add_argument("--steps", type=int, help="steps per training (default 300; 1500 broken down)")
    ap.add_argument("--repeats", type=int, help="best of (default 2; 3 broken down)")
    ap.add_argument("--threads", type=int, nargs="+", help="one network on each thread count")
    args = ap.parse_args()
    torch.set_num_threads(1)
    data = load_dataset(args.data) if args.data else synthetic()
    if args.threads:
        args.steps, args.repeats = args.steps or 1500, args.repeats or 2
        thread_counts(data, args)
        return
    if not args.breakdown:
        args.steps, args.repeats = args.steps or 300, args.repeats or 2
        # the K sweep measures steps: a small validation split keeps its one pass negligible
        few = np.arange(2000)
        small = Dataset(
            data.train, data.validation.take(few), data.test.take(few), data.mean, data.std, {}
        )
        ensembles(small if not args.data else data, args)
        return
    args.steps, args.repeats = args.steps or 1500, args.repeats or 3
    activation = "relu" if args.net_type.startswith("ReLU") else "selu"
    x = torch.from_numpy((data.train.features - data.mean) / data.std)
    y = torch.randn(x.shape[0], 2)
    cfg = TrainConfig(
        net_type=args.net_type, max_steps=args.steps, eval_every=1000, sae_steps=0,
        lr_decay=args.steps / 4, heading_error="wrapped", heading_frame="velocity",
    )  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        res = train(data, cfg, checkpoint=Path(tmp) / "ck.pt")
    xv = torch.from_numpy((data.validation.features - data.mean) / data.std)
    net = FNN(activation)
    gemm, flops = gemm_step()
    with flush_denormals():  # as train runs its steps
        t0 = time.perf_counter()
        _mse(net, xv, torch.zeros(xv.shape[0], 2), None)
        val_s = time.perf_counter() - t0
        bare_ms = best_of(bare_step(activation, x, y, False), args.repeats, 500)
        gemm_ms = best_of(gemm, args.repeats, 500)
        bf16_ms = best_of(bare_step(activation, x, y, True), args.repeats, 500)
    out = {
        "net_type": args.net_type,
        "validation_rows": int(xv.shape[0]),
        "train_ms_per_step": res.ms_per_step,
        "validation_s_per_pass": round(val_s, 3),
        "validation_ms_per_step": round(1000.0 * val_s / cfg.eval_every, 3),
        "bare_ms_per_step": round(bare_ms, 3),
        "gemm_ms_per_step": round(gemm_ms, 3),
        "bf16_ms_per_step": round(bf16_ms, 3),
    }
    out["gemm_gflops"] = round(flops / out["gemm_ms_per_step"] / 1e6, 1)
    out["bare_over_train"] = round(out["bare_ms_per_step"] / out["train_ms_per_step"], 3)
    out["gemm_over_bare"] = round(out["gemm_ms_per_step"] / out["bare_ms_per_step"], 3)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
