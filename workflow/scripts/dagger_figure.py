"""Adapter: DAgger's rounds -> their figure (PNG, PDF) and table."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.plots import dagger_figure

    dagger_figure(
        params.spec,
        snakemake.input.rounds,
        snakemake.output.png,
        snakemake.output.pdf,
        snakemake.output.table,
    )
