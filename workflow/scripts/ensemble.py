"""Adapter: a group of trainings (swarmcore.learning.train_group); a killed job resumes on rerun."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.learning import train_group

    train_group(
        params.spec,
        snakemake.input.dataset,
        snakemake.output.weights,
        snakemake.output.summary,
        threads=snakemake.threads,
    )
