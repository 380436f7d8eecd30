# The experiments of the paper's §5: one job per sweep cell (a strategy in one world,
# maps x runs_per_map episodes), then one table per sweep and the slopes of Figs. 12 and 15.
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
