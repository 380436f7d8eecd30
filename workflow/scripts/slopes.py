"""Adapter: a sweep table + the paper's slopes -> the slopes of Figs. 12 and 15."""

from _stage import stage

with stage(snakemake):
    from swarmcore.tables import slope_table

    slope_table(snakemake.input.table, snakemake.input.paper, snakemake.output.table)
