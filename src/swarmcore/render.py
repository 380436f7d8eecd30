"""Pictures of a world: the start of an episode like the paper's Fig. 2 (and Fig. 8)."""

from __future__ import annotations

import os
from collections.abc import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .io import atomic_write  # noqa: E402
from .states import DIFFUSION, PROCESSING, SEARCH  # noqa: E402
from .world import World, make_map, start_grid  # noqa: E402


def fitness_image(world: World, targets: np.ndarray, resolution: int = 500) -> np.ndarray:
    """The ring fitness field sampled on a resolution x resolution grid (rows: y)."""
    c = (np.arange(resolution) + 0.5) * world.size / resolution
    gx, gy = np.meshgrid(c, c)
    best = np.zeros_like(gx)
    big_r = world.influence_radius
    for tx, ty in targets:
        d = np.hypot(gx - tx, gy - ty)
        v = np.where(d < big_r, np.ceil((big_r - d) / world.ring_width), 0.0)
        best = np.maximum(best, v)
    return best


def render_world(
    world: World,
    seed: int = 0,
    map_index: int = 0,
    out: str | os.PathLike = "world.png",
    dpi: int = 150,
) -> None:
    """Targets (red) with their fitness rings, obstacles (black), the start grid (green)."""
    m = make_map(world, seed, map_index)
    img = fitness_image(world, m.targets)
    fig, ax = plt.subplots(figsize=(6, 6))
    masked = np.ma.masked_where(img == 0, img)
    ax.imshow(masked, origin="lower", extent=(0, world.size, 0, world.size), cmap="Blues", vmin=0,
              vmax=world.rings, alpha=0.8)  # fmt: skip
    ax.scatter(m.targets[:, 0], m.targets[:, 1], s=30, facecolors="none", edgecolors="red",
               linewidths=1.5, label="targets")  # fmt: skip
    if len(m.obstacles):
        for cx, cy in m.obstacles:
            ax.add_patch(plt.Rectangle((cx, cy), 1.0, 1.0, color="black"))
        ax.scatter(m.obstacles[:, 0] + 0.5, m.obstacles[:, 1] + 0.5, s=6, marker="s", color="black",
                   label=f"{len(m.obstacles)} obstacles")  # fmt: skip
    gx, gy = start_grid(world)
    ax.scatter(gx, gy, s=2, color="green", label=f"{world.robots} robots")
    ax.set_xlim(0, world.size)
    ax.set_ylim(0, world.size)
    ax.set_aspect("equal")
    ax.set_title(f"{world.targets} targets, {world.robots} robots (seed {seed}, map {map_index})")
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    atomic_write(
        out, lambda p: fig.savefig(p, dpi=dpi, format=p.suffix.lstrip(".").split(".")[-1] or "png")
    )
    plt.close(fig)


def record_episode(
    world: World, strategy: object, seed: int = 0, map_index: int = 0, run: int = 0
) -> dict[str, np.ndarray]:
    """One episode's trajectory: per iteration the robots' positions and states, and which
    targets are still there (arrays with the iteration first)."""
    from . import rng
    from .engine import Episodes, run_batch
    from .world import RUN_LABEL

    frames: dict[str, list[np.ndarray]] = {"x": [], "y": [], "state": [], "alive": []}

    def rec(step) -> None:  # noqa: ANN001 - an engine Step
        frames["x"].append(step.x[0].copy())
        frames["y"].append(step.y[0].copy())
        frames["state"].append(step.state[0].copy())
        frames["alive"].append(step.alive[0].copy())

    key = rng.episode_keys(seed, RUN_LABEL, map_index, count=run + 1)[run : run + 1]
    eps = Episodes(np.array([map_index]), np.array([run]), key)
    iterations, censored = run_batch(strategy, world, eps, seed, recorder=rec)
    out = {k: np.stack(v) for k, v in frames.items()}
    out["iterations"] = iterations
    out["censored"] = censored
    return out


#: Colours of Table 1's states in the animation (from seaborn's colour-blind palette).
STATE_COLOURS = {SEARCH: "#0173b2", PROCESSING: "#d55e00", DIFFUSION: "#cc78bc"}
#: The states' names in the animation's legend.
STATE_NAMES = {SEARCH: "search", PROCESSING: "target processing", DIFFUSION: "diffusion"}


def render_episode(
    world: World,
    strategy: object,
    out: str | os.PathLike,
    *,
    seed: int = 0,
    map_index: int = 0,
    run: int = 0,
    every: int = 2,
    fps: int = 12,
    dpi: int = 80,
    label: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> int:
    """Animate one episode as a GIF (every ``every``-th iteration); returns its iterations.

    Robots are coloured by state (search blue, target processing orange, diffusion pink,
    as the legend says); targets disappear when collected, with their fitness rings. Each
    frame's title names the strategy: ``label``, or the paper's name of the strategy.
    ``progress(frames drawn, frames)`` is called as the frames are drawn.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.lines import Line2D

    from .metrics import LABELS

    if every < 1:
        raise ValueError(f"every={every} is out of range (an integer >= 1)")
    name = label or LABELS.get(strategy.name, strategy.name)
    m = make_map(world, seed, map_index)
    tr = record_episode(world, strategy, seed, map_index, run)
    fig, ax = plt.subplots(figsize=(5, 5.6))
    # The field in light greys (its centre at about 40% grey), so that the three state
    # colours, blue among them, stand out on every ring.
    img = ax.imshow(np.zeros((250, 250)), origin="lower", extent=(0, world.size, 0, world.size),
                    cmap="Greys", vmin=0, vmax=2.5 * world.rings)  # fmt: skip
    tgt = ax.scatter([], [], s=40, facecolors="none", edgecolors="#c00000", linewidths=1.5)
    # a thin dark edge keeps a robot visible where it stands on a ring of a similar shade
    bots = ax.scatter(tr["x"][0], tr["y"][0], s=12, edgecolors="#222222", linewidths=0.3)
    for cx, cy in m.obstacles:
        ax.add_patch(plt.Rectangle((cx, cy), 1.0, 1.0, color="black"))
    ax.set_xlim(0, world.size)
    ax.set_ylim(0, world.size)
    ax.set_aspect("equal")
    title = ax.set_title("", fontsize=10)
    legend = [
        Line2D([], [], ls="", marker="o", markersize=6, markerfacecolor=STATE_COLOURS[s],
               markeredgecolor="#222222", markeredgewidth=0.3, label=STATE_NAMES[s])
        for s in (SEARCH, PROCESSING, DIFFUSION)
    ] + [
        Line2D([], [], ls="", marker="o", markersize=7, markerfacecolor="none",
               markeredgecolor="#c00000", markeredgewidth=1.5, label="target"),
    ]  # fmt: skip
    if len(m.obstacles):
        legend.append(Line2D([], [], ls="", marker="s", markersize=5, color="black",
                             label="obstacle"))  # fmt: skip
    fig.legend(handles=legend, loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.subplots_adjust(left=0.08, right=0.97, top=0.93, bottom=0.14)
    n = len(tr["x"])
    shown = list(range(0, n, every)) + ([n - 1] if (n - 1) % every else [])
    cache: dict[bytes, np.ndarray] = {}

    def draw(k: int) -> tuple:
        alive = tr["alive"][k]
        sig = alive.tobytes()
        if sig not in cache:
            cache[sig] = fitness_image(world, m.targets[alive], resolution=250)
        img.set_data(np.ma.masked_where(cache[sig] == 0, cache[sig]))
        tgt.set_offsets(m.targets[alive] if alive.any() else np.empty((0, 2)))
        bots.set_offsets(np.column_stack([tr["x"][k], tr["y"][k]]))
        bots.set_facecolor([STATE_COLOURS[int(s)] for s in tr["state"][k]])
        title.set_text(
            f"{name}: iteration {k + 1}, {int(alive.sum())} of {world.targets} targets left"
        )
        return img, tgt, bots, title

    anim = FuncAnimation(fig, draw, frames=shown, blit=False)
    drawn = None if progress is None else (lambda i, total: progress(i + 1, total))
    atomic_write(
        out,
        lambda p: anim.save(p, writer=PillowWriter(fps=fps), dpi=dpi, progress_callback=drawn),
    )
    plt.close(fig)
    return int(tr["iterations"][0])
