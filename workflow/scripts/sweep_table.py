"""Adapter: the cells of a sweep + the paper's values -> a tidy table (Tables 4-6)."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.tables import assemble_table

    assemble_table(
        params.spec,
        list(snakemake.input.cells),
        snakemake.input.get("paper"),
        snakemake.output.table,
    )
