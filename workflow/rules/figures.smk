# The paper's figures: sweeps (Figs. 6, 7, 9-11, 13, 14), slopes (Figs. 12, 15) and worlds
# (Figs. 2, 8), each as PNG and PDF with the paper's values drawn beside ours.


rule sweep_figure:
    """mI or dI of every strategy against the swept setting."""
    input:
        unpack(store_inputs("sweep_figure")),
    output:
        png=report(
            "results/store/sweep_figure/{key}/figure.png",
            caption="../report/figure.rst",
            category="Figures",
        ),
        pdf="results/store/sweep_figure/{key}/figure.pdf",
        provenance="results/store/sweep_figure/{key}/provenance.json",
    log:
        "results/logs/sweep_figure/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("sweep_figure", "key"),
        spec=store_param("sweep_figure", "spec"),
        seeds=store_param("sweep_figure", "seeds"),
        code=store_param("sweep_figure", "code"),
    script:
        "../scripts/sweep_figure.py"


rule slope_figure:
    """Bars of the slopes of Fig. 12 or 15, ours beside the paper's."""
    input:
        unpack(store_inputs("slope_figure")),
    output:
        png=report(
            "results/store/slope_figure/{key}/figure.png",
            caption="../report/figure.rst",
            category="Figures",
        ),
        pdf="results/store/slope_figure/{key}/figure.pdf",
        provenance="results/store/slope_figure/{key}/provenance.json",
    log:
        "results/logs/slope_figure/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("slope_figure", "key"),
        spec=store_param("slope_figure", "spec"),
        seeds=store_param("slope_figure", "seeds"),
        code=store_param("slope_figure", "code"),
    script:
        "../scripts/slope_figure.py"


rule world_figure:
    """The start of an episode: targets, fitness rings, obstacles, the robots' grid."""
    input:
        unpack(store_inputs("world_figure")),
    output:
        png=report(
            "results/store/world_figure/{key}/figure.png",
            caption="../report/figure.rst",
            category="Figures",
        ),
        pdf="results/store/world_figure/{key}/figure.pdf",
        provenance="results/store/world_figure/{key}/provenance.json",
    log:
        "results/logs/world_figure/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("world_figure", "key"),
        spec=store_param("world_figure", "spec"),
        seeds=store_param("world_figure", "seeds"),
        code=store_param("world_figure", "code"),
    script:
        "../scripts/world_figure.py"


rule effect_figure:
    """Beyond the paper: the change in mI that obstacles cause, with its interval."""
    input:
        unpack(store_inputs("effect_figure")),
    output:
        png="results/store/effect_figure/{key}/figure.png",
        pdf="results/store/effect_figure/{key}/figure.pdf",
        provenance="results/store/effect_figure/{key}/provenance.json",
    log:
        "results/logs/effect_figure/{key}.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        key=store_param("effect_figure", "key"),
        spec=store_param("effect_figure", "spec"),
        seeds=store_param("effect_figure", "seeds"),
        code=store_param("effect_figure", "code"),
    script:
        "../scripts/effect_figure.py"
