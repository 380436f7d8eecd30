"""Random streams that do not depend on how episodes are batched or spread over workers.

Every random number the simulator uses is a pure function of
``(episode key, iteration, robot, slot)``: a counter-based generator built from the
SplitMix64 finaliser. An episode's key derives from declared values only
(base seed, experiment, setting, map, run) through :class:`numpy.random.SeedSequence`,
so the same config gives the same numbers on any number of workers, in any order, with
or without compaction of finished episodes.

Slots: 0-3 are the four random numbers of the paper's Table 1 (dims 26-29); strategies
draw their own numbers from slots >= 8 (see each strategy's docstring).
"""

from __future__ import annotations

import numba as nb
import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
_INV53 = 1.0 / 9007199254740992.0  # 2**-53


@nb.njit(inline="always", cache=True)
def _mix(z: np.uint64) -> np.uint64:
    z = z + _GOLDEN
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@nb.njit(inline="always", cache=True)
def robot_stream(key: np.uint64, it: int, robot: int) -> np.uint64:
    """The state shared by all slots of one robot at one iteration (see :func:`uniform`)."""
    return _mix(_mix(np.uint64(key) ^ np.uint64(it)) ^ np.uint64(robot))


@nb.njit(inline="always", cache=True)
def uniform_at(base: np.uint64, slot: int) -> float:
    """U[0, 1) for one slot of a :func:`robot_stream`; equals ``uniform(key, it, robot, slot)``."""
    return float(_mix(np.uint64(base) ^ np.uint64(slot)) >> _S11) * _INV53


@nb.njit(inline="always", cache=True)
def uniform(key: np.uint64, it: int, robot: int, slot: int) -> float:
    """U[0, 1) for (episode key, iteration, robot, slot); 53 random bits."""
    return uniform_at(robot_stream(key, it, robot), slot)


def episode_keys(seed: int, *labels: int, count: int) -> np.ndarray:
    """``count`` uint64 keys for consecutive runs under ``(seed, *labels)``.

    The i-th key is a function of ``(seed, *labels, i)`` only.
    """
    out = np.empty(count, dtype=np.uint64)
    for i in range(count):
        ss = np.random.SeedSequence(entropy=int(seed), spawn_key=(*map(int, labels), i))
        out[i] = ss.generate_state(1, dtype=np.uint64)[0]
    return out


def stream(seed: int, *labels: int) -> np.random.Generator:
    """A numpy Generator for set-up work (maps, obstacles) keyed by declared values."""
    return np.random.default_rng(
        np.random.SeedSequence(entropy=int(seed), spawn_key=tuple(map(int, labels)))
    )
