"""Adapter: the cells of a sweep -> rank-sum tests of RNS and RNSE against every other strategy."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.tables import wilcoxon_table

    wilcoxon_table(params.spec, list(snakemake.input.cells), snakemake.output.table)
