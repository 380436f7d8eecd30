# The paper's figures: sweeps (Figs. 6, 7, 9-11, 13, 14), slopes (Figs. 12, 15) and worlds
# (Figs. 2, 8), each as PNG and PDF with the paper's values drawn beside ours.


rule sweep_figure:
    """mI or dI of every strategy against the swept setting."""
    input:
        unpack(store_inputs("sweep_figure")),
    output:
        **store_outputs("sweep_figure"),
    log:
        store_log("sweep_figure"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("sweep_figure"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/sweep_figure.py"


rule slope_figure:
    """Bars of the slopes of Fig. 12 or 15, ours beside the paper's."""
    input:
        unpack(store_inputs("slope_figure")),
    output:
        **store_outputs("slope_figure"),
    log:
        store_log("slope_figure"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("slope_figure"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/slope_figure.py"


rule world_figure:
    """The start of an episode: targets, fitness rings, obstacles, the robots' grid."""
    input:
        unpack(store_inputs("world_figure")),
    output:
        **store_outputs("world_figure"),
    log:
        store_log("world_figure"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("world_figure"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/world_figure.py"


rule effect_figure:
    """Beyond the paper: the change in mI that obstacles cause, with its interval."""
    input:
        unpack(store_inputs("effect_figure")),
    output:
        **store_outputs("effect_figure"),
    log:
        store_log("effect_figure"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("effect_figure"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/effect_figure.py"
