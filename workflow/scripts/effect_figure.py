"""Adapter: an obstacle-effect table -> the change in mI with its interval against the setting."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.plots import effect_figure

    spec = params.spec
    effect_figure(
        snakemake.input.table,
        snakemake.output.png,
        snakemake.output.pdf,
        title=spec["title"],
        xlabel=spec["xlabel"],
        xscale=spec["xscale"],
        mark=spec.get("mark"),
        mark_label=spec.get("mark_label"),
    )
