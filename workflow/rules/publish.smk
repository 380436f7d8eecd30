# Published names: results/tables/<name>.csv and results/figures/<name>.{png,pdf}, each a
# copy (not a link) of a stored artefact, with that artefact's provenance record beside it.
# A changed key changes these rules' input paths, so the copy is redone; nothing else is.
# Each copy is checked against its artefact's record first (swarmcore.audit.publish): a
# stored file changed since its job is never published.


rule publish_table:
    """Copy a stored table (and its provenance) to results/tables/, checked first."""
    input:
        unpack(published_inputs("table")),
    output:
        table=reported("table", "results/tables/{name}.csv", "../report/table.rst"),
        provenance="results/tables/{name}.provenance.json",
    log:
        "results/logs/publish/table-{name}.log",
    localrule: True
    threads: 1
    params:
        **published_params("table"),
    run:
        publish(input, output, log[0])


rule publish_figure:
    """Copy a stored figure (PNG, PDF and provenance) to results/figures/, checked first."""
    input:
        unpack(published_inputs("figure")),
    output:
        png=reported("figure", "results/figures/{name}.png", "../report/figure.rst"),
        pdf="results/figures/{name}.pdf",
        provenance="results/figures/{name}.provenance.json",
    log:
        "results/logs/publish/figure-{name}.log",
    localrule: True
    threads: 1
    params:
        **published_params("figure"),
    run:
        publish(input, output, log[0])


rule publish_markdown:
    """Copy a stored Markdown table (and its provenance) to results/tables/, checked first."""
    input:
        unpack(published_inputs("markdown")),
    output:
        markdown="results/tables/{name}.md",
        provenance="results/tables/{name}.md.provenance.json",
    log:
        "results/logs/publish/markdown-{name}.log",
    localrule: True
    threads: 1
    run:
        publish(input, output, log[0])


rule verdict:
    """This build's tables of the paper against the reference build's, cell by cell
    (swarmcore.compare; reference/default/)."""
    input:
        unpack(store_inputs("verdict")),
    output:
        **store_outputs("verdict"),
    log:
        store_log("verdict"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **store_params("verdict"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/verdict.py"


rule report_notebook:
    """The report: a papermill-run notebook with every table, figure and claim, as HTML."""
    input:
        unpack(store_inputs("report_notebook")),
    output:
        **store_outputs("report_notebook"),
    log:
        store_log("report_notebook"),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        **store_params("report_notebook"),
    message:
        WHAT_IT_COMPUTES
    script:
        "../scripts/report.py"


rule publish_report:
    """Copy the report (and its provenance) to results/report/, checked first, with the
    provenance records it links to beside it (results/report/provenance/): the folder
    works wherever it is moved."""
    input:
        unpack(report_inputs),
    output:
        **report_outputs(),
        html=reported("report", "results/report/index.html", "../report/report.rst"),
        provenance="results/report/index.provenance.json",
    log:
        "results/logs/publish/report.log",
    localrule: True
    threads: 1
    params:
        **published_params("report"),
    run:
        publish(input, output, log[0])
