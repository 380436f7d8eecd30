"""Adapter: this build's published tables against the reference build's (swarmcore.compare)."""

import logging

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.compare import verify

    verdicts = verify(
        list(snakemake.input.tables),
        params.spec["names"],
        list(snakemake.input.reference),
        params.spec["config"],
        snakemake.output.table,
        snakemake.output.markdown,
    )
    for name, verdict in verdicts.items():
        logging.info("%s: %s", name, verdict)
