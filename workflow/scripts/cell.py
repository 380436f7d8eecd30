"""Adapter: one sweep cell -> one CSV row per episode (swarmcore.cells.run_cell)."""

import logging

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.cells import run_cell

    summary = run_cell(
        params.spec,
        snakemake.output.episodes,
        workers=snakemake.threads,
        weights=snakemake.input.get("weights"),
    )
    logging.info("summary %s", summary)
