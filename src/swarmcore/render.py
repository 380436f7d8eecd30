"""Pictures of a world: the start of an episode like the paper's Fig. 2 (and Fig. 8)."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .io import atomic_write  # noqa: E402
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
