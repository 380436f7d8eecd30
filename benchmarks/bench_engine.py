"""Throughput of the hand-written strategies (docs/design.md §9).

    python benchmarks/bench_engine.py

The same measurement as ``swarmcore bench``, plus the population sweep of PFSMS, written to
``benchmarks/out/engine.json``. Best of several repeats; the load average is recorded beside.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from swarmcore import bench
from swarmcore.io import write_json


def main() -> None:
    out = {"by_strategy": bench.run(), "pfsms_by_population": []}
    for robots in (25, 50, 100, 200):
        out["pfsms_by_population"].append(bench.bench_strategy("pfsms", robots=robots, repeats=2))
    out["loadavg_end"] = list(os.getloadavg())
    path = Path(__file__).parent / "out" / "engine.json"
    write_json(path, out)
    json.dump(out, sys.stdout, indent=1)


if __name__ == "__main__":
    main()
