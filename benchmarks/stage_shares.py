"""Each stage's share of a finished build, from its ``benchmark:`` files (docs/design.md §6).

Snakemake writes one ``results/benchmarks/<rule>/<key>.tsv`` per job of a rule that has a
``benchmark:`` directive; its first column is the job's wall time in seconds. This script
sums them by stage: the data set, the trainings, the cells of the hand-written strategies,
the cells of the learned ones (RNS, RNSE and Table 3's networks: a cell whose provenance
record names a weights file among its inputs) and the evolutions. The sum is job time, not
wall time: with two cores busy the wall time is about half of it.

    .venv/bin/python benchmarks/stage_shares.py [--results results]

A report of a build, not a test.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections import defaultdict
from pathlib import Path

STAGES = {"dataset": "data set", "train": "trainings", "evolve": "evolutions"}


def job_seconds(tsv: Path) -> float:
    with tsv.open() as f:
        rows = list(csv.reader(f, delimiter="\t"))
    return float(rows[1][0])


def stage_of(rule: str, key: str, results: Path) -> str:
    if rule != "cell":
        return STAGES.get(rule, rule)
    record = json.loads((results / "store" / "cell" / key / "provenance.json").read_text())
    learned = any(Path(p).name == "weights.pt" for p in record.get("inputs", {}))
    return "learned cells" if learned else "hand-written cells"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=Path("results"))
    args = ap.parse_args()
    jobs: dict[str, list[float]] = defaultdict(list)
    for tsv in sorted((args.results / "benchmarks").glob("*/*.tsv")):
        jobs[stage_of(tsv.parent.name, tsv.stem, args.results)].append(job_seconds(tsv))
    total = sum(sum(v) for v in jobs.values())
    print("| stage | jobs | job-min | longest job (s) |")
    print("| --- | --- | --- | --- |")
    for stage, secs in sorted(jobs.items(), key=lambda kv: -sum(kv[1])):
        print(f"| {stage} | {len(secs)} | {sum(secs) / 60:.1f} | {max(secs):.0f} |")
    print(f"| all | {sum(map(len, jobs.values()))} | {total / 60:.1f} | |")


if __name__ == "__main__":
    main()
