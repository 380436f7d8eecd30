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
        episodes="results/store/cell/{key}/episodes.csv",
        provenance="results/store/cell/{key}/provenance.json",
    log:
        "results/logs/cell/{key}.log",
    benchmark:
        "results/benchmarks/cell/{key}.tsv"
    priority: chain_priority("cell")
    threads: config["workers"]
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        key=store_param("cell", "key"),
        spec=store_param("cell", "spec"),
        seeds=store_param("cell", "seeds"),
        code=store_param("cell", "code"),
    script:
        "../scripts/cell.py"


rule sweep_table:
    """A sweep's tidy table: our mI and dI beside the paper's, and the differences."""
    input:
        unpack(store_inputs("sweep_table")),
    output:
        table="results/store/sweep_table/{key}/table.csv",
        provenance="results/store/sweep_table/{key}/provenance.json",
    log:
        "results/logs/sweep_table/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("sweep_table", "key"),
        spec=store_param("sweep_table", "spec"),
        seeds=store_param("sweep_table", "seeds"),
        code=store_param("sweep_table", "code"),
    script:
        "../scripts/sweep_table.py"


rule slopes:
    """Extra mI per added target or collection time (Figs. 12 and 15), beside the paper's."""
    input:
        unpack(store_inputs("slopes")),
    output:
        table="results/store/slopes/{key}/slopes.csv",
        provenance="results/store/slopes/{key}/provenance.json",
    log:
        "results/logs/slopes/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("slopes", "key"),
        spec=store_param("slopes", "spec"),
        seeds=store_param("slopes", "seeds"),
        code=store_param("slopes", "code"),
    script:
        "../scripts/slopes.py"


rule obstacle_effect:
    """Beyond the paper: each cell with obstacles against its twin without, episode by episode."""
    input:
        unpack(store_inputs("obstacle_effect")),
    output:
        table="results/store/obstacle_effect/{key}/effect.csv",
        provenance="results/store/obstacle_effect/{key}/provenance.json",
    log:
        "results/logs/obstacle_effect/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("obstacle_effect", "key"),
        spec=store_param("obstacle_effect", "spec"),
        seeds=store_param("obstacle_effect", "seeds"),
        code=store_param("obstacle_effect", "code"),
    script:
        "../scripts/obstacle_effect.py"


rule wilcoxon:
    """Two-sided rank-sum tests of RNS and RNSE against every strategy in every setting (§5)."""
    input:
        unpack(store_inputs("wilcoxon")),
    output:
        table="results/store/wilcoxon/{key}/wilcoxon.csv",
        provenance="results/store/wilcoxon/{key}/provenance.json",
    log:
        "results/logs/wilcoxon/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("wilcoxon", "key"),
        spec=store_param("wilcoxon", "spec"),
        seeds=store_param("wilcoxon", "seeds"),
        code=store_param("wilcoxon", "code"),
    script:
        "../scripts/wilcoxon.py"


rule markdown:
    """A published table as Markdown, ours beside the paper's, marks from the rank-sum tests."""
    input:
        unpack(store_inputs("markdown")),
    output:
        markdown="results/store/markdown/{key}/table.md",
        provenance="results/store/markdown/{key}/provenance.json",
    log:
        "results/logs/markdown/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("markdown", "key"),
        spec=store_param("markdown", "spec"),
        seeds=store_param("markdown", "seeds"),
        code=store_param("markdown", "code"),
    script:
        "../scripts/markdown.py"
