"""Adapter: a slopes table -> the bars of Fig. 12 or 15, ours beside the paper's."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.plots import slope_figure

    slope_figure(
        snakemake.input.slopes,
        snakemake.output.png,
        snakemake.output.pdf,
        title=params.spec["title"],
        xlabel=params.spec["xlabel"],
    )
