# Regenerate the tables and figures of Li & Tan, "A Two-Stage Imitation Learning Framework
# for the Multi-Target Search Problem in Swarm Robotics", on the swarmcore simulator.
#
#     snakemake --cores 2 all                                 # every target that exists
#     snakemake --cores 2 table4 fig6 fig7                    # one paper artefact at a time
#     snakemake --cores 2 all --configfile config/smoke.yaml  # toy scale, under 3 minutes
#
# Targets: `all` and one per paper artefact (`snakemake --list-rules` shows them). Computed
# artefacts live under results/store/<rule>/<key>/ with a provenance.json beside each; the
# published names under results/tables/ and results/figures/ are copies of them. README.md
# says more; workflow/README.md says how the store, the keys and the rerun rules work.

from snakemake.utils import min_version

min_version("9.25")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/learning.smk"
include: "workflow/rules/sweeps.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/publish.smk"


rule all:
    """Every paper artefact (swarmcore.plan.registry), not the targets beyond the paper: those
    are built when named."""
    default_target: True
    input:
        PLAN.files("all"),
        PLAN.lost("all"),
    localrule: True


rule verify:
    """This build against the reference build (reference/default/): identical, or each
    differing cell with its test; the report shows the same verdict."""
    input:
        PLAN.verify.path("markdown"),
    log:
        "results/logs/verify.log",
    localrule: True
    run:
        verdict = open(input[0]).read()
        open(log[0], "w").write(verdict)
        print(verdict)


# One target rule per registry entry (swarmcore.plan.registry.TARGETS): `snakemake table4`.
for target in TARGETS:

    rule:
        f"{target.doc}"
        name:
            target.name
        input:
            PLAN.files(target.name),
            PLAN.lost(target.name),
        localrule: True
