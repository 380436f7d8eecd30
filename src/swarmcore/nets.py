"""The network of stage 1 (paper §4.2.2, Fig. 4): its layers, weights files and batched inference.

A feed-forward network 30-128-256-256-128-2 maps the normalised Table-1 features (Eq. 2) to
Table 2's decision, the next heading and the next state. Four types (§4.2.3): ReLU or SELU
(lambda 1.0507, alpha 1.6733, torch.nn.SELU), each with or without greedy layer-wise
stacked auto-encoder (SAE) pre-training: ``ReLU_NoSAE``, ``ReLU_SAE``, ``SeLU_NoSAE``,
``SeLU_SAE``.

What the paper fixes: weights initialised with variance 1/n (n the fan-in), dropout with
keep probability 0.98 (ReLU) or 0.97 (SELU; plain dropout, not alpha-dropout), Adam, the
learning rate of Eq. 3, batch 500, at most 1e6 iterations, the network with the lowest
validation error kept, MSE on the two outputs.

Where the paper is silent (our choices):

* **targets**: the heading is divided by pi (``heading_scale``), so both outputs lie in
  [-1, 1] and weigh alike in the MSE (a heading in radians would weigh ~10x more than the
  state); the reported errors are in these units, and also with the heading in radians
  (``errors_radians``, the units the paper's Table 3 most likely used). The scale is stored in
  the weights file (``output_scale``). The heading error is ``pred - target`` as the paper
  says (``heading_error="plain"``, the default); ``"wrapped"`` takes the angular difference
  instead, so that -pi + e and pi - e are close. With ``"wrapped"`` the reported errors are
  wrapped too (they are the angular errors of the ``mlp`` strategy's decisions), so they are
  not comparable with plain ones. Being periodic, the wrapped error alone lets the heading
  output drift from one period to the next. The SELU networks do: without pre-training the
  heading output reached std 16 after 500 steps and 375 after 1500, and SeLU_NoSAE never
  learnt the heading (validation error 0.18, a uniform guess's, for lr_max 3e-3 and 1e-3
  alike). For them the loss adds the squared excess of the heading output beyond +-2
  periods (+-4 in heading / pi; :data:`HEADING_BOUND`, ``training._branch_penalty``): 0.013 after
  3000 steps. The ReLU networks are trained without the term. They use the freedom too, but
  usefully: over the training samples their heading outputs lie beyond +-1 for 17-62% of the
  samples and reach 3.3, whole regions moved by a period so that headings cross +-pi
  continuously. With a bound at +-1 two ReLU_NoSAE networks reached lower validation errors
  (0.00532, 0.00535) and simulated at mI 229 and 304 (1 and 20 episodes censored), with one
  at +-4 (active only now and then in training, on no training sample at the end) 0.00522
  and 263 (10 censored), against 186 and 198 without it (1000 episodes, 50 robots / 10
  targets). Whether that is the bound or only another training trajectory (networks of
  near-equal validation error simulate far apart) three networks cannot tell; without the
  term a ReLU training is the one it was before. Weighing the heading more
  (``heading_scale=1``) was worse in simulation (:mod:`swarmcore.training`, short budgets);
* **the heading frame** (``heading_frame``): ``"absolute"`` (the default) measures the heading
  output from the map's +x axis as Table 2 states it; ``"velocity"`` from the robot's own last
  displacement (Table 1's dims 2-3, +x for a robot that did not move), so the network outputs
  the turn and :class:`Policy` adds the direction back. The network, its inputs and its two
  outputs are Fig. 4's; the frame is a fixed, invertible encoding of the heading output, like
  ``heading_scale``, and the wrapped error of a turn is exactly the wrapped error of the
  heading it decodes to, so the reported errors keep their meaning. Why: a continuous
  network cannot output an angle that goes once round the circle without a jump somewhere;
  in the absolute frame 4.1% of the training targets lie within 0.14 rad of the cut at +-pi,
  in the velocity frame 0.05% (a robot seldom reverses), and diffusion (keep the heading)
  becomes the constant 0. Diagnosis first: with PFSMS's state decisions and the network's
  headings a run of 400 episodes took mI 183.6, with PFSMS's headings and the network's
  states 148.9 (PFSMS 149.7), and the network's headings in the search state alone 180.1:
  the gap was the search heading (median error 0.12-0.24 rad with fitness > 0). Measured
  (ReLU_NoSAE, 30k steps, the default config otherwise; 1000 episodes at 50 robots / 10
  targets, PFSMS 155.0): validation error 0.00411 and 0.00383 (seeds 0, 1) against 0.00587
  and 0.00573 absolute, mI 192.4 and 173.9 against 186.2 and 197.8;
* biases start at 0; dropout follows every hidden activation, none on the input; its masks
  are drawn by numpy (:class:`MaskDropout`), which is faster than torch's on the CPU;
Weights are saved as a flat dict of tensors with ``torch.save`` and read back with
``torch.load(weights_only=True)``: no pickled code. A missing, unreadable or ill-shaped file
raises :class:`~swarmcore.errors.WeightsError`, one line naming the file and what is wrong.

Its training (§4.2.3, Eq. 3, the batched trainer) is :mod:`swarmcore.training`; the
recipe a training reads lives apart in :mod:`swarmcore.recipe`, so that planning needs no
torch. The error pass of training and :class:`Policy` share one layer loop (``_layers``),
so that a row's output is the same in both.
"""

from __future__ import annotations

import contextlib
import io
import logging
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from .data import Samples
from .errors import ParameterError, WeightsError, one_line
from .io import atomic_write
from .recipe import (  # noqa: F401 (re-exported: the recipe is part of this module's API)
    HEADING_BOUND,
    HEADING_FRAMES,
    KEEP_PROB,
    LR_DECAY,
    LR_MAX,
    LR_MIN,
    NET_TYPES,
    OUTPUT_SCALE,
    TrainConfig,
    check_device,
    learning_rate,
    parse_net_type,
)
from .sensing import F_VX, F_VY, displacement_angle

_log = logging.getLogger(__name__)

#: Fig. 4: input, four hidden layers, output.
LAYERS = (30, 128, 256, 256, 128, 2)
#: MKL's sgemm takes other code paths for the smallest batches, and their rows differ in the
#: last bits from the same rows in a larger batch: a single row on the Intel Xeon (AVX-512)
#: hosts of our earlier builds, up to 3 on an AMD EPYC (AVX2) host (2026-12-14).
#: :func:`_layers` pads chunks of fewer rows to this many, so that a row's result does not
#: depend on its batch.
MIN_ROWS = 16
_ACTIVATION_CODE = {"relu": 0, "selu": 1}
_TRAIN_LABEL = 30  # seed tree label (swarmcore.rng) of the training seeds
_FORMAT = 1  # weights file format version


# --- the network --------------------------------------------------------------------------


class MaskDropout(nn.Module):
    """Dropout with keep probability ``keep`` (§4.2.3), masks drawn by numpy on the CPU.

    torch's CPU dropout draws one Mersenne-Twister number per element, which made it about
    40% of a training step; with ``rng`` set (a numpy Generator, PCG64) the mask comes from
    32-bit words compared with round(keep * 2**32), i.e. keep to within 1.2e-10, and a step
    is ~25% faster. Without ``rng`` (or on CUDA) this is ``torch.nn.functional.dropout``.
    """

    def __init__(self, keep: float) -> None:
        super().__init__()
        self.keep = float(keep)
        # one Generator, or one per network of an Ensemble (its inputs (K, rows, features))
        self.rng: np.random.Generator | list[np.random.Generator] | None = None
        # on a GPU: masks drawn there, from this generator (one for an ensemble: host-drawn
        # masks would cross the bus every step)
        self.device_generator: torch.Generator | None = None
        # uint32 like the words (kept < 1 it fits): a uint64 threshold made the comparison
        # promote every word, 4x slower for the same mask
        self._threshold = np.uint32(min(round(self.keep * 2**32), 2**32 - 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if not self.training or self.keep >= 1.0:
            return x
        if x.device.type != "cpu" and self.device_generator is not None:
            keep = torch.rand(x.shape, generator=self.device_generator, device=x.device) < self.keep
            return x * keep * (1.0 / self.keep)
        if self.rng is None or x.device.type != "cpu":
            return nn.functional.dropout(x, 1.0 - self.keep, True)
        if isinstance(self.rng, list):  # an ensemble's: network k's rows from its own stream
            mask = np.stack([self._mask(r, x.shape[1:]) for r in self.rng])
        else:
            mask = self._mask(self.rng, x.shape)
        return x * torch.from_numpy(mask)

    def _mask(self, rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
        n = math.prod(shape)
        words = rng.bit_generator.random_raw((n + 1) // 2).view(np.uint32)[:n]
        scale = np.float32(1.0 / self.keep)
        return ((words < self._threshold) * scale).reshape(shape)  # float32: scale or 0


class FNN(nn.Module):
    """The feed-forward network of Fig. 4, with dropout after every hidden activation."""

    def __init__(self, activation: str = "relu", sizes: tuple[int, ...] = LAYERS) -> None:
        super().__init__()
        if activation not in KEEP_PROB:
            raise ParameterError(f"activation={activation!r} is not known (allowed: relu, selu)")
        self.activation = activation
        self.sizes = tuple(sizes)
        pairs = zip(sizes[:-1], sizes[1:], strict=True)
        self.layers = nn.ModuleList(nn.Linear(a, b) for a, b in pairs)
        self.act = nn.ReLU() if activation == "relu" else nn.SELU()  # SELU: Eq. 1, [20]'s constants
        self.dropout = MaskDropout(keep=KEEP_PROB[activation])
        init_weights(self)

    def hidden(self, x: torch.Tensor, layers: int) -> torch.Tensor:
        """The output of the first ``layers`` hidden layers (dropout applies in train mode)."""
        for lin in self.layers[:layers]:
            x = self.dropout(self.act(lin(x)))
        return x

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.layers[-1](self.hidden(x, len(self.layers) - 1))


def init_weights(module: nn.Module) -> None:
    """§4.2.2: every weight ~ N(0, 1/n), n the fan-in (LeCun normal); biases 0."""
    for m in module.modules():
        if isinstance(m, nn.Linear):
            with torch.no_grad():
                m.weight.normal_(0.0, 1.0 / math.sqrt(m.in_features))
                m.bias.zero_()


# --- weights files ------------------------------------------------------------------------


@dataclass
class Weights:
    """A trained network with the input statistics it expects (what the ``mlp`` strategy loads)."""

    activation: str
    layers: list[tuple[np.ndarray, np.ndarray]]  # (weight (out, in), bias (out,)) float32
    mean: np.ndarray  # (30,) float32, Eq. 2
    std: np.ndarray  # (30,) float32
    output_scale: np.ndarray = field(default_factory=lambda: np.array(OUTPUT_SCALE, np.float32))
    heading_frame: str = "absolute"  # what the heading output is measured from (HEADING_FRAMES)

    @classmethod
    def from_network(cls, net: FNN, mean: np.ndarray, std: np.ndarray) -> Weights:
        layers = [
            (lin.weight.detach().cpu().numpy().copy(), lin.bias.detach().cpu().numpy().copy())
            for lin in net.layers
        ]
        return cls(
            net.activation, layers, np.asarray(mean, np.float32), np.asarray(std, np.float32)
        )

    def network(self) -> FNN:
        """An :class:`FNN` with these weights, in eval mode (no dropout)."""
        net = FNN(self.activation)
        with torch.no_grad():
            for lin, (w, b) in zip(net.layers, self.layers, strict=True):
                lin.weight.copy_(torch.from_numpy(w))
                lin.bias.copy_(torch.from_numpy(b))
        return net.eval()

    def head(self) -> np.ndarray:
        """The output layer as one float64 vector, weight (2 x 128, row-major) then bias (2):
        the 258 values that GFWA evolves in stage 2 (§4.3)."""
        w, b = self.layers[-1]
        return np.concatenate([w.ravel(), b]).astype(np.float64)

    def with_head(self, vector: np.ndarray) -> Weights:
        """A copy with the output layer replaced by ``vector`` (the layout of :meth:`head`)."""
        w, b = self.layers[-1]
        v = np.asarray(vector, dtype=np.float64).ravel()
        if v.size != w.size + b.size:
            raise ParameterError(
                f"head: {v.size} values given, the output layer has {w.size + b.size}"
            )
        head = (v[: w.size].reshape(w.shape).astype(np.float32), v[w.size :].astype(np.float32))
        return Weights(
            self.activation, [*self.layers[:-1], head], self.mean, self.std, self.output_scale,
            self.heading_frame,
        )  # fmt: skip

    def tensors(self) -> dict[str, torch.Tensor]:
        out: dict[str, torch.Tensor] = {}
        for i, (w, b) in enumerate(self.layers):
            out[f"layers.{i}.weight"] = torch.from_numpy(np.ascontiguousarray(w, np.float32))
            out[f"layers.{i}.bias"] = torch.from_numpy(np.ascontiguousarray(b, np.float32))
        out["input_mean"] = torch.from_numpy(np.asarray(self.mean, np.float32))
        out["input_std"] = torch.from_numpy(np.asarray(self.std, np.float32))
        out["output_scale"] = torch.from_numpy(np.asarray(self.output_scale, np.float32))
        out["activation"] = torch.tensor(_ACTIVATION_CODE[self.activation], dtype=torch.int64)
        out["heading_frame"] = torch.tensor(
            HEADING_FRAMES.index(self.heading_frame), dtype=torch.int64
        )
        out["format"] = torch.tensor(_FORMAT, dtype=torch.int64)
        return out


def save_weights(path: str | os.PathLike, weights: Weights) -> Path:
    """Write ``weights`` as a flat dict of tensors (torch.save), atomically.

    Saved through a buffer, so the zip's folder is torch's fixed "archive", not the name of the
    temporary file, and the same weights give the same bytes.
    """
    buf = io.BytesIO()
    torch.save(weights.tensors(), buf)
    return atomic_write(path, lambda p: p.write_bytes(buf.getvalue()))


def _expected_shapes(sizes: tuple[int, ...] = LAYERS) -> dict[str, tuple[int, ...]]:
    shapes: dict[str, tuple[int, ...]] = {}
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        shapes[f"layers.{i}.weight"] = (b, a)
        shapes[f"layers.{i}.bias"] = (b,)
    shapes.update(input_mean=(sizes[0],), input_std=(sizes[0],), output_scale=(sizes[-1],))
    shapes.update(activation=(), format=())
    return shapes


def _read(path: Path, what: str) -> Any:
    if not path.exists():
        raise WeightsError(f"{what} {path}: no such file")
    if not path.is_file():
        raise WeightsError(f"{what} {path}: not a file")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # truncated zip, garbage, a pickle with code: all unreadable here
        raise WeightsError(f"{what} {path}: not a readable torch file ({one_line(exc)})") from None


def load_weights(path: str | os.PathLike) -> Weights:
    """Read a file written by :func:`save_weights`; :class:`WeightsError` if it is not one."""
    path = Path(path)
    obj = _read(path, "weights file")
    if not isinstance(obj, dict):
        raise WeightsError(
            f"weights file {path}: holds a {type(obj).__name__}, not a dict of tensors"
        )
    return _weights_of(obj, f"weights file {path}")


def save_networks(path: str | os.PathLike, networks: Mapping[str, Weights]) -> Path:
    """Several networks in one file (an ensemble job's output), by name ("ReLU_NoSAE/1"):
    each network's tensors as :func:`save_weights` writes them, under ``<name>/``."""
    flat: dict[str, torch.Tensor] = {}
    for name, weights in networks.items():
        if not name or "/" not in name:
            raise ParameterError(f"save_networks: name {name!r} is not '<type>/<seed>'")
        flat.update({f"{name}/{k}": v for k, v in weights.tensors().items()})
    buf = io.BytesIO()
    torch.save(flat, buf)
    return atomic_write(path, lambda p: p.write_bytes(buf.getvalue()))


def load_networks(path: str | os.PathLike) -> dict[str, Weights]:
    """Read a file written by :func:`save_networks`, each network checked as
    :func:`load_weights` checks one."""
    path = Path(path)
    obj = _read(path, "networks file")
    if not isinstance(obj, dict) or not all(isinstance(k, str) for k in obj):
        raise WeightsError(f"networks file {path}: not a dict of named tensors")
    groups: dict[str, dict[str, Any]] = {}
    for key, value in obj.items():
        name, _, field_name = key.rpartition("/")
        if not name:
            raise WeightsError(f"networks file {path}: tensor {key!r} names no network")
        groups.setdefault(name, {})[field_name] = value
    if not groups:
        raise WeightsError(f"networks file {path}: holds no network")
    return {n: _weights_of(g, f"networks file {path}, network {n}") for n, g in groups.items()}


def _weights_of(obj: dict[str, Any], where: str) -> Weights:
    """The :class:`Weights` in a dict of tensors, every tensor checked; ``where`` names it."""
    for key, shape in _expected_shapes().items():
        if key not in obj:
            raise WeightsError(f"{where}: tensor {key!r} is missing")
        t = obj[key]
        if not isinstance(t, torch.Tensor):
            raise WeightsError(f"{where}: {key!r} is a {type(t).__name__}, not a tensor")
        if tuple(t.shape) != shape:
            raise WeightsError(
                f"{where}: tensor {key!r} has shape {list(t.shape)}, "
                f"the network of Fig. 4 needs {list(shape)}"
            )
        if key not in ("activation", "format"):
            if not t.is_floating_point():
                raise WeightsError(f"{where}: tensor {key!r} is {t.dtype}, not floating")
            if not bool(torch.isfinite(t).all()):
                raise WeightsError(f"{where}: tensor {key!r} holds NaN or inf")
    codes = {v: k for k, v in _ACTIVATION_CODE.items()}
    code = int(obj["activation"])
    if code not in codes:
        raise WeightsError(f"{where}: activation code {code} is not known (0 relu, 1 selu)")
    if int(obj["format"]) != _FORMAT:
        raise WeightsError(f"{where}: format {int(obj['format'])}, expected {_FORMAT}")
    if bool((obj["input_std"] <= 0).any()):
        raise WeightsError(f"{where}: tensor 'input_std' has values <= 0")
    # Files written before the heading frame existed hold no such tensor: absolute headings.
    frame = obj.get("heading_frame", torch.tensor(0))
    if not isinstance(frame, torch.Tensor) or frame.shape != () or frame.is_floating_point():
        raise WeightsError(f"{where}: 'heading_frame' is not an integer scalar")
    if not 0 <= int(frame) < len(HEADING_FRAMES):
        raise WeightsError(
            f"{where}: heading frame code {int(frame)} is not known (0 absolute, 1 velocity)"
        )

    def arr(key: str) -> np.ndarray:
        return obj[key].detach().to(torch.float32).numpy().copy()

    n = len(LAYERS) - 1
    layers = [(arr(f"layers.{i}.weight"), arr(f"layers.{i}.bias")) for i in range(n)]
    return Weights(
        codes[code], layers, arr("input_mean"), arr("input_std"), arr("output_scale"),
        HEADING_FRAMES[int(frame)],
    )  # fmt: skip


# --- batched inference --------------------------------------------------------------------


class Policy:
    """The network as a batched decision function for the simulator (float32, no autograd).

    Eq. 2's normalisation is folded into the first layer (W' = W / s, b' = b - W' mu, in
    float64, then float32), which saves one pass over the inputs. Rows go through in chunks of
    ``chunk`` (default 2048: the fastest on our 2-core machines, docs/performance.md §3.2) with
    pre-allocated buffers, ``addmm`` and in-place activations, denormals flushed to zero
    (:func:`flush_denormals`). The result of a row does not depend on the chunk it lands in
    (checked in the tests): :func:`_layers` pads the smallest chunks (:data:`MIN_ROWS`).
    """

    def __init__(self, weights: Weights, chunk: int = 2048, device: str = "cpu") -> None:
        if chunk < 2:
            raise ParameterError(f"chunk={chunk} is out of range (an integer >= 2)")
        check_device(device)
        if device == "cuda" and not torch.cuda.is_available():
            raise ParameterError(f"device='cuda': this torch ({torch.__version__}) sees no GPU")
        self.device = torch.device(device)
        self.activation = weights.activation
        self.chunk = int(chunk)
        self.output_scale = np.asarray(weights.output_scale, np.float64)
        self.heading_frame = weights.heading_frame
        (w0, b0), *rest = weights.layers
        mean = np.asarray(weights.mean, np.float64)
        std = np.asarray(weights.std, np.float64)
        w0f = np.asarray(w0, np.float64) / std[None, :]
        b0f = np.asarray(b0, np.float64) - w0f @ mean
        mats = [(w0f, b0f)] + [
            (np.asarray(w, np.float64), np.asarray(b, np.float64)) for w, b in rest
        ]
        # (in, out) contiguous: the layout addmm(b, x, W) reads fastest.
        dev = self.device
        self.w = [torch.from_numpy(np.ascontiguousarray(w.T, np.float32)).to(dev) for w, _ in mats]
        self.b = [torch.from_numpy(b.astype(np.float32)).to(dev) for _, b in mats]
        self.width = [w.shape[1] for w in self.w]
        self._bufs: list[torch.Tensor] = []
        self._x = torch.empty(0, self.w[0].shape[0])

    def _buffers(self, rows: int) -> list[torch.Tensor]:
        if not self._bufs or self._bufs[0].shape[0] < rows:
            self._bufs = [torch.empty(rows, n, device=self.device) for n in self.width]
        return self._bufs

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Raw outputs (R, 2) for raw (un-normalised) float32 features (R, 30)."""
        r = x.shape[0]
        if self.device.type != "cpu":  # one pass on the GPU: every row at once, then back
            with torch.inference_mode():
                h = x.to(self.device)
                bufs = self._buffers(max(r, MIN_ROWS))
                return _layers(h, self.w, self.b, bufs, self.activation).cpu()
        out = torch.empty(r, self.width[-1])
        bufs = self._buffers(max(min(self.chunk, r), MIN_ROWS))
        with torch.inference_mode(), flush_denormals():
            for s in range(0, r, self.chunk):
                h = _layers(x[s : s + self.chunk], self.w, self.b, bufs, self.activation)
                out[s : s + h.shape[0]] = h
        return out

    def decide(self, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Table 2's decision for raw features (R, 30): heading in (-pi, pi], state -1, 0 or 1."""
        r = features.shape[0]
        if self._x.shape[0] < r:
            self._x = torch.empty(max(r, 2), self.w[0].shape[0])
        x = self._x[:r]
        x.copy_(torch.from_numpy(np.ascontiguousarray(features)))  # float64 -> float32
        y = self.forward(x).numpy().astype(np.float64)
        heading = y[:, 0] * self.output_scale[0]
        if self.heading_frame == "velocity":
            heading += heading_reference(features)
        heading = wrap(heading)
        state = np.rint(np.clip(y[:, 1] * self.output_scale[1], -1.0, 1.0)).astype(np.int8)
        return heading, state


def wrap(a: np.ndarray) -> np.ndarray:
    """Angles into (-pi, pi] (Table 2), elementwise."""
    a = a - 2.0 * np.pi * np.floor((a + np.pi) / (2.0 * np.pi))  # [-pi, pi)
    return np.where(a <= -np.pi, a + 2.0 * np.pi, a)


# --- the outputs' encoding, the layer loop, the float mode ---------------------------


def heading_reference(features: np.ndarray) -> np.ndarray:
    """The angle the ``"velocity"`` heading frame measures from, per feature row (float64):
    the direction of the robot's last displacement (Table 1's dims 2-3), 0 (+x) where the
    robot did not move (:func:`swarmcore.sensing.displacement_angle`)."""
    vx = np.ascontiguousarray(features[..., F_VX], np.float64)
    vy = np.ascontiguousarray(features[..., F_VY], np.float64)
    return displacement_angle(vx.ravel(), vy.ravel()).reshape(vx.shape)


def targets(
    samples: Samples, heading_scale: float = OUTPUT_SCALE[0], heading_frame: str = "absolute"
) -> np.ndarray:
    """(n, 2) float32: heading / heading_scale and state, the network's outputs in training.

    In the ``"velocity"`` frame the heading is the turn from :func:`heading_reference`, wrapped
    into (-pi, pi]: the wrapped error of a turn is that of the heading it decodes to.
    """
    heading = samples.heading  # float32: heading / heading_scale as before the frame existed
    if heading_frame == "velocity":
        heading = wrap(heading.astype(np.float64) - heading_reference(samples.features))
    y = np.stack([heading / heading_scale, samples.state.astype(np.float64)], axis=1)
    return y.astype(np.float32)


@contextlib.contextmanager
def flush_denormals() -> Iterator[None]:
    """The calling thread's float arithmetic with denormals flushed to zero (FTZ and DAZ).

    Values below 1.2e-38 in float32 have no meaning for a network, but the CPU handles each
    one in microcode. The SELU networks make them: one training step of a trained
    SeLU_NoSAE network took 13.7 ms against 6.1 ms flushed, so such a training ran at 11.5
    and 15.7 ms per step against ~7.5 for the others (2026-12-14), and a SELU network's
    inference took 4.1 against 3.1 us a row. Flushed, SeLU_NoSAE/1's 60 k steps took 453 s
    instead of 954, and all eight trainings of the default config gave the same weights to
    the last bit. The mode is the thread's (MXCSR), so it is turned off on exit: the
    simulator's numba kernels, which run in the same thread as the ``mlp`` strategy's
    network, keep IEEE arithmetic. torch has no getter for the mode, so "off" is what it is
    restored to (the default of every thread).
    """
    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


def _layers(
    h: torch.Tensor,
    ws: list[torch.Tensor],
    bs: list[torch.Tensor],
    bufs: list[torch.Tensor],
    activation: str,
) -> torch.Tensor:
    """Rows ``h`` through the layers (weights (in, out)) into ``bufs``, activations in place
    after every layer but the last (inference only); returns the last buffer's rows.

    Fewer than :data:`MIN_ROWS` rows are padded with zero rows (``bufs`` must hold that many),
    so that a row's result does not depend on the batch it comes in."""
    rows = h.shape[0]
    if rows < MIN_ROWS:
        h = torch.cat([h, h.new_zeros(MIN_ROWS - rows, h.shape[1])])
    last = len(ws) - 1
    for k, (w, b) in enumerate(zip(ws, bs, strict=True)):
        o = bufs[k][: h.shape[0]]
        torch.addmm(b, h, w, out=o)
        if k < last:
            if activation == "relu":
                o.relu_()
            else:
                torch.nn.functional.selu(o, inplace=True)
        h = o
    return h[:rows]


__all__ = [
    "FNN", "LAYERS", "KEEP_PROB", "NET_TYPES", "OUTPUT_SCALE", "Policy", "TrainConfig", "Weights",
    "WeightsError", "flush_denormals", "heading_reference", "init_weights", "learning_rate",
    "load_networks", "load_weights", "parse_net_type", "save_networks", "save_weights",
    "targets", "wrap",
]  # fmt: skip
