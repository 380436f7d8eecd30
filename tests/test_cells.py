"""A sweep cell's episodes file."""

from __future__ import annotations

import numpy as np
import pandas as pd

from swarmcore import cells


def test_cell_episodes_csv_is_byte_for_byte_what_pandas_writes(tmp_path):
    """write_episodes replaces pandas' to_csv in the sweep jobs: same bytes, censored included."""
    g = np.random.default_rng(3)
    n = 300
    maps = np.repeat(np.arange(12), 25)[:n]
    runs = np.tile(np.arange(25), 12)[:n]
    iterations = g.integers(1, 3001, n).astype(np.int64)
    censored = g.random(n) < 0.2
    iterations[censored] = 3000
    cells.write_episodes(tmp_path / "ours.csv", maps, runs, iterations, censored)
    frame = {"map": maps, "run": runs, "iterations": iterations, "censored": censored}
    pd.DataFrame(frame).to_csv(tmp_path / "pandas.csv", index=False)
    assert censored.any() and not censored.all()
    assert (tmp_path / "ours.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    back = pd.read_csv(tmp_path / "ours.csv")
    assert back["censored"].dtype == bool and back["censored"].sum() == censored.sum()
