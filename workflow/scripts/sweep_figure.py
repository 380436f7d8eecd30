"""Adapter: a sweep table -> mI or dI against the setting, ours beside the paper's."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.plots import sweep_figure

    spec = params.spec
    sweep_figure(
        snakemake.input.table,
        snakemake.output.png,
        snakemake.output.pdf,
        metric=spec["metric"],
        title=spec["title"],
        xlabel=spec["xlabel"],
        reference=snakemake.input.get("reference"),
        reference_label=spec["reference_label"],
        bound=spec.get("bound", False),
    )
