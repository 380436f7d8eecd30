"""Adapter: trainings + their simulations + the paper's values -> Table 3."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.learning import network_table

    network_table(
        list(snakemake.input.trainings),
        list(snakemake.input.cells),
        snakemake.input.paper,
        snakemake.output.table,
        snakemake.output.networks,
    )
