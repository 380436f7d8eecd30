"""The training of stage 1's networks (paper §4.2.3, Eq. 3): the batched trainer.

What the paper fixes and the network itself are in :mod:`swarmcore.nets`; the recipe a
training reads (TrainConfig, Eq. 3) in :mod:`swarmcore.recipe`. :func:`train_ensemble` trains
K networks of one type as one :class:`Ensemble`, each exactly as it would be trained alone
(docs/reproducibility.md §3); :func:`train` is an ensemble of one.

Where the paper is silent (our choices):

* **short budgets** (the default scale, ~30k steps instead of 1e6): Eq. 3's decay 1e5 leaves
  the rate near lr_max (2.2e-3 at 30k steps), so ``lr_decay`` is scaled to the budget there.
  Measured (ReLU_NoSAE, 1.5 M samples, 30k steps, 1000 episodes of 50 robots / 10 targets,
  seed 0; PFSMS 155.0): ``heading_error="wrapped"`` with ``lr_decay=max_steps/4`` (rate
  5.5e-5 at the end) mI 186, with ``max_steps/8`` 207 and 221 (seeds 0, 1; 201 at 40k steps);
  at 200 episodes the plain error with ``max_steps/8`` gave 592 and ``heading_scale=1`` on top
  of the wrapped error 671. The plain error's cut at +-pi bends robots that head near -x (56%
  of the search samples there off by > 0.5 rad, 12% elsewhere). The lowest validation error
  does not pick the lowest mI at this budget. ``lr_decay`` and ``heading_error`` are plain
  fields, defaults the paper's; config/config.yaml chooses for the default scale;
* dropout follows every hidden activation, none on the input (:class:`swarmcore.nets.FNN`);
  its masks are drawn by numpy (:class:`swarmcore.nets.MaskDropout`), which is faster than
  torch's on the CPU;
* Adam with torch's defaults (betas 0.9, 0.999, eps 1e-8; the fused implementation);
* batches are drawn uniformly with replacement (a seeded ``torch.Generator``), which makes
  a run's state small and its resumption exact;
* the validation error is measured every ``eval_every`` steps in eval mode (no dropout) on
  the whole validation split; optionally training stops after ``patience`` evaluations
  without improvement (default: never, the paper runs to the iteration cap);
* SAE: for each hidden layer in turn, an auto-encoder whose encoder is that layer (with its
  activation) and whose decoder is a linear layer back to its input is trained to
  reconstruct the (fixed) output of the layers below, on the training features, with Adam,
  batch 500 and Eq. 3 restarted at count 0, for ``sae_steps`` steps, without dropout; the
  output layer is not pre-trained. Then the whole network is fine-tuned as without SAE.

"""

from __future__ import annotations

import contextlib
import copy
import json
import logging
import math
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from . import branches, rng
from .data import Dataset
from .errors import ParameterError, WeightsError
from .io import atomic_write
from .nets import (
    FNN,
    KEEP_PROB,
    LAYERS,
    MIN_ROWS,
    MaskDropout,
    Weights,
    _layers,
    _read,
    flush_denormals,
    init_weights,
    save_weights,
    targets,
)  # fmt: skip
from .recipe import HEADING_BOUND, TrainConfig, learning_rate, parse_net_type

_log = logging.getLogger(__name__)

_TRAIN_LABEL = 30  # seed tree label (swarmcore.rng) of the training seeds


@dataclass
class TrainResult:
    """Errors of the kept (lowest validation error) network, in the target units above."""

    net_type: str
    seed: int
    train_error: float
    validation_error: float
    test_error: float
    per_output: dict[str, list[float]]  # split -> [heading MSE, state MSE], training units
    errors_radians: dict[str, float]  # split -> mean MSE with the heading in radians
    best_step: int
    steps: int
    seconds: float
    ms_per_step: float
    history: list[tuple[int, float]]  # (step, validation error)
    sae: list[dict[str, float]]  # per pre-trained layer: reconstruction MSE before and after
    device: str
    ensemble: int = 1  # networks trained together in the run (seconds, ms_per_step are its)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@contextlib.contextmanager
def _torch_settings(threads: int) -> Iterator[None]:
    """One thread, deterministic algorithms (restored afterwards), denormals flushed."""
    prev_threads = torch.get_num_threads()
    prev_det = torch.are_deterministic_algorithms_enabled()
    os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")  # cuBLAS determinism
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)
    try:
        with flush_denormals():
            yield
    finally:
        torch.set_num_threads(prev_threads)
        torch.use_deterministic_algorithms(prev_det)


def _difference(pred: torch.Tensor, y: torch.Tensor, period: float | None) -> torch.Tensor:
    """pred - y; with ``period``, the heading column's difference wrapped into [-p/2, p/2).

    Rows in the last-but-one axis, the two outputs in the last: (rows, 2) or (K, rows, 2)."""
    d = pred - y
    if period is None:
        return d
    h = d[..., :1]
    h = h - period * torch.floor(h / period + 0.5)
    return torch.cat([h, d[..., 1:]], dim=-1)


def _branch_penalty(
    pred: torch.Tensor, period: float | None, bound: float | None
) -> torch.Tensor | float:
    """With the wrapped error, the squared excess of the heading output beyond +-bound periods,
    averaged over the rows (per network for (K, rows, 2)).

    The wrapped error is the same for pred and pred + k * period, so nothing holds the output
    near the principal period; a SELU network without pre-training drifted away (heading
    output std 16 after 500 steps, 375 after 1500) and its heading error stayed that of a
    uniform guess. ``bound`` is :data:`HEADING_BOUND` of the activation; None: no term.
    """
    if period is None or bound is None:
        return 0.0
    return (torch.relu(pred[..., 0].abs() - bound * period) ** 2).mean(dim=-1)


def _mse(
    net: FNN, x: torch.Tensor, y: torch.Tensor, period: float | None, rows: int = 4096
) -> torch.Tensor:
    """Per-output MSE (2,) of ``net`` without dropout, in chunks of ``rows``; float64 sums.

    An inference pass like :class:`Policy`'s (buffers reused, activations in place), with the
    same output rows as ``net`` in eval mode: for the 300 k validation rows of the default data
    set it took 0.60 s against 0.84 for the plain module in chunks of 16 k (ReLU), 0.92
    against 1.20 (SELU), on one thread (2026-12-14). The weights stay in the module's (out,
    in) layout, read transposed as ``nn.Linear`` reads them: MKL on an AMD EPYC (AVX2) host
    gives other last bits for an (in, out) copy (relative 1e-8 in the error; on the Intel
    hosts of our earlier builds it did not); the time is the same (0.70 s against 0.72, 100 k
    rows).
    """
    ws = [lin.weight.detach().t() for lin in net.layers]
    bs = [lin.bias.detach() for lin in net.layers]
    n = max(min(rows, x.shape[0]), MIN_ROWS)
    bufs = [torch.empty(n, w.shape[1], device=x.device) for w in ws]
    total = torch.zeros(y.shape[1], dtype=torch.float64, device=y.device)
    with torch.inference_mode():
        for s in range(0, x.shape[0], rows):
            h = _layers(x[s : s + rows], ws, bs, bufs, net.activation)
            d = _difference(h, y[s : s + rows], period)
            total += (d.double() ** 2).sum(dim=0)
    return (total / max(x.shape[0], 1)).cpu()


def _save_checkpoint(path: Path, ck: dict[str, Any]) -> None:
    atomic_write(path, lambda p: torch.save(ck, p))


def _data_identity(data: Dataset) -> list[int]:
    return [len(data.train), len(data.validation), len(data.test)]


# --- the batched trainer ------------------------------------------------------------------


class Ensemble(nn.Module):
    """K networks of Fig. 4 with one activation, as one model: every layer's weights stacked
    into (K, out, in) and its biases into (K, out) for each forward pass, rows in (K, rows,
    features), products batched (``baddbmm``), dropout masks from each network's own stream.

    The parameters stay the members' own (``nets``, one :class:`FNN` each), and the optimizer
    steps each member's tensors as tensors of their own: Adam's fused kernel takes another
    path for the last elements of a tensor than for the rest, so one stacked tensor would
    update a member's bias of 30 (a decoder's) or 2 (the output layer's) otherwise than it is
    updated alone. So network k's arithmetic is that of the same network trained alone: the
    slices of a batched product are bitwise the products of the slices, the activations and
    the loss terms are elementwise, and the ensemble's loss is the sum of the members'
    losses, whose gradients do not mix (checked in the tests, by training an ensemble against
    its members one by one). What K buys is a step's fixed costs paid once for K networks
    (benchmarks/bench_train.py) and, on a GPU, products large enough to fill it.
    """

    def __init__(self, nets: list[FNN]) -> None:
        super().__init__()
        if not nets or len({n.activation for n in nets}) != 1:
            raise ParameterError("an ensemble needs one or more networks of one activation")
        self.activation = nets[0].activation
        self.nets = nn.ModuleList(nets)
        self.act = nn.ReLU() if self.activation == "relu" else nn.SELU()
        self.dropout = MaskDropout(KEEP_PROB[self.activation])

    def linear(self, layer: int, x: torch.Tensor) -> torch.Tensor:
        """Layer ``layer`` of every network: x (K, rows, in) -> (K, rows, out)."""
        return stacked_linear([n.layers[layer] for n in self.nets], x)

    def hidden(self, x: torch.Tensor, layers: int) -> torch.Tensor:
        """As :meth:`FNN.hidden`, for every network at once."""
        for i in range(layers):
            x = self.dropout(self.act(self.linear(i, x)))
        return x

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        last = len(self.nets[0].layers) - 1
        return self.linear(last, self.hidden(x, last))


def stacked_linear(layers: list[nn.Linear], x: torch.Tensor) -> torch.Tensor:
    """One linear layer per network, each on its rows: x (K, rows, in) -> (K, rows, out)."""
    if len(layers) == 1:  # no copy for an ensemble of one
        w, b = layers[0].weight.unsqueeze(0), layers[0].bias.unsqueeze(0)
    else:
        w = torch.stack([lin.weight for lin in layers])
        b = torch.stack([lin.bias for lin in layers])
    return torch.baddbmm(b.unsqueeze(1), x, w.transpose(1, 2))


@dataclass
class _Member:
    """What is one network's own in an ensemble's training: its config, random streams and
    best-validation bookkeeping."""

    config: TrainConfig
    init: torch.Tensor  # torch's CPU generator state for its weights and decoders
    batches: torch.Generator
    masks: np.random.Generator
    best_error: float = math.inf
    best_step: int = 0
    best_model: dict[str, torch.Tensor] = field(default_factory=dict)
    history: list[list[float]] = field(default_factory=list)
    sae: list[dict[str, float]] = field(default_factory=list)
    stale: int = 0
    done: bool = False

    _KEPT = ("best_error", "best_step", "best_model", "history", "sae", "stale", "done")

    def record(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self._KEPT}

    def restore(self, rec: dict[str, Any]) -> None:
        for k in self._KEPT:
            setattr(self, k, rec[k])

    def rng_state(self) -> dict[str, Any]:
        return {
            "init": self.init.clone(),
            "batch": self.batches.get_state(),
            "mask": json.dumps(self.masks.bit_generator.state),
        }

    def set_rng_state(self, state: dict[str, Any]) -> None:
        self.init = state["init"]
        self.batches.set_state(state["batch"])
        self.masks.bit_generator.state = json.loads(state["mask"])


def _draw(member: _Member, make: Callable[[], nn.Module]) -> nn.Module:
    """``make()`` with torch's CPU generator in ``member``'s init stream, which it advances.

    A network's initial weights and its decoders' come from one stream per network, as they did
    from the global generator when networks were trained one per process; the caller's global
    state is left as it was."""
    with torch.random.fork_rng(devices=[]):
        torch.set_rng_state(member.init)
        module = make()
        member.init = torch.get_rng_state()
    return module


def _new_member(config: TrainConfig, activation: str) -> tuple[_Member, FNN]:
    # Three streams from the seed: initial weights (and decoders), batches, dropout masks.
    seeds = [int(v) for v in rng.stream(config.seed, _TRAIN_LABEL).integers(2**62, size=3)]
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seeds[0])
        init = torch.get_rng_state()
    member = _Member(
        config, init, torch.Generator().manual_seed(seeds[1]),
        np.random.Generator(np.random.PCG64(seeds[2])),
    )  # fmt: skip
    net = _draw(member, lambda: FNN(activation))
    return member, net  # type: ignore[return-value]


def _check_alike(configs: list[TrainConfig]) -> None:
    """The members of one ensemble share everything but the seed, and their seeds differ."""
    base = {k: v for k, v in configs[0].identity().items() if k != "seed"}
    for c in configs[1:]:
        other = {k: v for k, v in c.identity().items() if k != "seed"}
        if other != base:
            diff = sorted(k for k in base if base[k] != other.get(k))
            raise ParameterError(f"an ensemble's networks differ in {diff[0]}: train them apart")
    seeds = [c.seed for c in configs]
    if len(set(seeds)) != len(seeds):
        raise ParameterError(f"an ensemble's networks need distinct seeds (given: {seeds})")


def train(
    data: Dataset,
    config: TrainConfig,
    *,
    out: str | os.PathLike | None = None,
    checkpoint: str | os.PathLike | None = None,
    callback: Callable[[str, int], None] | None = None,
) -> TrainResult:
    """Train one network of ``config.net_type`` on ``data``: an ensemble of one
    (:func:`train_ensemble`)."""
    outs = [out] if out is not None else None
    return train_ensemble(data, [config], outs=outs, checkpoint=checkpoint, callback=callback)[0]


def train_ensemble(
    data: Dataset,
    configs: list[TrainConfig],
    *,
    outs: list[str | os.PathLike] | None = None,
    checkpoint: str | os.PathLike | None = None,
    callback: Callable[[str, int], None] | None = None,
) -> list[TrainResult]:
    """Train one network per config (one net type and recipe, distinct seeds) on ``data`` as
    one :class:`Ensemble`; each keeps its lowest validation error.

    Every network has its own initial weights, batches, dropout masks and best-validation
    selection from its own seed, and ends with the weights it gets when trained alone. The
    shared learning rate (Eq. 3) is every network's, the recipe being one. With ``patience``, a
    network whose patience has run out keeps its best and is no longer evaluated; training
    ends when every network's has.

    ``outs``: where the kept networks go (:func:`save_weights`, with the training split's
    statistics), one per config. ``checkpoint``: written atomically every ``eval_every`` steps
    and at the end of every phase (model, optimizer, random states, best so far); if it
    exists, training resumes from it and ends with exactly the weights of an uninterrupted
    run. ``callback(phase, step)`` is called after every step, after the checkpoint when one
    is due.
    """
    if not configs:
        raise ParameterError("train_ensemble: no networks to train")
    if outs is not None and len(outs) != len(configs):
        raise ParameterError(f"train_ensemble: {len(outs)} outputs for {len(configs)} networks")
    _check_alike(configs)
    branches.check("training")
    config = configs[0]
    activation, sae = parse_net_type(config.net_type)
    device = torch.device(config.device or "cpu")
    if device.type == "cuda" and not torch.cuda.is_available():
        raise ParameterError(
            f"device='cuda': this torch ({torch.__version__}) sees no CUDA device "
            "(train.device: cpu, or a CUDA build of torch on a machine with a GPU)"
        )
    ck_path = Path(checkpoint) if checkpoint is not None else None
    t_start = time.perf_counter()
    with _torch_settings(config.threads):
        xs = {s: _normalised(data, s, device) for s in ("train", "validation", "test")}  # Eq. 2
        hs = config.heading_scale
        period = 2.0 * math.pi / hs if config.heading_error == "wrapped" else None
        bound = HEADING_BOUND[activation]
        frame = config.heading_frame
        ys = {s: torch.from_numpy(targets(data.split(s), hs, frame)).to(device) for s in xs}
        if len(xs["train"]) == 0 or len(xs["validation"]) == 0:
            raise ParameterError("train: the training and validation splits must not be empty")
        members, nets = zip(*(_new_member(c, activation) for c in configs), strict=True)
        members = list(members)
        ens = Ensemble(list(nets)).to(device)
        ens.dropout.rng = [m.masks for m in members]
        if device.type == "cuda":
            # On the GPU the masks are drawn there, from one generator for the ensemble seeded
            # by its members' seeds: a GPU training's weights depend on its group (the group
            # is part of the key; docs/reproducibility.md §1).
            seeds = [c.seed for c in configs]
            seed = int(rng.stream(seeds[0], _TRAIN_LABEL, 1, *seeds).integers(2**62))
            ens.dropout.device_generator = torch.Generator(device=device).manual_seed(seed)
        phases: list[tuple[str, int]] = []  # (name, steps): "sae<k>" (layer k) or "supervised"
        if sae:
            phases += [(f"sae{k}", config.sae_steps) for k in range(len(LAYERS) - 2)]
        phases.append(("supervised", config.max_steps))

        st: dict[str, Any] = {"phase": 0, "step": 0, "elapsed": 0.0, "steps_run": 0}
        resumed = (
            _resume(ck_path, configs, data) if ck_path is not None and ck_path.exists() else None
        )
        if resumed is not None:
            ens.load_state_dict(resumed["model"])
            st.update({k: resumed[k] for k in st})
            for m, rec in zip(members, resumed["members"], strict=True):
                m.restore(rec)
            at = phases[st["phase"]][0] if st["phase"] < len(phases) else "the end"
            _log.info(
                "resumed from %s: %s, step %d (best validation errors %s)", ck_path, at,
                st["step"], ", ".join(f"{m.best_error:.6g}" for m in members),
            )  # fmt: skip
        n_train = xs["train"].shape[0]
        steps_here = 0
        t_loop = time.perf_counter()

        def set_rng(state: list[dict[str, Any]]) -> None:
            for m, s in zip(members, state, strict=True):
                m.set_rng_state(s)
            gen = ens.dropout.device_generator
            if gen is not None and resumed is not None and resumed.get("device_masks") is not None:
                gen.set_state(resumed["device_masks"])

        while not all(m.done for m in members) and st["phase"] < len(phases):
            name, n_steps = phases[st["phase"]]
            layer = int(name[3:]) if name.startswith("sae") else None
            if resumed is not None and st["step"] == 0:
                set_rng(resumed["rng"])  # before this phase's draws
            decs = None
            if layer is not None:
                enc_in, enc_out = LAYERS[layer], LAYERS[layer + 1]

                def decoder(a: int = enc_out, b: int = enc_in) -> nn.Linear:
                    d = nn.Linear(a, b)
                    init_weights(d)  # the decoder of layer k's auto-encoder, also variance 1/n
                    return d

                decs = nn.ModuleList(_draw(m, decoder) for m in members).to(device)
                params = [p for n, d in zip(ens.nets, decs, strict=True)
                          for p in (*n.layers[layer].parameters(), *d.parameters())]  # fmt: skip
            else:
                params = list(ens.nets.parameters())
            opt = torch.optim.Adam(params, lr=config.lr_max, fused=True)  # one kernel, ~10% faster
            if resumed is not None and st["step"] > 0:
                if decs is not None:
                    decs.load_state_dict(resumed["decoder"])
                opt.load_state_dict(resumed["optimizer"])
                set_rng(resumed["rng"])  # after the decoders' draws, made earlier in the run
            elif layer is not None and n_steps > 0:
                for k, m in enumerate(members):
                    before = _sae_error(ens.nets[k], decs[k], layer, xs["validation"])
                    m.sae.append({"layer": layer, "before": before})
            resumed = None
            ens.train()
            t_phase, step0 = time.perf_counter(), st["step"]
            while st["step"] < n_steps and not all(m.done for m in members):
                count = st["step"]
                lr = learning_rate(count, config.lr_max, config.lr_min, config.lr_decay)  # Eq. 3
                for g in opt.param_groups:
                    g["lr"] = lr
                idx = torch.stack(
                    [torch.randint(n_train, (config.batch,), generator=m.batches) for m in members]
                ).to(device)
                xb = xs["train"][idx]  # (K, batch, 30)
                if layer is None:
                    pred = ens(xb)
                    d = _difference(pred, ys["train"][idx], period)
                    loss = ((d**2).mean(dim=(1, 2)) + _branch_penalty(pred, period, bound)).sum()
                else:
                    with torch.no_grad():  # the layers below are fixed while layer k learns
                        ens.eval()
                        h = ens.hidden(xb, layer)
                        ens.train()
                    r = stacked_linear(list(decs), ens.act(ens.linear(layer, h)))
                    loss = nn.functional.mse_loss(r, h, reduction="none").mean(dim=(1, 2)).sum()
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()
                st["step"] += 1
                st["steps_run"] += 1
                steps_here += 1
                end = st["step"] == n_steps
                due = st["step"] % config.eval_every == 0 or end
                if due and layer is None:
                    for k, m in enumerate(members):
                        if m.done:
                            continue
                        err = float(
                            _mse(ens.nets[k], xs["validation"], ys["validation"], period).mean()
                        )
                        m.history.append([st["step"], err])
                        if err < m.best_error:
                            m.best_error, m.best_step, m.stale = err, st["step"], 0
                            m.best_model = copy.deepcopy(ens.nets[k].state_dict())
                        else:
                            m.stale += 1
                        if config.patience is not None and m.stale >= config.patience:
                            m.done = True
                if end and layer is not None:
                    for k, m in enumerate(members):
                        m.sae[-1]["after"] = _sae_error(
                            ens.nets[k], decs[k], layer, xs["validation"]
                        )
                if due and ck_path is not None:
                    ck = {
                        **st, "elapsed": st["elapsed"] + time.perf_counter() - t_start,
                        "config": [c.identity() for c in configs], "data": _data_identity(data),
                        "model": ens.state_dict(), "members": [m.record() for m in members],
                        "rng": [m.rng_state() for m in members],
                        "device_masks": _device_state(ens.dropout.device_generator),
                        "decoder": decs.state_dict() if decs is not None else {},
                        "optimizer": opt.state_dict(),
                    }  # fmt: skip
                    if end:  # the next phase starts afresh: no optimizer to carry over
                        ck.update(phase=st["phase"] + 1, step=0, decoder={}, optimizer={})
                    _save_checkpoint(ck_path, ck)
                if due:
                    _log_progress(name, st["step"], n_steps, step0, t_phase, members, layer)
                if callback is not None:
                    callback(name, st["step"])
            if st["step"] == n_steps:
                st["phase"] += 1
                st["step"] = 0
        loop_seconds = time.perf_counter() - t_loop
        results = []
        for k, (c, m) in enumerate(zip(configs, members, strict=True)):
            best = FNN(activation).to(device)
            best.load_state_dict(m.best_model if m.best_model else ens.nets[k].state_dict())
            best.eval()
            per = {s: [float(v) for v in _mse(best, xs[s], ys[s], period)] for s in xs}
            if outs is not None:
                weights = Weights.from_network(best, data.mean, data.std)
                weights.output_scale = np.array([hs, 1.0], np.float32)
                weights.heading_frame = frame
                save_weights(outs[k], weights)
            results.append((c, m, per))
    seconds = round(st["elapsed"] + time.perf_counter() - t_start, 3)
    ms = round(1000.0 * loop_seconds / steps_here, 3) if steps_here else 0.0
    return [
        TrainResult(
            net_type=c.net_type, seed=c.seed, train_error=float(np.mean(per["train"])),
            validation_error=float(np.mean(per["validation"])),
            test_error=float(np.mean(per["test"])), per_output=per,
            errors_radians={s: (v[0] * hs**2 + v[1]) / 2.0 for s, v in per.items()},
            best_step=int(m.best_step), steps=int(st["steps_run"]), seconds=seconds,
            ms_per_step=ms, history=[(int(a), float(b)) for a, b in m.history], sae=m.sae,
            device=str(device), ensemble=len(configs),
        )
        for c, m, per in results
    ]  # fmt: skip


def _log_progress(
    phase: str, step: int, steps: int, step0: int, t0: float, members: list[_Member],
    layer: int | None,
) -> None:  # fmt: skip
    """One line per checkpoint: phase, step, the best validation errors so far, time left in
    the phase at the pace since it (re)started."""
    rate = (time.perf_counter() - t0) / max(step - step0, 1)
    left = rate * (steps - step)
    errors = (
        ""
        if layer is not None
        else " best validation " + ", ".join(f"{m.best_error:.5g}" for m in members)
    )
    _log.info("%s step %d/%d%s; %.0f s left in the phase", phase, step, steps, errors, left)


def _device_state(gen: torch.Generator | None) -> torch.Tensor | None:
    return gen.get_state() if gen is not None else None


def _normalised(data: Dataset, split: str, device: torch.device) -> torch.Tensor:
    x = (data.split(split).features - data.mean) / data.std
    return torch.from_numpy(x.astype(np.float32)).to(device)


def _resume(path: Path, configs: list[TrainConfig], data: Dataset) -> dict[str, Any]:
    ck = _read(path, "checkpoint")
    if not isinstance(ck, dict) or "config" not in ck or "members" not in ck:
        raise WeightsError(f"checkpoint {path}: not a training checkpoint of this version")
    mine = [c.identity() for c in configs]
    if ck["config"] != mine:
        if len(ck["config"]) != len(mine):
            raise WeightsError(
                f"checkpoint {path}: made for {len(ck['config'])} networks, not {len(mine)}; "
                "delete it to restart"
            )
        diff = sorted(
            k
            for c, o in zip(mine, ck["config"], strict=True)
            for k, v in c.items()
            if o.get(k) != v
        )
        raise WeightsError(f"checkpoint {path}: made with another {diff[0]}; delete it to restart")
    if ck["data"] != _data_identity(data):
        raise WeightsError(f"checkpoint {path}: made on another data set (split sizes differ)")
    return ck


def _sae_error(net: FNN, dec: nn.Linear, layer: int, x: torch.Tensor, rows: int = 20000) -> float:
    """Reconstruction MSE of hidden layer ``layer``'s auto-encoder on (up to) ``rows`` inputs."""
    with torch.no_grad():
        was = net.training
        net.eval()
        h = net.hidden(x[:rows], layer)
        err = float(nn.functional.mse_loss(dec(net.act(net.layers[layer](h))), h))
        net.train(was)
    return err


__all__ = ["Ensemble", "TrainResult", "stacked_linear", "train", "train_ensemble"]
