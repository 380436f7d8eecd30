"""The training recipe of stage 1 (§4.2.2-4.2.3, Eq. 3): the four network types, Eq. 3's
learning rate and :class:`TrainConfig`, everything that determines one training run.

Kept apart from :mod:`swarmcore.nets` (the network and its training, on torch) so that a
config can be checked without importing torch: the workflow validates ``train.config``
when it plans, in every Snakemake call. Where the paper is silent, see :mod:`swarmcore.nets`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from .errors import ParameterError

#: §4.2.3: the keep probability of dropout per activation.
KEEP_PROB = {"relu": 0.98, "selu": 0.97}
#: The paper's four network types (§4.2.3) -> (activation, SAE pre-training).
NET_TYPES = {
    "ReLU_NoSAE": ("relu", False),
    "ReLU_SAE": ("relu", True),
    "SeLU_NoSAE": ("selu", False),
    "SeLU_SAE": ("selu", True),
}
#: Where the paper is silent: under the wrapped heading error, the bound on the heading
#: output, in periods either side of 0, past which the loss grows (``training._branch_penalty``);
#: None: no bound. SELU networks without pre-training drift away from the principal period
#: without it; ReLU networks do not, and are trained as without it (see ``swarmcore.nets``).
HEADING_BOUND = {"relu": None, "selu": 2.0}
#: Eq. 3.
LR_MAX, LR_MIN, LR_DECAY = 3e-3, 1e-6, 1e5
#: Targets are (heading / pi, state): see :mod:`swarmcore.nets`.
OUTPUT_SCALE = (math.pi, 1.0)
#: What the heading output is measured from (where the paper is silent, see
#: :mod:`swarmcore.nets`): "absolute", the map's +x axis; "velocity", the robot's own last
#: displacement (Table 1's dims 2-3; +x when it did not move), i.e. the output is a turn.
HEADING_FRAMES = ("absolute", "velocity")


def parse_net_type(name: str) -> tuple[str, bool]:
    """``'ReLU_NoSAE'`` (any case) -> ``('relu', False)``."""
    for key, value in NET_TYPES.items():
        if key.lower() == str(name).lower():
            return value
    raise ParameterError(f"net_type={name!r} is not known (allowed: {', '.join(NET_TYPES)})")


def learning_rate(
    count: int, lr_max: float = LR_MAX, lr_min: float = LR_MIN, decay: float = LR_DECAY
) -> float:
    """Eq. 3: lr = lr_min + (lr_max - lr_min) * exp(-count / decay_factor)."""
    return lr_min + (lr_max - lr_min) * math.exp(-count / decay)


#: Where torch runs a training or a network's forward pass.
DEVICES = ("cpu", "cuda")


def check_device(device: str) -> None:
    """:class:`ParameterError` unless ``device`` is one of :data:`DEVICES`."""
    if device not in DEVICES:
        raise ParameterError(f"device={device!r} is not known (allowed: {', '.join(DEVICES)})")


@dataclass(frozen=True)
class TrainConfig:
    """Everything that determines one training run (§4.2.2-4.2.3); defaults are the paper's."""

    net_type: str = "ReLU_NoSAE"
    seed: int = 0
    max_steps: int = 1_000_000  # "maximum number of iterations is 1e6"
    batch: int = 500
    lr_max: float = LR_MAX
    lr_min: float = LR_MIN
    lr_decay: float = LR_DECAY
    eval_every: int = 1000  # validation error and checkpoint every K steps
    patience: int | None = None  # stop after this many evaluations without improvement
    sae_steps: int = 20_000  # per hidden layer, SAE types only (the paper is silent)
    heading_scale: float = OUTPUT_SCALE[0]  # the heading target is heading / heading_scale
    heading_error: str = "plain"  # "plain" (pred - y) or "wrapped" (the angular difference)
    heading_frame: str = "absolute"  # one of HEADING_FRAMES
    threads: int = 1
    device: str | None = None  # None or "cpu": the CPU; "cuda": torch's first GPU

    def __post_init__(self) -> None:
        parse_net_type(self.net_type)
        for name in ("max_steps", "batch", "eval_every", "threads"):
            if getattr(self, name) < 1:
                raise ParameterError(
                    f"{name}={getattr(self, name)} is out of range (an integer >= 1)"
                )
        if self.sae_steps < 0:
            raise ParameterError(f"sae_steps={self.sae_steps} is out of range (an integer >= 0)")
        if self.heading_error not in ("plain", "wrapped"):
            raise ParameterError(
                f"heading_error={self.heading_error!r} is not known (allowed: plain, wrapped)"
            )
        if self.heading_frame not in HEADING_FRAMES:
            raise ParameterError(
                f"heading_frame={self.heading_frame!r} is not known "
                f"(allowed: {', '.join(HEADING_FRAMES)})"
            )
        if not self.heading_scale > 0:
            raise ParameterError(f"heading_scale={self.heading_scale} is out of range (> 0)")
        if self.device is not None:
            check_device(self.device)
        if self.patience is not None and self.patience < 1:
            raise ParameterError(
                f"patience={self.patience} is out of range (an integer >= 1 or None)"
            )

    def identity(self) -> dict[str, Any]:
        """The fields that must match for a checkpoint to be resumed (not threads, device)."""
        d = asdict(self)
        d.pop("threads")
        d.pop("device")
        return d
