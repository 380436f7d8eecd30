"""Adapter: a published table (and its rank-sum tests) -> Markdown, ours beside the paper's."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.markdown import markdown_table

    markdown_table(
        params.spec,
        snakemake.input.table,
        snakemake.output.markdown,
        wilcoxon=snakemake.input.get("wilcoxon"),
    )
