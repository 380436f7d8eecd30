"""Adapter: the evolution histories -> Fig. 5 (PNG, PDF) and its data."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.plots import evolution_figure

    evolution_figure(
        params.spec,
        list(snakemake.input.histories),
        snakemake.output.png,
        snakemake.output.pdf,
        snakemake.output.table,
    )
