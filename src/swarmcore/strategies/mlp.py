"""The learned strategy (paper §4.2-4.3: RNS, RNSE): the network of Fig. 4 decides for every robot.

Each iteration, the Table-1 features of all robots of all live episodes go through the network
in one batched forward pass (:class:`swarmcore.nets.Policy`: torch, float32, inference mode,
one thread per process, chunks of 2048 rows), normalised with the training split's statistics
stored in the weights file (Eq. 2). The heading output is wrapped into (-pi, pi] and the state
output rounded to the nearest of {-1, 0, 1} (docs/design.md §4); the speed is the world's.

The weights are read when the strategy is made, so a bad file fails before any episode runs
(:class:`swarmcore.nets.WeightsError`, one line naming the file). The torch side is built
lazily in each process: :func:`swarmcore.engine.simulate` forks its workers after a warm-up
run, and a pickled strategy carries only numpy arrays.

torch is imported on first use, so that importing the strategies stays cheap.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ..errors import ParameterError
from ..states import DIFFUSION
from .base import Step, Strategy

if TYPE_CHECKING:
    from ..nets import Policy, Weights


@dataclass
class MLP(Strategy):
    """The network strategy. ``weights``: a weights file (or a :class:`~swarmcore.nets.Weights`)."""

    name: ClassVar[str] = "mlp"
    defaults: ClassVar[dict[str, Any]] = {
        "weights": None, "chunk": 2048, "threads": 1, "device": "cpu",
    }  # fmt: skip
    initial_state: ClassVar[int] = DIFFUSION

    def __post_init__(self) -> None:
        super().__post_init__()
        from ..nets import Weights, load_weights
        from ..recipe import check_device

        w = self.params["weights"]
        if w is None:
            raise ParameterError("mlp: weights is required (a file written by swarmcore.nets)")
        self.weights: Weights = w if isinstance(w, Weights) else load_weights(w)
        if isinstance(w, Weights):
            self.params = {**self.params, "weights": "<in memory>"}
        threads = self.params["threads"]
        if not isinstance(threads, int) or threads < 1:
            raise ParameterError(f"threads={threads!r} is out of range (an integer >= 1)")
        check_device(self.params["device"])
        self._policy: Policy | None = None

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_policy"] = None  # torch objects are rebuilt in the process that uses them
        return state

    def policy(self) -> Policy:
        import torch

        from .. import branches
        from ..nets import Policy

        threads = self.params["threads"]
        if torch.get_num_threads() != threads:  # also after numba reset it (numba#9387)
            torch.set_num_threads(threads)
        if self._policy is None:
            self._policy = Policy(
                self.weights, chunk=int(self.params["chunk"]), device=self.params["device"]
            )
            branches.check("the mlp strategy")
        return self._policy

    def decide(self, step: Step) -> None:
        policy = self.policy()
        feat = step.feat
        n_ep, n_rob, n_feat = feat.shape
        if step.active.all():
            heading, state = policy.decide(feat.reshape(n_ep * n_rob, n_feat))
            step.heading[...] = heading.reshape(n_ep, n_rob)
            step.next_state[...] = state.reshape(n_ep, n_rob)
            step.speed[...] = step.world.speed
            return
        live = np.flatnonzero(step.active)
        heading, state = policy.decide(feat[live].reshape(len(live) * n_rob, n_feat))
        step.heading[live] = heading.reshape(len(live), n_rob)
        step.next_state[live] = state.reshape(len(live), n_rob)
        step.speed[live] = step.world.speed


# --- benchmark (docs/design.md §9) --------------------------------------------------------------
