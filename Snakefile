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
    """Every paper artefact whose stage exists (the others say why they cannot run yet); not the
    targets beyond the paper (experiments.BEYOND_TARGETS), built when named."""
    default_target: True
    input:
        target_files("all"),
    localrule: True


rule table3:
    """Table 3: train/validation/test error, mI and dI of the four network types."""
    input:
        target_files("table3"),
    localrule: True


rule table4:
    """Table 4: mI and dI with population 25-200 and 10 targets."""
    input:
        target_files("table4"),
    localrule: True


rule table5:
    """Table 5: mI and dI with 1-50 targets and 50 robots."""
    input:
        target_files("table5"),
    localrule: True


rule table6:
    """Table 6: mI and dI with collection times 1-50 (50 robots, 10 targets)."""
    input:
        target_files("table6"),
    localrule: True


rule fig2:
    """Fig. 2: the start of an episode (targets, fitness rings, the robots' grid)."""
    input:
        target_files("fig2"),
    localrule: True


rule fig5:
    """Fig. 5: the GFWA convergence curve of the network's last layer."""
    input:
        target_files("fig5"),
    localrule: True


rule fig6:
    """Fig. 6: mI against population size."""
    input:
        target_files("fig6"),
    localrule: True


rule fig7:
    """Fig. 7: dI against population size."""
    input:
        target_files("fig7"),
    localrule: True


rule fig8:
    """Fig. 8: the start of an episode with 100 small obstacles."""
    input:
        target_files("fig8"),
    localrule: True


rule fig9:
    """Fig. 9: mI against population size with 100 small obstacles."""
    input:
        target_files("fig9"),
    localrule: True


rule fig10:
    """Fig. 10: mI against the number of targets."""
    input:
        target_files("fig10"),
    localrule: True


rule fig11:
    """Fig. 11: dI against the number of targets."""
    input:
        target_files("fig11"),
    localrule: True


rule fig12:
    """Fig. 12: extra mI for one added target (slopes of Fig. 10)."""
    input:
        target_files("fig12"),
    localrule: True


rule fig13:
    """Fig. 13: mI against the collection times of targets."""
    input:
        target_files("fig13"),
    localrule: True


rule fig14:
    """Fig. 14: dI against the collection times of targets."""
    input:
        target_files("fig14"),
    localrule: True


rule fig15:
    """Fig. 15: extra mI for one added collection time (slopes of Fig. 13)."""
    input:
        target_files("fig15"),
    localrule: True


rule obstacle_count:
    """Beyond the paper, not in `all`: mI against the number of obstacles (sweeps.obstacle_count),
    each cell against the same episodes without."""
    input:
        target_files("obstacle_count"),
    localrule: True


rule obstacle_push:
    """Beyond the paper, not in `all`: what Fig. 9's obstacles change with other
    sizes of the avoidance push (sweeps.obstacle_push), against the same episodes."""
    input:
        target_files("obstacle_push"),
    localrule: True


rule obstacle_lookahead:
    """Beyond the paper, not in `all`: what Fig. 9's obstacles change when the avoidance
    rule looks further ahead (sweeps.obstacle_lookahead), against the same episodes."""
    input:
        target_files("obstacle_lookahead"),
    localrule: True


rule report:
    """The report: every table and figure, ours beside the paper's (papermill notebook)."""
    input:
        target_files("report"),
    localrule: True
