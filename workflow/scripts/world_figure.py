"""Adapter: the start of an episode (Fig. 2, Fig. 8) via swarmcore.render."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.plots import world_figure

    s = params.spec
    world_figure(
        snakemake.output.png,
        snakemake.output.pdf,
        robots=s["robots"],
        targets=s["targets"],
        obstacles=s["obstacles"],
        seed=s["seed"],
        map_index=s["map_index"],
    )
