"""The command line: ``swarmcore simulate | render | bench | store`` (docs/design.md §8).

Bad input ends with one line naming the field and what is allowed, exit status 2, and no
partial output: every numeric option has a range, an output path is checked before any work
(its folder exists and is writable, it is not a folder, its suffix is one the command
writes), a run whose arrays would not fit in memory is refused up front, and options are
never abbreviated (``--robot`` is not ``--robots``). Outputs get the mode a plain ``open``
gives (0666 less the umask).

What a command prints goes to stdout in one ``--format``: aligned rows (``table``, the default
on a terminal), one JSON object on one line (``json``, the default otherwise, so that a script
reading a pipe gets what it always got) or CSV with a header (``csv``). Everything else goes
to stderr: progress (episodes done and time left; by default only on a terminal) and a
one-line notice before numba compiles the kernels for the first time.

The learned strategies are ``rns`` (a trained network), ``rnse`` (an evolved one) and, beyond
the paper, ``rnsd`` (one trained on its own states by DAgger), the names of the workflow and
its tables; all run the registry's ``mlp`` strategy with
``--weights``. ``mlp`` itself is not offered, so that one strategy has one name.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import textwrap
import time
import warnings
from pathlib import Path
from typing import Any, TextIO

from .io import atomic_write, give_plain_mode

EXIT_USAGE = 2

DESCRIPTION = """\
Simulate, draw and benchmark the swarm strategies of Li & Tan's multi-target
search (the paper this project reproduces), and check or trace the workflow's
results."""
EXAMPLES = """\
examples:
  swarmcore simulate --strategy pfsms --robots 50 --targets 10
  swarmcore simulate --strategy rns --weights rns.pt --format csv
  swarmcore render --gif --strategy tfs --out episode.gif
  swarmcore bench --strategies pfsms,rpso --repeats 3
  swarmcore store trace results/tables/table4.csv

`swarmcore COMMAND --help` lists a command's options."""
FORMATS = ("table", "json", "csv")
#: The notice before numba's first compilation of the kernels a command runs.
COMPILE_NOTICE = (
    "swarmcore: compiling the simulator's kernels (once per version of the code, ~25 s)..."
)


class UsageError(Exception):
    pass


class _HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Examples kept as written, and each option's default after its help.

    Not argparse's ArgumentDefaultsHelpFormatter: it would print "(default: None)" for the
    options whose default is "not given" and "(default: False)" for every flag.
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (
            not action.option_strings
            or action.default is None
            or action.default is False
            or action.default == argparse.SUPPRESS
            or "default" in text
        ):
            return text
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args: Any, **kw: Any) -> None:
        kw.setdefault("formatter_class", _HelpFormatter)
        kw.setdefault("allow_abbrev", False)
        super().__init__(*args, **kw)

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


def _offered() -> list[str]:
    """The strategies the command line runs, in the paper's order: the hand-written ones by
    their registry names, the learned ones by the workflow's (both run the registry's mlp)."""
    from .metrics import LEARNED, order, simulated_as
    from .strategies import names

    return order([n for n in names() if n not in map(simulated_as, LEARNED)] + list(LEARNED))


def _strategy(text: str) -> str:
    from .metrics import LEARNED, simulated_as

    if text in map(simulated_as, LEARNED):
        raise argparse.ArgumentTypeError(
            f"strategy {text!r} is not offered here: a network runs as 'rns' (trained weights), "
            "'rnse' (evolved) or 'rnsd' (DAgger), each with --weights FILE"
        )
    if text not in _offered():
        raise argparse.ArgumentTypeError(
            f"strategy {text!r} is not known (allowed: {', '.join(_offered())})"
        )
    return text


def _hand_written() -> list[str]:
    from .metrics import LEARNED

    return [n for n in _offered() if n not in LEARNED]


def _world_args(p: argparse.ArgumentParser) -> None:
    from .world import World

    p.add_argument("--robots", type=_int_in(1, "robots"), default=50, help="population N")
    p.add_argument("--targets", type=_int_in(1, "targets"), default=10, help="targets M")
    p.add_argument(
        "--collect", type=_int_in(1, "collect"), default=10,
        help="units of work a target needs (a processing robot gives one per iteration)",
    )  # fmt: skip
    p.add_argument(
        "--obstacles", type=_int_in(0, "obstacles"), default=0, help="1 x 1 obstacle cells"
    )
    p.add_argument(
        "--grid-spacing", type=_spacing, default=None,
        help=f"spacing of the robots' start grid (default: {World.grid_spacing:g})",
    )  # fmt: skip
    p.add_argument("--seed", type=_int_in(0, "seed"), default=0, help="base seed of maps and runs")


def _format_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--format", choices=FORMATS, default=None,
        help="how stdout shows the result: aligned rows, one JSON object on one line, or CSV "
        "with a header (default: table on a terminal, json otherwise)",
    )  # fmt: skip


def _progress_arg(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument(
        "--progress", action=argparse.BooleanOptionalAction, default=None,
        help=f"report {what} done and the time left on stderr; --no-progress also drops the "
        "notice before a first compilation of the kernels (default: progress on a terminal)",
    )  # fmt: skip


def _command(sub: Any, name: str, summary: str, description: str, examples: str) -> Any:
    # the formatter keeps text as written (for the examples), so the description is wrapped here
    text = textwrap.fill(f"{summary[0].upper()}{summary[1:]}. {description}", width=78)
    return sub.add_parser(name, help=summary, description=text, epilog=f"examples:\n{examples}")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    offered = "{" + ",".join(_offered()) + "}"
    parser = _Parser(prog="swarmcore", description=DESCRIPTION, epilog=EXAMPLES)
    parser.add_argument(
        "--version", action="version", version=f"swarmcore {__version__}",
        help="print swarmcore's version and exit",
    )  # fmt: skip
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                metavar="COMMAND", title="commands")  # fmt: skip

    sim = _command(
        sub, "simulate", "run episodes of one strategy and print their summary",
        "maps x runs-per-map episodes, every one to its end or to --max-iters; the summary "
        "has strategy, world, episodes, mI, dI (mean and standard deviation of the iterations "
        "an episode took), censored (episodes cut at --max-iters) and the throughput.",
        "  swarmcore simulate --strategy pfsms --robots 50 --targets 10 --maps 40\n"
        "  swarmcore simulate --strategy rnse --weights rnse.pt --out runs.csv --format json",
    )  # fmt: skip
    sim.add_argument(
        "--strategy", required=True, type=_strategy, metavar=offered,
        help="the strategy; rns, rnse and rnsd run a network, from --weights",
    )  # fmt: skip
    sim.add_argument(
        "--weights", type=Path, default=None, metavar="FILE",
        help="network weights file (strategies rns, rnse and rnsd, required for them)",
    )  # fmt: skip
    _world_args(sim)
    sim.add_argument("--maps", type=_int_in(1, "maps"), default=40, help="maps under --seed")
    sim.add_argument(
        "--runs-per-map", type=_int_in(1, "runs-per-map"), default=25, help="episodes per map"
    )
    sim.add_argument(
        "--max-iters", type=_int_in(1, "max-iters"), default=3000,
        help="cap of an episode's iterations; an episode cut there is censored",
    )  # fmt: skip
    sim.add_argument(
        "--workers", type=_int_in(1, "workers"), default=2, help="processes the episodes use"
    )
    sim.add_argument(
        "--out", type=Path, default=None, metavar="FILE",
        help="also write a CSV with one row per episode: map, run, iterations, censored",
    )  # fmt: skip
    _format_arg(sim)
    _progress_arg(sim, "episodes")

    ren = _command(
        sub, "render", "draw a world like the paper's Fig. 2 / Fig. 8, or animate an episode",
        "Without --gif: the start of an episode (targets with their fitness rings, obstacles, "
        "the start grid) as PNG or PDF. With --gif: one episode of --strategy, robots coloured "
        "by state. Prints what it wrote.",
        "  swarmcore render --obstacles 100 --out fig8.png\n"
        "  swarmcore render --gif --strategy pfsms --robots 30 --targets 2 --every 5",
    )  # fmt: skip
    _world_args(ren)
    ren.add_argument("--map", type=_int_in(0, "map"), default=0, help="map index under --seed")
    ren.add_argument(
        "--out", type=Path, default=None, metavar="FILE",
        help="file to write: PNG or PDF (default: world.png), GIF with --gif (default: "
        "episode.gif)",
    )  # fmt: skip
    ren.add_argument("--gif", action="store_true", help="animate one episode of --strategy")
    ren.add_argument(
        "--strategy", type=_strategy, default="pfsms", metavar=offered,
        help="strategy of the animated episode, with --gif",
    )  # fmt: skip
    ren.add_argument(
        "--weights", type=Path, default=None, metavar="FILE",
        help="network weights file, with --gif and --strategy rns, rnse or rnsd",
    )  # fmt: skip
    ren.add_argument("--run", type=_int_in(0, "run"), default=0, help="run index on the map")
    ren.add_argument(
        "--every", type=_int_in(1, "every"), default=2, help="draw every k-th iteration"
    )
    _format_arg(ren)
    _progress_arg(ren, "frames")

    ben = _command(
        sub, "bench", "measure throughput in robot-steps per second",
        "A robot-step is one robot in one iteration of one episode; each figure is the best "
        "of --repeats runs, with the load average before and after (the machine may be "
        "shared). The learned strategies are measured by swarmcore.bench.bench_mlp.",
        "  swarmcore bench --repeats 5\n"
        "  swarmcore bench --strategies pfsms,tfs --robots 100 --format csv",
    )  # fmt: skip
    ben.add_argument(
        "--strategies", default=None, metavar="NAME,...",
        help=f"comma-separated, of {','.join(_hand_written())} (default: all of them)",
    )  # fmt: skip
    ben.add_argument("--robots", type=_int_in(1, "robots"), default=50, help="population N")
    ben.add_argument("--maps", type=_int_in(1, "maps"), default=40, help="maps under seed 0")
    ben.add_argument(
        "--runs-per-map", type=_int_in(1, "runs-per-map"), default=25, help="episodes per map"
    )
    ben.add_argument(
        "--workers", type=_int_in(1, "workers"), default=2, help="processes the episodes use"
    )
    ben.add_argument(
        "--repeats", type=_int_in(1, "repeats"), default=3, help="runs per strategy, best kept"
    )
    _format_arg(ben)
    _progress_arg(ben, "episodes")

    sto = _command(
        sub, "store", "check or trace a results tree",
        "The workflow's store of artefacts and the published copies under results/.",
        "  swarmcore store verify\n  swarmcore store trace results/tables/table4.csv",
    )  # fmt: skip
    act = sto.add_subparsers(
        dest="action", required=True, parser_class=_Parser, metavar="ACTION", title="actions"
    )
    ver = _command(
        act, "verify",
        "check every stored artefact and published copy against its provenance record",
        "Exits 1 naming each file that differs; --repair removes them and what was made from "
        "them, for snakemake to rebuild.",
        "  swarmcore store verify --results results\n  swarmcore store verify --repair",
    )  # fmt: skip
    ver.add_argument(
        "--results", type=Path, default=Path("results"), help="the results tree to check"
    )
    ver.add_argument(
        "--repair", action="store_true",
        help="remove what differs and everything made from it, for snakemake to rebuild",
    )  # fmt: skip
    tra = _command(
        act, "trace",
        "show where a published file comes from: artefacts, config, seeds, code, checked",
        "Exits 1 if a link of the chain no longer matches its record.",
        "  swarmcore store trace results/figures/fig6.png\n"
        "  swarmcore store trace results/tables/table4.csv --json",
    )  # fmt: skip
    tra.add_argument(
        "file", type=Path, help="a file under results/, e.g. results/tables/table4.csv"
    )
    tra.add_argument(
        "--results", type=Path, default=Path("results"), help="the results tree it is in"
    )
    tra.add_argument("--json", action="store_true", help="the chain as JSON instead of a tree")
    return parser


# -- what a command prints ---------------------------------------------------------------


def _fmt(a: argparse.Namespace) -> str:
    return a.format or ("table" if sys.stdout.isatty() else "json")


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, list | tuple):
        return " ".join(map(str, v))
    return str(v)


def print_record(record: dict[str, Any], fmt: str, out: TextIO | None = None) -> None:
    """One result: aligned ``key value`` rows, one JSON line, or a CSV header and row."""
    out = out or sys.stdout
    if fmt == "json":
        print(json.dumps(record), file=out)
    elif fmt == "csv":
        w = csv.writer(out, lineterminator="\n")
        w.writerow(record)
        w.writerow(_cell(v) for v in record.values())
    else:
        width = max(map(len, record))
        for k, v in record.items():
            print(f"{k:<{width}}  {_cell(v) or '-'}", file=out)


def print_rows(
    rows: list[dict[str, Any]], fmt: str, whole: Any = None, out: TextIO | None = None
) -> None:
    """Results of the same fields: a table with a header, CSV, or ``whole`` as one JSON line."""
    out = out or sys.stdout
    if fmt == "json":
        print(json.dumps(rows if whole is None else whole), file=out)
        return
    if fmt == "csv":
        w = csv.writer(out, lineterminator="\n")
        w.writerow(rows[0])
        w.writerows([_cell(v) for v in r.values()] for r in rows)
        return
    cols = list(rows[0])
    cells = [[_cell(r[c]) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    numeric = [all(isinstance(r[c], int | float) for r in rows) for c in cols]

    def line(values: list[str]) -> str:
        return "  ".join(
            v.rjust(w) if num else v.ljust(w)
            for v, w, num in zip(values, widths, numeric, strict=True)
        ).rstrip()

    print(line(cols), file=out)
    for row in cells:
        print(line(row), file=out)


# -- stderr: progress and the compile notice ---------------------------------------------------


class Progress:
    """``what done/total (p%), t s left`` on stderr: rewritten in place on a terminal, a line
    every ``interval`` seconds otherwise (a log), and always the last one."""

    def __init__(
        self, what: str, stream: TextIO | None = None, interval: float | None = None
    ) -> None:
        self.what = what
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.interval = interval if interval is not None else (0.5 if self.tty else 5.0)
        self.start: float | None = None
        self.shown: float | None = None
        self.width = 0
        self.ended = False

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if self.start is None:
            self.start = now  # the first report: after the compilation, which says so itself
        last = done >= total
        if self.ended or (not last and self.shown is not None and now - self.shown < self.interval):
            return
        self.shown = now
        text = f"{self.what} {done}/{total} ({100 * done // max(total, 1)}%)"
        if last:
            text += f" in {now - self.start:.0f} s"
        elif done:
            text += f", {(now - self.start) / done * (total - done):.0f} s left"
        if self.tty:
            self.stream.write("\r" + text.ljust(self.width) + ("\n" if last else ""))
            self.width = len(text)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()
        self.ended = last


def _progress_on(a: argparse.Namespace) -> bool:
    return a.progress if a.progress is not None else sys.stderr.isatty()


def _notice_compile(a: argparse.Namespace, strategies: list[Any]) -> None:
    """Say so before numba compiles kernels that are not on disk yet (~25 s of silence)."""
    from . import kernel_cache

    if a.progress is False:
        return
    if not all(kernel_cache.kernels_compiled(s) for s in strategies):
        print(COMPILE_NOTICE, file=sys.stderr, flush=True)


# -- the commands ----------------------------------------------------------------------------


def _make(a: argparse.Namespace) -> Any:
    """The strategy of ``--strategy`` and ``--weights``, refused in one line where they clash."""
    from .metrics import LEARNED, simulated_as
    from .strategies import make

    if a.strategy in LEARNED and a.weights is None:
        raise UsageError(
            f"--weights is required for strategy {a.strategy} (a network weights file)"
        )
    if a.strategy not in LEARNED and a.weights is not None:
        raise UsageError(
            f"--weights applies to strategies rns, rnse and rnsd only, not {a.strategy}"
        )
    params = {"weights": a.weights} if a.weights is not None else {}
    return make(simulated_as(a.strategy), **params)


def _simulate(a: argparse.Namespace) -> None:
    from .engine import simulate_reporting

    fmt = _fmt(a)
    _output(a.out, SUFFIXES["simulate"])
    _fits_in_memory(a.robots, a.maps * a.runs_per_map)
    world = _world(a, max_iters=a.max_iters)
    strategy = _make(a)
    _notice_compile(a, [strategy])
    res = simulate_reporting(
        strategy, world, maps=a.maps, runs_per_map=a.runs_per_map, seed=a.seed,
        workers=a.workers, progress=Progress("episodes") if _progress_on(a) else None,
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
    # rns, rnse and rnsd all run as mlp: the summary names the one asked for
    print_record({**res.summary(), "strategy": a.strategy}, fmt)


def _world(a: argparse.Namespace, **over: int) -> Any:
    from .world import World

    if a.grid_spacing is not None:
        over["grid_spacing"] = a.grid_spacing
    return World(robots=a.robots, targets=a.targets, collect=a.collect, obstacles=a.obstacles,
                 **over)  # fmt: skip


def _render(a: argparse.Namespace) -> None:
    from .metrics import LABELS
    from .render import render_episode, render_world

    fmt = _fmt(a)
    world = _world(a)
    if not a.gif:
        if a.weights is not None or a.strategy != "pfsms":
            raise UsageError("--strategy and --weights apply to --gif only")
        out = a.out or Path("world.png")
        _output(out, SUFFIXES["render"])
        render_world(world, seed=a.seed, map_index=a.map, out=out)
        give_plain_mode(out)
        info = {"out": str(out), "robots": a.robots, "targets": a.targets, "obstacles": a.obstacles}
        print_record(info, fmt)
        return
    out = a.out or Path("episode.gif")
    if out.suffix.lower() != ".gif":
        raise UsageError(f"--out {out}: an animation is written as .gif")
    _output(out, SUFFIXES["gif"])
    strategy = _make(a)
    _notice_compile(a, [strategy])
    its = render_episode(
        world, strategy, out, seed=a.seed, map_index=a.map, run=a.run, every=a.every,
        label=LABELS.get(a.strategy, a.strategy),
        progress=Progress("frames") if _progress_on(a) else None,
    )  # fmt: skip
    give_plain_mode(out)
    print_record({"out": str(out), "strategy": a.strategy, "iterations": its}, fmt)


def _bench(a: argparse.Namespace) -> None:
    from . import bench
    from .strategies import make

    fmt = _fmt(a)
    names = a.strategies.split(",") if a.strategies else None
    for n in names or []:
        if n not in _hand_written():
            raise UsageError(
                f"strategies: {n!r} is not a hand-written strategy (allowed: "
                f"{', '.join(_hand_written())}; the networks: swarmcore.bench.bench_mlp)"
            )
    _notice_compile(a, [make(n) for n in names or _hand_written()])
    report = (lambda label: Progress(label)) if _progress_on(a) else None
    out = bench.run(names, robots=a.robots, maps=a.maps, runs_per_map=a.runs_per_map,
                    workers=a.workers, repeats=a.repeats, report=report)  # fmt: skip
    print_rows(out["results"], fmt, whole=out)
    if fmt == "table":
        print(
            f"\n{out['cpu_count']} CPUs; load average {_cell(out['loadavg_before'])} before, "
            f"{_cell(out['loadavg_after'])} after"
        )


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
    except SystemExit as exc:  # --help and --version, printed in full
        return int(exc.code or 0)
    except UsageError as exc:
        print(f"swarmcore: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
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
