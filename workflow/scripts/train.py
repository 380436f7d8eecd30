"""Adapter: one network out of its group's training (swarmcore.learning.extract_network)."""

import logging

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.learning import extract_network

    rec = extract_network(
        params.spec,
        snakemake.input.networks,
        snakemake.input.trainings,
        snakemake.output.weights,
        snakemake.output.summary,
    )
    logging.info(
        "validation error %.5f at step %d of %d, %.1f s",
        rec["validation_error"], rec["best_step"], rec["steps"], rec["seconds"],
    )  # fmt: skip
