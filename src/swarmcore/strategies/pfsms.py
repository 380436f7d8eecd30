"""PFSMS, the target strategy: a probabilistic finite state machine (paper §3.3, Fig. 3).

PFSMS is a pure function of the 30-D feature vector of Table 1 (its 4 random numbers
included) and returns Table 2's output, the next heading in (-pi, pi] and the next state.
That makes it the black box that the networks of stage 1 imitate.

The rules follow the calibrated reconstruction "v3" of docs/world.md §2.4, with two
changes:

* purity: the hold probability is ``P_ini ** (t + 1)`` where t is feature dim 1, the
  iterations the state has persisted, which the engine keeps for every strategy alike
  (reset to 0 when the state changes, +1 when it stays). A state-change draw that lands on
  the state the robot is already in therefore does not restart the hold clock (measured:
  no difference in mI at 1000 episodes);
* target processing ends with its target: a robot in the processing state that no longer
  finds a target (the target vanished) makes the state-change decision of rule 5 at once
  instead of holding the label and taking search steps (docs/world.md §2.5 left
  this open). A crowded cluster around a collected target then diffuses outward. With the
  v3 reading, mI at 50 robots / 10 targets was 160.7 (dI 34.4) and 263.9 at 50 targets,
  8-12% above the paper; with this rule 155.3 (30.3) and 233.4 (paper 148.4 and 236.5).

Per robot, in order:

1. Own target (found and within r_t): target processing, stay (the action kernel collects).
2. A neighbour's target: target processing, head straight for it.
3. First decision (no history yet): diffusion, heading into the least crowded sector.
4. Hold test ``R1 < P_ini ** (t + 1)`` (not for processing without a target): keep the
   state; diffusion keeps its heading, search takes a search step.
5. Otherwise a state change: ``Pd = 0`` if n <= T_b else ``1 - T_b / n`` (n neighbours, T_b
   the diffusion threshold); ``R2 < Pd`` enters diffusion into the least crowded sector,
   else search with a search step.

Search step: g from triangulation (self, best and worst neighbour; self, the neighbour and
the worst record with one neighbour; self and the best and worst records with none), or the
previous heading when the samples carry no gradient; ``d = 0.9 g + 0.1 u`` with more than one
neighbour (u a random unit vector), else ``d = w v_prev + (1 - w) g``.

Random numbers: R1 = dim 26 (hold), R2 = dim 27 (diffusion or search), R3 = dim 28 (angles),
R4 = dim 29 (tie among equally crowded sectors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numba as nb

from ..sensing import (
    F_DOWN,
    F_FIT,
    F_FOUND,
    F_HBEST_F,
    F_HBEST_X,
    F_HBEST_Y,
    F_HIST_N,
    F_HWORST_F,
    F_HWORST_X,
    F_HWORST_Y,
    F_LEFT,
    F_NB,
    F_NBEST_F,
    F_NBEST_X,
    F_NBEST_Y,
    F_NWORST_F,
    F_NWORST_X,
    F_NWORST_Y,
    F_RAND,
    F_RIGHT,
    F_STATE,
    F_TGT_X,
    F_TGT_Y,
    F_TSTATE,
    F_UP,
    F_VX,
    F_VY,
)  # fmt: skip
from ..states import DIFFUSION, PROCESSING, SEARCH
from .base import Step, Strategy
from .common import (
    NO_TARGET,
    TWO_PI,
    fast_atan2,
    least_crowded_heading,
    target_rule,
    triangulate,
    wrap_heading,
)

#: The paper's §3.3 / §5.1 values.
DEFAULTS = {"p_ini": 0.9997, "w": 0.55, "t_b": 2.3}


@nb.njit(inline="always", cache=True)
def _search_heading(f, w, r_angle):
    n = f[F_NB]
    if n >= 2:
        gx, gy, ok = triangulate(
            0.0, 0.0, f[F_FIT],
            f[F_NBEST_X], f[F_NBEST_Y], f[F_NBEST_F],
            f[F_NWORST_X], f[F_NWORST_Y], f[F_NWORST_F],
        )  # fmt: skip
    elif n == 1:
        gx, gy, ok = triangulate(
            0.0, 0.0, f[F_FIT],
            f[F_NBEST_X], f[F_NBEST_Y], f[F_NBEST_F],
            f[F_HWORST_X], f[F_HWORST_Y], f[F_HWORST_F],
        )  # fmt: skip
    else:
        gx, gy, ok = triangulate(
            0.0, 0.0, f[F_FIT],
            f[F_HBEST_X], f[F_HBEST_Y], f[F_HBEST_F],
            f[F_HWORST_X], f[F_HWORST_Y], f[F_HWORST_F],
        )  # fmt: skip
    vx = f[F_VX]
    vy = f[F_VY]
    vn = math.sqrt(vx * vx + vy * vy)
    if vn > 0.0:
        vx /= vn
        vy /= vn
    if not ok:
        gx = vx
        gy = vy
    if n > 1:
        a = TWO_PI * r_angle
        dx = 0.9 * gx + 0.1 * math.cos(a)
        dy = 0.9 * gy + 0.1 * math.sin(a)
    else:
        dx = w * vx + (1.0 - w) * gx
        dy = w * vy + (1.0 - w) * gy
    if dx * dx + dy * dy < 1e-18:
        return wrap_heading(TWO_PI * r_angle)
    return wrap_heading(fast_atan2(dy, dx))


@nb.njit(inline="always", cache=True)
def decide(f, p_ini, w, t_b, target_radius):
    """PFSMS on one feature row: returns (heading in (-pi, pi], next state)."""
    r1 = f[F_RAND]
    r2 = f[F_RAND + 1]
    r3 = f[F_RAND + 2]
    r4 = f[F_RAND + 3]
    state = int(f[F_STATE])
    vx = f[F_VX]
    vy = f[F_VY]
    mode, heading = target_rule(f[F_FOUND], f[F_TGT_X], f[F_TGT_Y], vx, vy, target_radius)
    if mode != NO_TARGET:  # rules 1-2: collect, or head for a neighbour's target
        return heading, PROCESSING
    if f[F_HIST_N] == 0.0:  # rule 3
        return least_crowded_heading(f[F_UP], f[F_DOWN], f[F_LEFT], f[F_RIGHT], r3, r4), DIFFUSION
    if state != PROCESSING and r1 < p_ini ** (f[F_TSTATE] + 1.0):  # rule 4
        if state == DIFFUSION:
            if vx == 0.0 and vy == 0.0:
                return least_crowded_heading(
                    f[F_UP], f[F_DOWN], f[F_LEFT], f[F_RIGHT], r3, r4
                ), state
            return wrap_heading(fast_atan2(vy, vx)), state
        return _search_heading(f, w, r3), state
    n = f[F_NB]  # rule 5
    pd = 0.0 if n <= t_b else 1.0 - t_b / n
    if r2 < pd:
        return least_crowded_heading(f[F_UP], f[F_DOWN], f[F_LEFT], f[F_RIGHT], r3, r4), DIFFUSION
    return _search_heading(f, w, r3), SEARCH


@nb.njit(cache=True)
def decide_all(
    feat, active, p_ini, w, t_b, target_radius, speed, out_heading, out_state, out_speed
):
    """PFSMS for every robot of every episode: feat (E, N, 30) -> heading, state, speed."""
    n_ep, n_rob, _ = feat.shape
    for e in range(n_ep):
        if not active[e]:
            continue
        for i in range(n_rob):
            h, s = decide(feat[e, i], p_ini, w, t_b, target_radius)
            out_heading[e, i] = h
            out_state[e, i] = s
            out_speed[e, i] = speed


@dataclass
class PFSMS(Strategy):
    name: ClassVar[str] = "pfsms"
    defaults: ClassVar[dict[str, Any]] = dict(DEFAULTS)

    def decide(self, step: Step) -> None:
        p = self.params
        w = step.world
        decide_all(
            step.feat, step.active, float(p["p_ini"]), float(p["w"]), float(p["t_b"]),
            w.target_radius, w.speed, step.heading, step.next_state, step.speed,
        )  # fmt: skip
