"""Adapter: every published table and figure -> the papermill report notebook and its HTML."""

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.report import build, provenance_link

    names = params.spec["names"]

    def paths(group):
        return dict(zip(names[group], list(snakemake.input[group]), strict=True))

    build(
        snakemake.input.notebook,
        {
            "tables": paths("tables"),
            "markdown": paths("markdown"),
            "figures": paths("figures"),
            # links relative to the published report, whose folder holds copies of the
            # records (rule publish_report), so that the folder can be moved or zipped
            "provenance": {n: provenance_link(n) for n in names["provenance"]},
            "extra": paths("extra"),
            "readme": snakemake.input.readme,
            "verdict": snakemake.input.get("verdict", ""),
            "config": params.spec["config"],
            "below_default": params.spec["below_default"],
        },
        snakemake.output.notebook,
        snakemake.output.html,
    )
