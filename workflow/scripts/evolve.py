"""Adapter: RNS -> RNSE by GFWA or sep-CMA on its last layer (swarmcore.learning.evolve)."""

import logging
from pathlib import Path

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.learning import evolve

    # Beside the outputs, not one of them: Snakemake keeps it when a job is killed.
    checkpoint = Path(snakemake.output.weights).with_name("checkpoint.json")
    rec = evolve(
        params.spec,
        snakemake.input.weights,
        snakemake.output.weights,
        snakemake.output.history,
        snakemake.output.summary,
        checkpoint=checkpoint,
        workers=snakemake.threads,
    )
    logging.info("summary %s", rec)
