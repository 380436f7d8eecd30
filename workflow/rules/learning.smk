# Stages 1 and 2 of the paper's framework (§4.2-4.3): the PFSMS behaviour data set, the
# trainings of the four network types, Table 3 and the choice of RNS, then the evolution of
# RNS's last layer into RNSE (Fig. 5). The networks are simulated by the sweeps' `cell` rule
# (strategy mlp with the weights file as input). Keys, params and provenance as everywhere
# (workflow/rules/common.smk); swarmcore.learning holds what each rule runs. The chain data set
# -> trainings -> RNS -> evolution is the longest path of `all`, so its jobs go first when
# cores are free (chain_priority, workflow/rules/common.smk); the sweeps fill the other cores.


rule dataset:
    """The behaviour data set of PFSMS (§4.2.1): sampled, balanced, split 3:1:1 by map."""
    input:
        unpack(store_inputs("dataset")),
    output:
        dataset="results/store/dataset/{key}/dataset.npz",
        summary="results/store/dataset/{key}/summary.json",
        provenance="results/store/dataset/{key}/provenance.json",
    log:
        "results/logs/dataset/{key}.log",
    benchmark:
        "results/benchmarks/dataset/{key}.tsv"
    priority: 10
    threads: workflow.cores  # the head of the chain: every core, nothing else waits on it yet
    resources:
        mem_mb=6000,
        runtime=60,
    params:
        key=store_param("dataset", "key"),
        spec=store_param("dataset", "spec"),
        seeds=store_param("dataset", "seeds"),
        code=store_param("dataset", "code"),
    script:
        "../scripts/dataset.py"


rule train:
    """One network of one type and seed (§4.2.2-4.2.3); resumes from its checkpoint."""
    input:
        unpack(store_inputs("train")),
    output:
        weights="results/store/train/{key}/weights.pt",
        summary="results/store/train/{key}/training.json",
        provenance="results/store/train/{key}/provenance.json",
    log:
        "results/logs/train/{key}.log",
    benchmark:
        "results/benchmarks/train/{key}.tsv"
    priority: chain_priority("train")
    threads: config["train"]["threads"]
    resources:
        mem_mb=3000,
        runtime=120,
    params:
        key=store_param("train", "key"),
        spec=store_param("train", "spec"),
        seeds=store_param("train", "seeds"),
        code=store_param("train", "code"),
    script:
        "../scripts/train.py"


rule network_table:
    """Table 3: errors, mI and dI of the four network types, beside the paper's."""
    input:
        unpack(store_inputs("network_table")),
    output:
        table="results/store/network_table/{key}/table.csv",
        networks="results/store/network_table/{key}/networks.csv",
        provenance="results/store/network_table/{key}/provenance.json",
    log:
        "results/logs/network_table/{key}.log",
    priority: 5
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("network_table", "key"),
        spec=store_param("network_table", "spec"),
        seeds=store_param("network_table", "seeds"),
        code=store_param("network_table", "code"),
    script:
        "../scripts/network_table.py"


rule select:
    """RNS: the network of the selected type with the lowest simulated mI (§4.2.4)."""
    input:
        unpack(store_inputs("select")),
    output:
        weights="results/store/select/{key}/weights.pt",
        summary="results/store/select/{key}/selection.json",
        provenance="results/store/select/{key}/provenance.json",
    log:
        "results/logs/select/{key}.log",
    priority: 9
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("select", "key"),
        spec=store_param("select", "spec"),
        seeds=store_param("select", "seeds"),
        code=store_param("select", "code"),
    script:
        "../scripts/select.py"


rule evolve:
    """Stage 2 (§4.3): the last layer of RNS optimised under simulated fitness; RNSE."""
    input:
        unpack(store_inputs("evolve")),
    output:
        weights="results/store/evolve/{key}/weights.pt",
        history="results/store/evolve/{key}/history.csv",
        summary="results/store/evolve/{key}/summary.json",
        provenance="results/store/evolve/{key}/provenance.json",
    log:
        "results/logs/evolve/{key}.log",
    benchmark:
        "results/benchmarks/evolve/{key}.tsv"
    priority: chain_priority("evolve")
    threads: config["workers"]
    resources:
        mem_mb=3000,
        runtime=120,
    params:
        key=store_param("evolve", "key"),
        spec=store_param("evolve", "spec"),
        seeds=store_param("evolve", "seeds"),
        code=store_param("evolve", "code"),
    script:
        "../scripts/evolve.py"


rule evolution_figure:
    """Fig. 5: the recorded best per generation and the fresh re-measurements."""
    input:
        unpack(store_inputs("evolution_figure")),
    output:
        png=report(
            "results/store/evolution_figure/{key}/figure.png",
            caption="../report/figure.rst",
            category="Figures",
        ),
        pdf="results/store/evolution_figure/{key}/figure.pdf",
        table="results/store/evolution_figure/{key}/curve.csv",
        provenance="results/store/evolution_figure/{key}/provenance.json",
    log:
        "results/logs/evolution_figure/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("evolution_figure", "key"),
        spec=store_param("evolution_figure", "spec"),
        seeds=store_param("evolution_figure", "seeds"),
        code=store_param("evolution_figure", "code"),
    script:
        "../scripts/evolution_figure.py"
