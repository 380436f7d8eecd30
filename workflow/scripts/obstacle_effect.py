"""Adapter: cells with obstacles and their twins without -> the paired change per cell."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.tables import obstacle_effect_table

    obstacle_effect_table(params.spec, list(snakemake.input.cells), snakemake.output.table)
