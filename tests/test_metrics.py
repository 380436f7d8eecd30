"""The per-cell measures: the setting a cell's world stands for."""

from __future__ import annotations

import numpy as np

from swarmcore import metrics
from swarmcore.world import World


def test_setting_value_reads_worlds_default_for_a_field_left_out():
    assert metrics.setting_value({"robots": 75}, "robots") == 75
    assert type(metrics.setting_value({"robots": np.int64(75)}, "robots")) is int
    assert metrics.setting_value({}, "obstacle_push") == World().obstacle_push
    assert metrics.setting_value({"obstacle_push": 3}, "obstacle_push") == 3
    world = {"obstacles": 100, "obstacle_push": 3.0, "obstacle_lookahead": 2.0, "robots": 5}
    assert metrics.without_obstacles(world) == {"obstacles": 0, "robots": 5}
