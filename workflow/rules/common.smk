# Helpers shared by every rule file. Config validation, the plan of artefacts, and the input,
# output, param and target functions the rules call. No rules here, and no science: the plan
# is swarmcore.plan (the registry of targets, the planner), the keys swarmcore.store.

import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

# 1. This checkout's swarmcore (not whichever one is installed): the keys are fingerprints of
#    the code in src/, and the adapter scripts import the same src/ (workflow/scripts/_stage.py).
REPO = Path(workflow.basedir)
sys.path.insert(0, str(REPO / "src"))

from swarmcore.audit import publish  # noqa: E402
from swarmcore.errors import ConfigError  # noqa: E402
from swarmcore.plan import TARGETS, plan  # noqa: E402
from swarmcore.plan.checks import check_config  # noqa: E402
from swarmcore.plan.describe import Catalogue  # noqa: E402
from swarmcore.plan.planner import group_types  # noqa: E402
from swarmcore.plan.scale import scale_note  # noqa: E402
from swarmcore.plan.stages import STAGES  # noqa: E402
from swarmcore.report import provenance_link  # noqa: E402

# 2. The config against its schema (a misspelled key, a value out of its range, NaN or inf),
#    then every artefact it asks for, keyed by hash (docs/store.md): a bad value or a bad file
#    of the paper's values stops here, with one line naming it, before any job runs.
try:
    check_config(config, REPO / "workflow/schemas/config.schema.yaml")
    PLAN = plan(config, repo=REPO)
except ConfigError as exc:
    raise WorkflowError(str(exc)) from None
#: What every artefact and published file is, in words (job messages, report labels).
CATALOGUE = Catalogue(PLAN)


class _JobLine:
    """What a store job computes, for its `message:` (WHAT_IT_COMPUTES).

    Snakemake formats a message with str.format and this module's globals, and a format
    field cannot call a function; its format spec can hold fields, though, and is handed to
    the object's __format__. So "{JOB:{rule}/{wildcards.key}}" becomes, per job,
    CATALOGUE.job(rule, key): "cell 84919bbec644bc0d: pfsms, 50 robots, ...". A message
    replaces Snakemake's own job block (inputs, outputs, wildcards, priority); with
    --verbose the message is empty, and Snakemake prints that block instead.
    """

    def __format__(self, spec):
        if getattr(workflow.output_settings, "verbose", False):
            return ""
        rule_name, _, key = spec.partition("/")
        return CATALOGUE.job(rule_name, key)


JOB = _JobLine()
#: The `message:` of every store rule (a format string; see _JobLine).
WHAT_IT_COMPUTES = "{JOB:{rule}/{wildcards.key}}"


def artefact(rule_name, wildcards):
    return PLAN.store.get(rule_name, wildcards.key)


def store_inputs(rule_name):
    """Named inputs of a store rule's job (upstream artefacts and source files)."""

    def inputs(wildcards):
        return artefact(rule_name, wildcards).input_paths()

    return inputs


def store_outputs(rule_name):
    """A store rule's outputs: the files its stage writes (swarmcore.plan.stages.STAGES) in
    its artefact's folder, and the provenance record. `snakemake --report` shows the
    published copies (`reported`), which carry the paper's names, not these."""
    folder = f"results/store/{rule_name}/{{key}}"
    out = {n: f"{folder}/{f}" for n, f in STAGES[rule_name].files.items()}
    return {**out, "provenance": f"{folder}/provenance.json"}


def store_log(rule_name):
    return f"results/logs/{rule_name}/{{key}}.log"


def store_benchmark(rule_name):
    return f"results/benchmarks/{rule_name}/{{key}}.tsv"


def store_params(rule_name):
    """A store rule's params: its artefact's full key, spec (parameters), seeds and code
    fingerprint, which the adapter script reads and the provenance record keeps."""

    def param(name):
        def value(wildcards):
            a = artefact(rule_name, wildcards)
            return {
                "key": a.full_key,
                "spec": a.params,
                "seeds": a.seeds,
                "code": a.code,
            }[name]

        return value

    return {name: param(name) for name in ("key", "spec", "seeds", "code")}


#: The learning chain is the longest path of `all`: the data set, the trainings of the type RNS
#: is chosen from, their Table-3 simulations, the choice of RNS, the evolution of RNSE (the
#: first optimiser), then RNSE's cells. Its jobs take a free core first; the other trainings,
#: Table 3's other simulations, sep-CMA-ES, RNS's cells and the hand-written strategies' cells
#: fill the rest, in that order (the short cells last: they pack the end).
CHAIN_PRIORITY = {
    "train": {True: 10, False: 6},
    "table3_cell": {True: 9, False: 5},
    "evolve": {True: 8, False: 4},
    "rnse_cell": 7,
    "rns_cell": 3,
}


def every_core(on_a_cluster=8):
    """Every core of a local run (--cores); ``on_a_cluster`` where Snakemake submits jobs
    and has no total (profiles/slurm sets the job's threads; --max-threads caps them).
    """
    try:
        return workflow.cores
    except WorkflowError:
        return on_a_cluster


def chain_priority(rule_name):
    """The `priority:` of a store rule's job: CHAIN_PRIORITY by where it stands in the chain."""

    def priority(wildcards):
        a = artefact(rule_name, wildcards)
        if rule_name == "train":
            return CHAIN_PRIORITY["train"][a.params["net_type"] == config["select"]]
        if rule_name == "ensemble":
            on_chain = config["select"] in group_types(a.params["networks"])
            return CHAIN_PRIORITY["train"][on_chain]
        if rule_name == "evolve":
            first = a.params["optimiser"] == config["evolve"]["optimisers"][0]
            return CHAIN_PRIORITY["evolve"][first]
        weights = a.inputs.get("weights")  # a cell: the network it simulates, if any
        if weights is None:
            return 0
        # named so that `--lint`'s pattern for a rule does not match the test below
        made_by = weights.rule
        if made_by == "train":
            on_chain = weights.params["net_type"] == config["select"]
            return CHAIN_PRIORITY["table3_cell"][on_chain]
        return CHAIN_PRIORITY["rnse_cell" if made_by == "evolve" else "rns_cell"]

    return priority


#: The category of each kind of published file in `snakemake --report`.
REPORT_CATEGORIES = {"table": "Tables", "figure": "Figures", "report": "Report"}


def reported(kind, path, caption):
    """A published file (``kind``: table, figure or report) as `snakemake --report` shows
    it: in its category, labelled by the paper's item and its title, with ``caption`` (a
    file relative to the rules' folder, rendered with the job's params from
    `published_params`)."""

    def labels(wildcards):
        name = wildcards.get("name", "index")
        return CATALOGUE.labels(kind, name)

    return report(
        path, caption=caption, category=REPORT_CATEGORIES[kind], labels=labels
    )


def published_params(kind):
    """What a published file's report caption says: its title, and the build's scale
    when that is below the default (empty otherwise)."""
    return {
        "title": lambda wildcards: CATALOGUE.title(
            kind, wildcards.get("name", "index")
        ),
        "scale": scale_note(PLAN.below_default),
    }


def report_records():
    """The provenance record of every table and figure the report links to: output name ->
    (stored record, its copy in results/report/, at the link the report carries)."""
    a = PLAN.report
    names = a.params["names"]["provenance"]
    stored = [o.path() for o in a.inputs["provenance"]]
    return {
        f"record_{n}": (s, f"results/report/{provenance_link(n)}")
        for n, s in zip(names, stored, strict=True)
    }


def report_inputs(wildcards):
    """The report and the records it links to, as the publishing rule reads them."""
    records = {n: s for n, (s, _) in report_records().items()}
    return {
        "html": PLAN.report.path("html"),
        "provenance": PLAN.report.provenance,
        **records,
    }


def report_outputs():
    return {n: copy for n, (_, copy) in report_records().items()}


def published_inputs(kind):
    """The stored artefact (and its provenance) behind a published table or figure."""

    def inputs(wildcards):
        try:
            a = PLAN.published_source(kind, wildcards.name)
        except KeyError as exc:
            raise WorkflowError(str(exc)) from None
        return a.output_paths()

    return inputs


wildcard_constraints:
    key="[0-9a-f]{16}",
    name="[a-z0-9_]+",
