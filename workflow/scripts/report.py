"""Adapter: every published table and figure -> the papermill report notebook and its HTML."""

import os

from _stage import stage

with stage(snakemake) as params:
    from swarmcore.report import build

    names = params.spec["names"]
    html_dir = os.path.dirname(snakemake.output.html)

    def paths(group, relative=False):
        files = list(snakemake.input[group])
        if relative:  # links in the HTML, from where it is published (results/report/)
            files = [os.path.relpath(f, "results/report") for f in files]
        return dict(zip(names[group], files, strict=True))

    build(
        snakemake.input.notebook,
        {
            "tables": paths("tables"),
            "markdown": paths("markdown"),
            "figures": paths("figures"),
            "provenance": paths("provenance", relative=True),
            "extra": paths("extra"),
            "readme": snakemake.input.readme,
            "verdict": snakemake.input.get("verdict", ""),
            "config": params.spec["config"],
        },
        snakemake.output.notebook,
        snakemake.output.html,
    )
