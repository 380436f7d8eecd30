"""Adapter: one training (swarmcore.learning.train_network); a killed job resumes on rerun."""

import logging
from pathlib import Path

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.learning import train_network

    # Beside the outputs, not one of them: Snakemake keeps it when a job is killed.
    checkpoint = Path(snakemake.output.weights).with_name("checkpoint.pt")
    rec = train_network(
        params.spec,
        snakemake.input.dataset,
        snakemake.output.weights,
        snakemake.output.summary,
        checkpoint=checkpoint,
        threads=snakemake.threads,
    )
    logging.info(
        "validation error %.5f at step %d of %d, %.1f s",
        rec["validation_error"], rec["best_step"], rec["steps"], rec["seconds"],
    )  # fmt: skip
