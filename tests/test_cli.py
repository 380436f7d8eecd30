"""The command line: JSON summaries, per-episode CSV, one-line errors with exit status 2."""

import json
import subprocess
import sys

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
        (["simulate", "--strategy", "mlp"], "weights"),
        (["simulate", "--strategy", "pfsms", "--grid-spacing", "-1"], "grid-spacing"),
        (["simulate", "--strategy", "pfsms", "--grid-spacing", "nan"], "grid-spacing"),
        (["bench", "--strategies", "pfsms,nosuch"], "strategies"),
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
