"""The robot's three states of the paper (Table 1, dim 0), one code each.

A robot searches (follows the fitness field toward a target), diffuses (spreads away from
crowded places when the field tells it nothing) or processes a target (stays on it for the
collection time). Sensing encodes them as a feature, strategies choose the next one, and the
action kernel keeps a processing robot where it is.
"""

from __future__ import annotations

SEARCH = -1
PROCESSING = 0
DIFFUSION = 1
