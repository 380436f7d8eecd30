"""Adapter: RNS -> RNSD by DAgger on its own states (swarmcore.learning.dagger)."""

import logging
from pathlib import Path

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.learning import dagger

    rec = dagger(
        params.spec,
        snakemake.input.dataset,
        snakemake.input.weights,
        snakemake.input.selection,
        snakemake.output.weights,
        snakemake.output.rounds,
        snakemake.output.summary,
        workers=snakemake.threads,
        # beside the outputs, not among them: Snakemake keeps them when a job is killed
        checkpoint=Path(snakemake.output.weights).parent,
    )
    logging.info("summary %s", rec)
