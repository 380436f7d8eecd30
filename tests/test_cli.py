"""The command line: summaries as a table, JSON or CSV, per-episode CSV, progress and the
compile notice on stderr, one-line errors with exit status 2."""

import csv
import io
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from swarmcore.cli import main


def test_simulate_prints_json_summary_last_and_writes_rows(tmp_path, capsys):
    out = tmp_path / "runs.csv"
    rc = main(["simulate", "--strategy", "pfsms", "--robots", "10", "--targets", "2", "--maps", "2",
               "--runs-per-map", "3", "--workers", "1", "--out", str(out)])  # fmt: skip
    assert rc == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in ["strategy", "robots", "targets", "collect", "obstacles", "episodes", "mI", "dI",
                "censored", "seconds", "robot_steps_per_s"]:  # fmt: skip
        assert key in summary
    rows = pd.read_csv(out)
    assert len(rows) == 6 == summary["episodes"]
    assert rows["iterations"].mean() == pytest.approx(summary["mI"], abs=1e-3)
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left behind


@pytest.mark.parametrize(
    "args,field",
    [
        (["simulate", "--strategy", "nosuch"], "strategy"),
        (["simulate", "--strategy", "pfsms", "--robots", "0"], "robots"),
        (["simulate", "--strategy", "pfsms", "--targets", "0"], "targets"),
        (["simulate", "--strategy", "pfsms", "--maps", "0"], "maps"),
        (["simulate", "--strategy", "pfsms", "--robots", "many"], "robots"),
        (["simulate", "--strategy", "mlp"], "'rns'"),  # the learned ones have the workflow's names
        (["simulate", "--strategy", "rns"], "weights"),
        (["simulate", "--strategy", "rnse"], "weights"),
        (["simulate", "--strategy", "pfsms", "--weights", "w.pt"], "weights"),
        (["simulate", "--strategy", "pfsms", "--format", "xml"], "format"),
        (["simulate", "--strategy", "pfsms", "--grid-spacing", "-1"], "grid-spacing"),
        (["simulate", "--strategy", "pfsms", "--grid-spacing", "nan"], "grid-spacing"),
        (["bench", "--strategies", "pfsms,nosuch"], "strategies"),
        (["bench", "--strategies", "rns"], "strategies"),
        (["render", "--gif", "--strategy", "mlp"], "'rnse'"),
    ],
)
def test_bad_input_one_line_exit_2(args, field, capsys, tmp_path):
    out = tmp_path / "runs.csv"
    assert main([*args, "--out", str(out)] if args[0] == "simulate" else args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0] and err[0].startswith("swarmcore: error:")
    assert not out.exists()


def test_grid_spacing_reaches_the_world(capsys):
    """The same episodes from a start grid of spacing 0 (all robots on one point) and 5 differ,
    and the default is World's."""
    from swarmcore.engine import simulate
    from swarmcore.world import World

    base = ["simulate", "--strategy", "rpso", "--robots", "9", "--targets", "2", "--maps", "2",
            "--runs-per-map", "2", "--workers", "1"]  # fmt: skip
    mi = {}
    for spacing in ("0", "5", repr(World.grid_spacing), None):
        args = base if spacing is None else [*base, "--grid-spacing", spacing]
        assert main(args) == 0
        mi[spacing] = json.loads(capsys.readouterr().out.strip().splitlines()[-1])["mI"]
    want = simulate("rpso", world=World(robots=9, targets=2, grid_spacing=0.0), maps=2,
                    runs_per_map=2, workers=1).summary()["mI"]  # fmt: skip
    assert mi["0"] == want
    assert mi["0"] != mi["5"]
    assert mi[None] == mi[repr(World.grid_spacing)]


def test_the_installed_command_exits_2_without_traceback():
    cmd = [sys.executable, "-m", "swarmcore", "simulate", "--strategy", "pfsms", "--robots", "-3"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr


def test_render_writes_a_png(tmp_path, capsys):
    out = tmp_path / "fig2.png"
    assert main(["render", "--obstacles", "100", "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_render_gif_animates_one_episode_to_its_end(tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "episode.gif"
    args = ["render", "--gif", "--robots", "30", "--targets", "2", "--every", "10"]
    assert main([*args, "--out", str(out)]) == 0
    info = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    with Image.open(out) as im:
        frames = im.n_frames
    # one frame per 10 iterations, and the last iteration's
    its = info["iterations"]
    assert frames == len(range(0, its, 10)) + (1 if (its - 1) % 10 else 0)
    # the same episode as `simulate` gives for run 0 of map 0
    assert main(["simulate", "--strategy", "pfsms", "--robots", "30", "--targets", "2",
                 "--maps", "1", "--runs-per-map", "1", "--workers", "1"]) == 0  # fmt: skip
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["mI"] == its
    assert main([*args, "--out", str(tmp_path / "x.png")]) == 2
    assert "as .gif" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args,field",
    [
        (["simulate", "--strategy", "pfsms", "--robot", "5"], "--robot"),  # no abbreviation
        (["simulate", "--strategy", "pfsms", "--robots", "10001"], "robots"),
        (["simulate", "--strategy", "pfsms", "--obstacles", "100001"], "obstacles"),
        (["simulate", "--strategy", "pfsms", "--seed", str(2**32)], "seed"),
        (["simulate", "--strategy", "pfsms", "--grid-spacing", "inf"], "grid-spacing"),
        (["simulate", "--strategy", "pfsms", "--grid-spacing", "1e308"], "grid-spacing"),
        (["render", "--every", "0"], "every"),
        (["bench", "--repeats", "101"], "repeats"),
    ],
)
def test_every_numeric_option_has_a_range(args, field, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0] and err[0].startswith("swarmcore: error:")


@pytest.mark.parametrize(
    "args,message",
    [
        # 100 columns 20 apart: 1980 wide, on a map of 1000
        (["simulate", "--strategy", "pfsms", "--robots", "10000", "--grid-spacing", "20"],
         "grid_spacing=20.0: the start grid of robots=10000 is 1980 wide"),
        # 40 columns 25.6 apart: the grid and its margin cover the whole map (this looped
        # forever in make_map)
        (["render", "--robots", "1600", "--grid-spacing", "25.6", "--obstacles", "1"],
         "obstacles=1: the start grid of robots=1600 (grid_spacing=25.6) leaves 0 free cells"),
    ],
)  # fmt: skip
def test_a_world_that_cannot_exist_is_refused_in_one_line(args, message, tmp_path, capsys):
    assert (
        main([*args, "--out", str(tmp_path / ("w.png" if args[0] == "render" else "r.csv"))]) == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and err[0].startswith("swarmcore: error:")
    assert not list(tmp_path.iterdir())


def test_a_run_that_would_not_fit_in_memory_is_refused_up_front(capsys):
    args = ["simulate", "--strategy", "pfsms", "--robots", "10000", "--maps", "100000",
            "--runs-per-map", "1000"]  # fmt: skip
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "GiB" in err[0] and "episodes" in err[0]


@pytest.mark.parametrize("command", ["simulate", "render", "gif"])
@pytest.mark.parametrize("case", ["missing folder", "a folder", "suffix", "parent is a file"])
def test_a_bad_output_path_is_one_line_before_any_work(command, case, tmp_path, capsys):
    suffix = {"simulate": ".csv", "render": ".png", "gif": ".gif"}[command]
    (tmp_path / "file").write_text("x")
    out = {
        "missing folder": tmp_path / "nowhere" / f"out{suffix}",
        "a folder": tmp_path,
        "suffix": tmp_path / "out.jpg",
        "parent is a file": tmp_path / "file" / f"out{suffix}",
    }[case]
    args = {
        "simulate": ["simulate", "--strategy", "pfsms", "--maps", "1", "--runs-per-map", "1"],
        "render": ["render"],
        "gif": ["render", "--gif"],
    }[command]
    before = sorted(tmp_path.rglob("*"))
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out" in err[0] and "Traceback" not in err[0]
    assert sorted(tmp_path.rglob("*")) == before  # nothing written


def test_outputs_get_the_mode_a_plain_open_gives(tmp_path, capsys):
    import os

    umask = os.umask(0o022)
    try:
        out = tmp_path / "runs.csv"
        args = ["simulate", "--strategy", "pfsms", "--robots", "4", "--targets", "1", "--maps",
                "1", "--runs-per-map", "1", "--workers", "1", "--out", str(out)]  # fmt: skip
        assert main(args) == 0
        png = tmp_path / "w.png"
        assert main(["render", "--out", str(png)]) == 0
    finally:
        os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o644
    assert png.stat().st_mode & 0o777 == 0o644


# -- --version and --help ---------------------------------------------------------------------


def test_version_prints_the_package_version(capsys):
    from swarmcore import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"swarmcore {__version__}\n"


def _parsers():
    """The parser of every command, by its command line."""
    from swarmcore.cli import build_parser

    todo, out = [("", build_parser())], {}
    while todo:
        name, parser = todo.pop()
        out[name] = parser
        for action in parser._actions:  # argparse keeps its subcommands only there
            if action.choices and hasattr(action, "_name_parser_map"):
                todo += [(f"{name} {k}".strip(), v) for k, v in action.choices.items()]
    return out


def test_every_help_has_a_plain_description_an_example_and_every_option_a_help(capsys):
    parsers = _parsers()
    assert set(parsers) == {"", "simulate", "render", "bench", "store", "store verify",
                            "store trace"}  # fmt: skip
    for name, parser in parsers.items():
        assert main([*name.split(), "--help"]) == 0
        text = capsys.readouterr().out
        assert "examples:\n  swarmcore " in text, name
        assert "``" not in text and "docs/" not in text and "§" not in text, name
        for action in parser._actions:
            # a command list's entries have the help, not the list
            for a in getattr(action, "_choices_actions", None) or [action]:
                assert a.help, f"swarmcore {name} {a.option_strings or a.dest}"
    assert main(["simulate", "--help"]) == 0
    sim = capsys.readouterr().out
    assert "--robots ROBOTS       population N (default: 50)" in sim
    assert "base seed of maps and runs (default: 0)" in sim  # a default of 0 is shown too
    assert "{rpso,arpso,iges,tfs,pfsms,rns,rnse,rnsd}" in sim and "mlp" not in sim


# -- --format -----------------------------------------------------------------------------------

TINY = ["--robots", "10", "--targets", "2", "--maps", "2", "--runs-per-map", "3",
        "--workers", "1"]  # fmt: skip


def _simulate(capsys, *extra):
    assert main(["simulate", "--strategy", "pfsms", *TINY, *extra]) == 0
    return capsys.readouterr()


def test_formats_show_the_same_summary(capsys):
    summary = json.loads(_simulate(capsys, "--format", "json").out)
    assert summary["strategy"] == "pfsms" and summary["episodes"] == 6
    # seconds and throughput differ from run to run; the rest is the same episodes' summary
    same = {k: v for k, v in summary.items() if k not in ("seconds", "robot_steps_per_s")}

    rows = list(csv.DictReader(io.StringIO(_simulate(capsys, "--format", "csv").out)))
    assert len(rows) == 1 and list(rows[0]) == list(summary)
    assert {k: rows[0][k] for k in same} == {k: str(v) for k, v in same.items()}

    table = _simulate(capsys, "--format", "table").out.splitlines()
    assert [line.split()[0] for line in table] == list(summary)
    assert {line.split()[0]: line.split()[1] for line in table if line.split()[0] in same} == {
        k: str(v) for k, v in same.items()
    }
    assert len({line.index(line.split()[1]) for line in table}) == 1  # one column of values


def test_the_default_format_is_a_table_on_a_terminal_and_json_otherwise(capsys, monkeypatch):
    assert json.loads(_simulate(capsys).out)["episodes"] == 6
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    out = _simulate(capsys).out
    assert out.splitlines()[0].split() == ["strategy", "pfsms"]


def test_bench_and_render_take_a_format(tmp_path, capsys):
    args = ["bench", "--strategies", "pfsms,rpso", "--robots", "5", "--maps", "1",
            "--runs-per-map", "2", "--workers", "1", "--repeats", "1"]  # fmt: skip
    assert main([*args, "--format", "json"]) == 0
    whole = json.loads(capsys.readouterr().out)
    assert [r["strategy"] for r in whole["results"]] == ["pfsms", "rpso"]
    assert main([*args, "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert [r["strategy"] for r in rows] == ["pfsms", "rpso"]
    assert list(rows[0]) == list(whole["results"][0])
    assert [r["robot_steps"] for r in rows] == [str(r["robot_steps"]) for r in whole["results"]]
    assert main([*args, "--format", "table"]) == 0
    table = capsys.readouterr().out.splitlines()
    assert table[0].split() == list(whole["results"][0])
    assert [line.split()[0] for line in table[1:3]] == ["pfsms", "rpso"]
    assert "load average" in table[-1]

    out = tmp_path / "w.png"
    assert main(["render", "--out", str(out), "--format", "csv"]) == 0
    assert list(csv.reader(io.StringIO(capsys.readouterr().out))) == [
        ["out", "robots", "targets", "obstacles"], [str(out), "50", "10", "0"]
    ]  # fmt: skip


# -- progress and the compile notice on stderr --------------------------------------------------


@pytest.fixture
def warm(monkeypatch):
    """The kernels count as compiled: no notice, whatever state the cache is in."""
    from swarmcore import kernel_cache

    monkeypatch.setattr(kernel_cache, "kernels_compiled", lambda strategy: True)


@pytest.mark.parametrize("workers", ["1", "2"])
def test_progress_goes_to_stderr_when_asked_and_changes_no_result(workers, warm, tmp_path,
                                                                  capsys):  # fmt: skip
    args = ["simulate", "--strategy", "pfsms", "--robots", "10", "--targets", "2", "--maps", "3",
            "--runs-per-map", "4", "--workers", workers]  # fmt: skip
    assert main([*args, "--out", str(tmp_path / "quiet.csv")]) == 0
    quiet = capsys.readouterr()
    assert quiet.err == ""  # not a terminal, not asked for
    assert main([*args, "--out", str(tmp_path / "loud.csv"), "--progress"]) == 0
    loud = capsys.readouterr()
    lines = loud.err.splitlines()
    assert lines[0] == "episodes 0/12 (0%)" and lines[-1].startswith("episodes 12/12 (100%) in ")
    done = [int(line.split()[1].split("/")[0]) for line in lines]
    assert done == sorted(done)
    assert len(loud.out.splitlines()) == 1  # stdout: the summary only
    a, b = json.loads(quiet.out), json.loads(loud.out)
    for k in ("episodes", "mI", "dI", "censored"):
        assert a[k] == b[k]
    assert (tmp_path / "quiet.csv").read_bytes() == (tmp_path / "loud.csv").read_bytes()


def test_progress_is_on_by_default_on_a_terminal_only(warm, capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    err = _simulate(capsys).err
    assert err.startswith("\repisodes 0/6 (0%)") and err.endswith("\n")
    assert "\repisodes 6/6 (100%) in " in err
    assert _simulate(capsys, "--no-progress").err == ""


def test_the_episode_counts_reach_every_episode_with_the_same_results():
    from swarmcore.engine import Episodes, run_episodes, run_episodes_reporting
    from swarmcore.strategies import make
    from swarmcore.world import World

    world = World(robots=8, targets=2, max_iters=300)  # some episodes are cut at the cap
    eps = Episodes.grid(5, 3, 3)
    for workers in (1, 3):
        seen = []
        report = lambda *dn, seen=seen: seen.append(dn)  # noqa: E731
        got = run_episodes_reporting(make("rpso"), world, eps, 5, workers, report, interval=0.01)
        want = run_episodes(make("rpso"), world, eps, 5, workers)
        assert all(np.array_equal(g, w) for g, w in zip(got, want, strict=True))
        assert seen[0] == (0, 9) and seen[-1] == (9, 9)
        assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_the_compile_notice_comes_once_and_only_before_a_compilation(capsys, monkeypatch):
    from swarmcore import kernel_cache
    from swarmcore.cli import COMPILE_NOTICE

    monkeypatch.setattr(kernel_cache, "kernels_compiled", lambda strategy: False)
    got = _simulate(capsys)
    assert got.err.splitlines() == [COMPILE_NOTICE] and json.loads(got.out)["episodes"] == 6
    assert _simulate(capsys, "--no-progress").err == ""
    monkeypatch.setattr(kernel_cache, "kernels_compiled", lambda strategy: True)
    assert _simulate(capsys).err == ""


_COLD_PROBE = """
import json
from swarmcore import kernel_cache
from swarmcore.strategies import make
print(json.dumps({n: kernel_cache.kernels_compiled(make(n)) for n in ("pfsms", "rpso", "tfs")}))
"""


def test_kernels_count_as_compiled_only_when_numba_would_load_them(tmp_path, capsys):
    from swarmcore import kernel_cache
    from swarmcore.strategies import make

    _simulate(capsys)  # compiled (or loaded) here: numba's cache on disk holds them
    assert kernel_cache.kernels_compiled(make("pfsms"))
    # an empty cache directory: nothing compiled yet, for any strategy
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cold")}
    r = subprocess.run([sys.executable, "-c", _COLD_PROBE], env=env, capture_output=True,
                       text=True, check=True)  # fmt: skip
    assert json.loads(r.stdout) == {"pfsms": False, "rpso": False, "tfs": False}


# -- the learned strategies -------------------------------------------------------------------


@pytest.mark.parametrize("name", ["rns", "rnse"])
def test_the_learned_strategies_run_a_network_from_weights(name, tmp_path, capsys):
    import swarmcore
    from swarmcore.nets import FNN, Weights, save_weights

    weights = save_weights(
        tmp_path / f"{name}.pt", Weights.from_network(FNN("relu"), np.zeros(30), np.ones(30))
    )
    args = ["simulate", "--strategy", name, "--weights", str(weights), "--robots", "8",
            "--targets", "2", "--maps", "1", "--runs-per-map", "2", "--max-iters", "60",
            "--workers", "1"]  # fmt: skip
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["strategy"] == name and summary["episodes"] == 2
    want = swarmcore.simulate("mlp", weights=weights, robots=8, targets=2, maps=1,
                              runs_per_map=2, max_iters=60, workers=1)  # fmt: skip
    assert summary["mI"] == round(want.mI, 3)
