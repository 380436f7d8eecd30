"""The command line: ``swarmcore simulate | render | bench | store`` (docs/design.md §8).

Bad input ends with one line naming the field and what is allowed, exit status 2, and no
partial output: every numeric option has a range, an output path is checked before any work
(its folder exists and is writable, it is not a folder, its suffix is one the command
writes), a run whose arrays would not fit in memory is refused up front, and options are
never abbreviated (``--robot`` is not ``--robots``). Outputs get the mode a plain ``open``
gives (0666 less the umask).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import warnings
from pathlib import Path
from typing import Any

from .io import atomic_write, give_plain_mode

EXIT_USAGE = 2


class UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, not argparse's usage block
        raise UsageError(message)


#: The largest value each count option takes: far beyond the paper's scale (200 robots, 50
#: targets, 40 x 25 episodes), small enough that a typo cannot ask for hours or terabytes.
LIMITS = {
    "robots": 10_000, "targets": 10_000, "collect": 10_000, "obstacles": 100_000,
    "seed": 2**32 - 1, "maps": 100_000, "runs-per-map": 100_000, "max-iters": 1_000_000,
    "workers": 256, "map": 2**31 - 1, "run": 2**31 - 1, "every": 10_000, "repeats": 100,
}  # fmt: skip
#: Output suffixes per command.
SUFFIXES = {"simulate": (".csv",), "render": (".png", ".pdf"), "gif": (".gif",)}
#: Bytes per robot of one live episode in the engine's arrays (features, positions,
#: velocities, states, memory, outputs; measured from the arrays' dtypes), times a margin.
BYTES_PER_ROBOT = 2 * (30 * 8 + 40 * 8)


def _int_in(lo: int, field: str):
    hi = LIMITS[field]

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{field} must be an integer from {lo} to {hi}, got {text!r}"
            ) from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(
                f"{field} must be an integer from {lo} to {hi}, got {v}"
            )
        return v

    return parse


def _spacing(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not 0 <= v <= 1000:  # also NaN and inf; 1000 is the map's side
        raise argparse.ArgumentTypeError(
            f"grid-spacing must be a number from 0 to 1000 (the map's side), got {text!r}"
        )
    return v


def _output(path: Path | None, suffixes: tuple[str, ...]) -> None:
    """Refuse an output path that cannot be written, before any work is done."""
    if path is None:
        return
    if path.suffix.lower() not in suffixes:
        raise UsageError(f"--out {path}: the suffix must be {' or '.join(suffixes)}")
    if path.is_dir():
        raise UsageError(f"--out {path}: is a folder, not a file")
    parent = path.parent
    if not parent.is_dir():
        what = "is not a folder" if parent.exists() else "does not exist"
        raise UsageError(f"--out {path}: {parent} {what}")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"--out {path}: the folder {parent} is not writable")
    if path.exists() and not os.access(path, os.W_OK):
        raise UsageError(f"--out {path}: the file is not writable")


def _fits_in_memory(robots: int, episodes: int) -> None:
    """Refuse a run whose live arrays would not fit in this machine's memory."""
    need = robots * episodes * BYTES_PER_ROBOT  # the workers split the episodes between them
    try:
        have = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError):  # pragma: no cover - not on Linux
        return
    if need > have / 2:
        raise UsageError(
            f"{robots} robots in {episodes} episodes (maps x runs-per-map) need about "
            f"{need / 2**30:.3g} GiB, more than half of this machine's {have / 2**30:.1f} GiB: "
            "run fewer episodes at a time"
        )


def _world_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--robots", type=_int_in(1, "robots"), default=50, help="population N (default 50)"
    )
    p.add_argument(
        "--targets", type=_int_in(1, "targets"), default=10, help="targets M (default 10)"
    )
    p.add_argument(
        "--collect", type=_int_in(1, "collect"), default=10, help="work units a target needs"
    )
    p.add_argument(
        "--obstacles", type=_int_in(0, "obstacles"), default=0, help="1 x 1 obstacle cells"
    )
    p.add_argument(
        "--grid-spacing", type=_spacing, default=None,
        help="spacing of the start grid (default: swarmcore.world.World's)",
    )  # fmt: skip
    p.add_argument("--seed", type=_int_in(0, "seed"), default=0, help="base seed of maps and runs")


def build_parser() -> argparse.ArgumentParser:
    from .strategies import names

    parser = _Parser(prog="swarmcore", description=__doc__.splitlines()[0], allow_abbrev=False)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sim = sub.add_parser(
        "simulate", allow_abbrev=False, help="run episodes of one strategy; last line: JSON summary"
    )
    sim.add_argument(
        "--strategy", required=True, choices=names(), metavar="{" + ",".join(names()) + "}"
    )
    sim.add_argument("--weights", type=Path, default=None, help="network weights (strategy mlp)")
    _world_args(sim)
    sim.add_argument("--maps", type=_int_in(1, "maps"), default=40)
    sim.add_argument("--runs-per-map", type=_int_in(1, "runs-per-map"), default=25)
    sim.add_argument("--max-iters", type=_int_in(1, "max-iters"), default=3000)
    sim.add_argument("--workers", type=_int_in(1, "workers"), default=2)
    sim.add_argument("--out", type=Path, default=None, help="CSV with one row per episode")

    ren = sub.add_parser(
        "render", allow_abbrev=False, help="draw a world like the paper's Fig. 2 / Fig. 8"
    )
    _world_args(ren)
    ren.add_argument("--map", type=_int_in(0, "map"), default=0, help="map index under the seed")
    ren.add_argument("--out", type=Path, default=None, help="PNG or PDF (GIF with --gif) to write")
    ren.add_argument("--gif", action="store_true", help="animate one episode of --strategy instead")
    ren.add_argument("--strategy", default="pfsms", help="strategy of the animated episode")
    ren.add_argument("--weights", default=None, help="network weights (strategy mlp)")
    ren.add_argument("--run", type=_int_in(0, "run"), default=0, help="run index on the map")
    ren.add_argument(
        "--every", type=_int_in(1, "every"), default=2, help="draw every k-th iteration"
    )

    sto = sub.add_parser("store", allow_abbrev=False, help="check or trace a results tree")
    act = sto.add_subparsers(dest="action", required=True, parser_class=_Parser)
    ver = act.add_parser(
        "verify", allow_abbrev=False,
        help="check every stored artefact and published copy against its provenance record",
    )  # fmt: skip
    ver.add_argument("--results", type=Path, default=Path("results"), help="default: results")
    ver.add_argument(
        "--repair", action="store_true",
        help="remove what differs and everything made from it, for snakemake to rebuild",
    )  # fmt: skip
    tra = act.add_parser(
        "trace", allow_abbrev=False,
        help="where a published file comes from: artefacts, config, seeds, code, checked",
    )  # fmt: skip
    tra.add_argument(
        "file", type=Path, help="a file under results/, e.g. results/tables/table4.csv"
    )
    tra.add_argument("--results", type=Path, default=Path("results"), help="default: results")
    tra.add_argument("--json", action="store_true", help="the chain as JSON instead of a tree")

    ben = sub.add_parser(
        "bench", allow_abbrev=False, help="throughput in robot-steps per second, as JSON"
    )
    ben.add_argument(
        "--strategies", default=None, help="comma-separated (default: all hand-written)"
    )
    ben.add_argument("--robots", type=_int_in(1, "robots"), default=50)
    ben.add_argument("--maps", type=_int_in(1, "maps"), default=40)
    ben.add_argument("--runs-per-map", type=_int_in(1, "runs-per-map"), default=25)
    ben.add_argument("--workers", type=_int_in(1, "workers"), default=2)
    ben.add_argument("--repeats", type=_int_in(1, "repeats"), default=3)
    return parser


def _simulate(a: argparse.Namespace) -> None:
    from .engine import simulate

    if a.strategy == "mlp" and a.weights is None:
        raise UsageError("--weights is required for strategy mlp (a network weights file)")
    if a.strategy != "mlp" and a.weights is not None:
        raise UsageError(f"--weights applies to strategy mlp only, not {a.strategy}")
    _output(a.out, SUFFIXES["simulate"])
    _fits_in_memory(a.robots, a.maps * a.runs_per_map)
    res = simulate(
        a.strategy, world=_world(a, max_iters=a.max_iters), maps=a.maps,
        runs_per_map=a.runs_per_map, seed=a.seed, workers=a.workers, weights=a.weights,
    )  # fmt: skip
    if a.out is not None:
        import pandas as pd

        df = pd.DataFrame(
            {
                "map": res.maps,
                "run": res.runs,
                "iterations": res.iterations,
                "censored": res.censored,
            }
        )
        atomic_write(a.out, lambda p: df.to_csv(p, index=False))
        give_plain_mode(a.out)
    print(json.dumps(res.summary()))


def _world(a: argparse.Namespace, **over: int) -> Any:
    from .world import World

    if a.grid_spacing is not None:
        over["grid_spacing"] = a.grid_spacing
    return World(robots=a.robots, targets=a.targets, collect=a.collect, obstacles=a.obstacles,
                 **over)  # fmt: skip


def _render(a: argparse.Namespace) -> None:
    from .render import render_episode, render_world
    from .strategies import make, names

    world = _world(a)
    if not a.gif:
        if a.weights is not None or a.strategy != "pfsms":
            raise UsageError("--strategy and --weights apply to --gif only")
        out = a.out or Path("world.png")
        _output(out, SUFFIXES["render"])
        render_world(world, seed=a.seed, map_index=a.map, out=out)
        give_plain_mode(out)
        info = {"out": str(out), "robots": a.robots, "targets": a.targets, "obstacles": a.obstacles}
        print(json.dumps(info))
        return
    if a.strategy not in names():
        raise UsageError(f"--strategy {a.strategy!r} is not known (allowed: {', '.join(names())})")
    if (a.strategy == "mlp") != (a.weights is not None):
        raise UsageError("--weights is required for strategy mlp, and only for it")
    out = a.out or Path("episode.gif")
    if out.suffix.lower() != ".gif":
        raise UsageError(f"--out {out}: an animation is written as .gif")
    _output(out, SUFFIXES["gif"])
    params = {"weights": a.weights} if a.weights is not None else {}
    its = render_episode(
        world, make(a.strategy, **params), out, seed=a.seed, map_index=a.map, run=a.run,
        every=a.every,
    )  # fmt: skip
    give_plain_mode(out)
    print(json.dumps({"out": str(out), "strategy": a.strategy, "iterations": its}))


def _bench(a: argparse.Namespace) -> None:
    from . import bench
    from .strategies import REGISTRY

    names = a.strategies.split(",") if a.strategies else None
    for n in names or []:
        if n not in REGISTRY:
            raise UsageError(
                f"strategies: {n!r} is not known (allowed: {', '.join(sorted(REGISTRY))})"
            )
    out = bench.run(names, robots=a.robots, maps=a.maps, runs_per_map=a.runs_per_map,
                    workers=a.workers, repeats=a.repeats)  # fmt: skip
    print(json.dumps(out))


def _store(a: argparse.Namespace) -> int:
    from . import audit

    if a.action == "verify":
        if not (a.results / "store").is_dir():
            raise UsageError(f"--results {a.results}: no store folder in it")
        rep = audit.verify(a.results, repair=a.repair)
        for f in rep.findings:
            print(f"differs: {f}")
        for r in rep.removed:
            print(f"removed: {r}")
        print(
            f"{rep.artefacts} stored artefacts, {rep.published} published files checked: "
            + ("all match their records" if rep.ok else f"{len(rep.findings)} differ")
            + (" (run snakemake again to rebuild what was removed)" if rep.removed else "")
        )
        return 0 if rep.ok else 1
    tree = audit.trace(a.file, a.results)
    print(json.dumps(tree, indent=1, sort_keys=True) if a.json else audit.format_trace(tree))
    return 0 if not audit.trace_broken(tree) else 1


def main(argv: list[str] | None = None) -> int:
    from .errors import ParameterError, UnknownStrategyError

    try:
        args = build_parser().parse_args(argv)
        with warnings.catch_warnings():  # torch's, around a weights file's one-line error
            warnings.simplefilter("ignore")
            commands = {"simulate": _simulate, "render": _render, "bench": _bench, "store": _store}
            rc = commands[args.command](args)
    except (UsageError, ParameterError, UnknownStrategyError, FileNotFoundError) as exc:
        print(f"swarmcore: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    return rc or 0


if __name__ == "__main__":
    sys.exit(main())
