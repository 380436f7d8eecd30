# The experiments of the paper's §5: one job per sweep cell (a strategy in one world,
# maps x runs_per_map episodes), then one table per sweep and the slopes of Figs. 12 and 15;
# beyond the paper, the paired change that obstacles cause.
# A cell is keyed by its world, strategy, episodes, seed and code, not by the sweep asking for
# it, so cells shared by several sweeps (50 robots, 10 targets, 10 collection times) run once.


rule cell:
    """One sweep cell: per-episode iterations and censoring of one strategy in one world."""
    input:
        unpack(store_inputs("cell")),
    output:
        **store_outputs("cell"),
    log:
        store_log("cell"),
    benchmark:
        store_benchmark("cell")
    priority: chain_priority("cell")
    threads: config["workers"]
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        **store_params("cell"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/cell.py"


rule sweep_table:
    """A sweep's tidy table: our mI and dI beside the paper's, and the differences."""
    input:
        unpack(store_inputs("sweep_table")),
    output:
        **store_outputs("sweep_table"),
    log:
        store_log("sweep_table"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("sweep_table"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/sweep_table.py"


rule slopes:
    """Extra mI per added target or collection time (Figs. 12 and 15), beside the paper's."""
    input:
        unpack(store_inputs("slopes")),
    output:
        **store_outputs("slopes"),
    log:
        store_log("slopes"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("slopes"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/slopes.py"


rule obstacle_effect:
    """Beyond the paper: each cell with obstacles against its twin without, episode by episode."""
    input:
        unpack(store_inputs("obstacle_effect")),
    output:
        **store_outputs("obstacle_effect"),
    log:
        store_log("obstacle_effect"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("obstacle_effect"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/obstacle_effect.py"


rule wilcoxon:
    """Two-sided rank-sum tests of RNS and RNSE against every strategy in every setting (§5)."""
    input:
        unpack(store_inputs("wilcoxon")),
    output:
        **store_outputs("wilcoxon"),
    log:
        store_log("wilcoxon"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("wilcoxon"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/wilcoxon.py"


rule markdown:
    """A published table as Markdown, ours beside the paper's, marks from the rank-sum tests."""
    input:
        unpack(store_inputs("markdown")),
    output:
        **store_outputs("markdown"),
    log:
        store_log("markdown"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("markdown"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/markdown.py"
