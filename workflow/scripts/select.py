"""Adapter: the networks of one type and their simulations -> RNS (the lowest mI)."""

import logging

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.learning import select_network

    rec = select_network(
        params.spec,
        list(snakemake.input.weights),
        list(snakemake.input.trainings),
        list(snakemake.input.cells),
        snakemake.output.weights,
        snakemake.output.summary,
    )
    logging.info("chose seed %d, mI %.2f", rec["chosen_seed"], rec["chosen_mI"])
