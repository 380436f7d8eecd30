# Stages 1 and 2 of the paper's framework (§4.2-4.3): the PFSMS behaviour data set, the
# trainings of the four network types (grouped into jobs by train.group), Table 3 and the choice of RNS, then the evolution of
# RNS's last layer into RNSE (Fig. 5). The networks are simulated by the sweeps' `cell` rule
# (strategy mlp with the weights file as input). Keys, params and provenance as everywhere
# (workflow/rules/common.smk); swarmcore.learning holds what each rule runs. The chain data set
# -> trainings -> RNS -> evolution is the longest path of `all`, so its jobs go first when
# cores are free (chain_priority, workflow/rules/common.smk); the sweeps fill the other cores.
# Beyond the paper, dagger_run trains RNS on its own states labelled by PFSMS (DAgger) into
# RNSD (docs/dagger.md); only the target dagger and configs with rnsd in strategies ask for it.


rule dataset:
    """The behaviour data set of PFSMS (§4.2.1): sampled, balanced, split 3:1:1 by map."""
    input:
        unpack(store_inputs("dataset")),
    output:
        **store_outputs("dataset"),
    log:
        store_log("dataset"),
    benchmark:
        store_benchmark("dataset")
    priority: 10
    threads: every_core()  # the head of the chain: every core, nothing else waits on it yet
    resources:
        mem_mb=6000,
        runtime=60,
    params:
        **store_params("dataset"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/dataset.py"


rule ensemble:
    """A group of networks (train.group) trained in one job, each type's as one batched
    ensemble (§4.2.2-4.2.3); resumes from its checkpoint."""
    input:
        unpack(store_inputs("ensemble")),
    output:
        **store_outputs("ensemble"),
    log:
        store_log("ensemble"),
    benchmark:
        store_benchmark("ensemble")
    priority: chain_priority("ensemble")
    threads: config["train"]["threads"]
    resources:
        mem_mb=3000,
        runtime=120,
    params:
        **store_params("ensemble"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/ensemble.py"


rule train:
    """One network of one type and seed, out of its group's job: the artefact its Table-3
    cells, RNS and the report read."""
    input:
        unpack(store_inputs("train")),
    output:
        **store_outputs("train"),
    log:
        store_log("train"),
    priority: chain_priority("train")
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("train"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/train.py"


rule network_table:
    """Table 3: errors, mI and dI of the four network types, beside the paper's."""
    input:
        unpack(store_inputs("network_table")),
    output:
        **store_outputs("network_table"),
    log:
        store_log("network_table"),
    priority: 5
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("network_table"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/network_table.py"


rule select:
    """RNS: the network of the selected type with the lowest simulated mI (§4.2.4)."""
    input:
        unpack(store_inputs("select")),
    output:
        **store_outputs("select"),
    log:
        store_log("select"),
    priority: 9
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("select"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/select.py"


rule evolve:
    """Stage 2 (§4.3): the last layer of RNS optimised under simulated fitness; RNSE."""
    input:
        unpack(store_inputs("evolve")),
    output:
        **store_outputs("evolve"),
    log:
        store_log("evolve"),
    benchmark:
        store_benchmark("evolve")
    priority: chain_priority("evolve")
    threads: config["workers"]
    resources:
        mem_mb=3000,
        runtime=120,
    params:
        **store_params("evolve"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/evolve.py"


rule evolution_figure:
    """Fig. 5: the recorded best per generation and the fresh re-measurements."""
    input:
        unpack(store_inputs("evolution_figure")),
    output:
        **store_outputs("evolution_figure"),
    log:
        store_log("evolution_figure"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("evolution_figure"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/evolution_figure.py"


rule dagger_run:
    """Beyond the paper: RNS trained on its own states labelled by PFSMS (DAgger); RNSD."""
    input:
        unpack(store_inputs("dagger_run")),
    output:
        **store_outputs("dagger_run"),
    log:
        store_log("dagger_run"),
    benchmark:
        store_benchmark("dagger_run")
    threads: every_core()  # a chain of its own: visits, trainings and evaluations in turn
    resources:
        mem_mb=4000,
        runtime=60,
    params:
        **store_params("dagger_run"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/dagger_run.py"


rule dagger_figure:
    """Beyond the paper: DAgger's rounds, drawn (disagreement, validation error, mI)."""
    input:
        unpack(store_inputs("dagger_figure")),
    output:
        **store_outputs("dagger_figure"),
    log:
        store_log("dagger_figure"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("dagger_figure"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/dagger_figure.py"
