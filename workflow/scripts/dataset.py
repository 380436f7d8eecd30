"""Adapter: the dataset spec -> the balanced PFSMS data set (swarmcore.learning.make_dataset)."""

import logging

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.learning import make_dataset

    info = make_dataset(
        params.spec, snakemake.output.dataset, snakemake.output.summary, snakemake.threads
    )
    logging.info("raw share %.3f, balanced share %.3f", info["raw_share"], info["balanced_share"])
