"""The command line: ``swarmcore simulate | render | bench`` (docs/design.md §8).

Bad input ends with one line naming the field and what is allowed, exit status 2, and no
partial output.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from .io import atomic_write

EXIT_USAGE = 2


class UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, not argparse's usage block
        raise UsageError(message)


def _at_least(lo: int, field: str):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{field} must be an integer >= {lo}, got {text!r}"
            ) from None
        if v < lo:
            raise argparse.ArgumentTypeError(f"{field} must be an integer >= {lo}, got {v}")
        return v

    return parse


def _spacing(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not v >= 0:  # also NaN
        raise argparse.ArgumentTypeError(f"grid-spacing must be a number >= 0, got {text!r}")
    return v


def _world_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--robots", type=_at_least(1, "robots"), default=50, help="population N (default 50)"
    )
    p.add_argument(
        "--targets", type=_at_least(1, "targets"), default=10, help="targets M (default 10)"
    )
    p.add_argument(
        "--collect", type=_at_least(1, "collect"), default=10, help="work units a target needs"
    )
    p.add_argument(
        "--obstacles", type=_at_least(0, "obstacles"), default=0, help="1 x 1 obstacle cells"
    )
    p.add_argument(
        "--grid-spacing", type=_spacing, default=None,
        help="spacing of the start grid (default: swarmcore.world.World's)",
    )  # fmt: skip
    p.add_argument(
        "--seed", type=_at_least(0, "seed"), default=0, help="base seed of maps and runs"
    )


def build_parser() -> argparse.ArgumentParser:
    from .strategies import names

    parser = _Parser(prog="swarmcore", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sim = sub.add_parser("simulate", help="run episodes of one strategy; last line: JSON summary")
    sim.add_argument(
        "--strategy", required=True, choices=names(), metavar="{" + ",".join(names()) + "}"
    )
    sim.add_argument("--weights", type=Path, default=None, help="network weights (strategy mlp)")
    _world_args(sim)
    sim.add_argument("--maps", type=_at_least(1, "maps"), default=40)
    sim.add_argument("--runs-per-map", type=_at_least(1, "runs-per-map"), default=25)
    sim.add_argument("--max-iters", type=_at_least(1, "max-iters"), default=3000)
    sim.add_argument("--workers", type=_at_least(1, "workers"), default=2)
    sim.add_argument("--out", type=Path, default=None, help="CSV with one row per episode")

    ren = sub.add_parser("render", help="draw a world like the paper's Fig. 2 / Fig. 8")
    _world_args(ren)
    ren.add_argument("--map", type=_at_least(0, "map"), default=0, help="map index under the seed")
    ren.add_argument("--out", type=Path, default=None, help="PNG or PDF (GIF with --gif) to write")
    ren.add_argument("--gif", action="store_true", help="animate one episode of --strategy instead")
    ren.add_argument("--strategy", default="pfsms", help="strategy of the animated episode")
    ren.add_argument("--weights", default=None, help="network weights (strategy mlp)")
    ren.add_argument("--run", type=_at_least(0, "run"), default=0, help="run index on the map")
    ren.add_argument(
        "--every", type=_at_least(1, "every"), default=2, help="draw every k-th iteration"
    )

    ben = sub.add_parser("bench", help="throughput in robot-steps per second, as JSON")
    ben.add_argument(
        "--strategies", default=None, help="comma-separated (default: all hand-written)"
    )
    ben.add_argument("--robots", type=_at_least(1, "robots"), default=50)
    ben.add_argument("--maps", type=_at_least(1, "maps"), default=40)
    ben.add_argument("--runs-per-map", type=_at_least(1, "runs-per-map"), default=25)
    ben.add_argument("--workers", type=_at_least(1, "workers"), default=2)
    ben.add_argument("--repeats", type=_at_least(1, "repeats"), default=3)
    return parser


def _simulate(a: argparse.Namespace) -> None:
    from .engine import simulate

    if a.strategy == "mlp" and a.weights is None:
        raise UsageError("--weights is required for strategy mlp (a network weights file)")
    if a.strategy != "mlp" and a.weights is not None:
        raise UsageError(f"--weights applies to strategy mlp only, not {a.strategy}")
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
        render_world(world, seed=a.seed, map_index=a.map, out=out)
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
    params = {"weights": a.weights} if a.weights is not None else {}
    its = render_episode(
        world, make(a.strategy, **params), out, seed=a.seed, map_index=a.map, run=a.run,
        every=a.every,
    )  # fmt: skip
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


def main(argv: list[str] | None = None) -> int:
    from .errors import ParameterError, UnknownStrategyError

    try:
        args = build_parser().parse_args(argv)
        {"simulate": _simulate, "render": _render, "bench": _bench}[args.command](args)
    except (UsageError, ParameterError, UnknownStrategyError, FileNotFoundError) as exc:
        print(f"swarmcore: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    return 0


if __name__ == "__main__":
    sys.exit(main())
