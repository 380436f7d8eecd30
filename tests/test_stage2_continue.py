"""benchmarks/stage2_continue.py: a run rebuilt after G generations goes on as the longer run."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from swarmcore.gfwa import GFWA, run_budget

_path = Path(__file__).resolve().parents[1] / "benchmarks" / "stage2_continue.py"
_spec = importlib.util.spec_from_file_location("stage2_continue", _path)
continuation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(continuation)

CENTRE = np.random.default_rng(1).normal(size=6)


def noisy(X: np.ndarray, block: int = 0, blocks: int = 1) -> np.ndarray:
    """A sphere with noise drawn per block, so that which blocks are asked matters."""
    X = np.atleast_2d(X)
    noise = np.random.default_rng([block, blocks]).normal(scale=0.05, size=len(X))
    return ((X - CENTRE) ** 2).sum(axis=1) + noise


def run(spec: dict, generations: int) -> tuple[GFWA, list[np.ndarray]]:
    protocol = spec["protocol"]
    kw = {"challengers": 3, "confirm_blocks": 4} if protocol == "raced" else {}
    opt = GFWA(np.zeros(6), budget=run_budget(protocol, generations, spec["sparks"], **kw),
               amplitude=spec["amplitude"], sparks=spec["sparks"], sigma=spec["sigma"],
               seed=spec["seed"], protocol=protocol, **kw)  # fmt: skip
    fireworks: list[np.ndarray] = []
    while not opt.done:
        opt.tell(noisy(opt.ask(), opt.block, opt.blocks))
        while len(fireworks) < len(opt.history):
            fireworks.append(opt.x.copy())
    return opt, fireworks


@pytest.mark.parametrize("protocol", ["fixed", "resampled", "raced"])
def test_a_rebuilt_run_goes_on_as_the_longer_run(protocol: str) -> None:
    spec = {"protocol": protocol, "amplitude": 0.4, "sparks": 11, "sigma": 0.2, "seed": 3}
    if protocol == "raced":
        spec["race"] = {"challengers": 3, "blocks": 4}
    long_run, long_fireworks = run(spec, 9)
    short, _ = run(spec, 4)
    history = short.history
    value = history[4]["best"]
    opt = continuation.rebuild(spec, np.zeros(6), short.x, [r["amplitude"] for r in history],
                               value, 4, 9)  # fmt: skip
    seen: list[np.ndarray] = []
    continuation.run_to(opt, noisy, lambda o: seen.append(o.x.copy()))
    assert len(seen) == 5
    assert np.array_equal(seen[-1], long_fireworks[9])
    for got, want in zip(seen, long_fireworks[5:], strict=True):
        assert np.array_equal(got, want)
    later = long_fireworks[4:]
    moved = [not np.array_equal(a, b) for a, b in zip(later, later[1:], strict=False)]
    assert any(moved), "the check needs a run that accepts something after generation 4"
    if protocol == "fixed":
        assert opt.fx == long_run.history[9]["best"]


def test_a_wrong_random_stream_is_noticed() -> None:
    """Without the explosions drawn the continuation asks other sparks: the check can fail."""
    spec = {"protocol": "raced", "amplitude": 0.4, "sparks": 11, "sigma": 0.2, "seed": 3,
            "race": {"challengers": 3, "blocks": 4}}  # fmt: skip
    _, long_fireworks = run(spec, 9)
    short, _ = run(spec, 4)
    amps = [r["amplitude"] for r in short.history]
    opt = continuation.rebuild(spec, np.zeros(6), short.x, amps, 0.0, 0, 9)
    opt.x, opt.generation = short.x.copy(), 4  # state of generation 4, stream of generation 0
    opt.evaluations = 1 + opt.per_generation * 4
    opt.amplitude = amps[4]
    continuation.run_to(opt, noisy)
    assert not np.array_equal(opt.x, long_fireworks[9])
