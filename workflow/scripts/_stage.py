"""Shared by the adapter scripts: the checkout's swarmcore, threads, the log, provenance.

Every adapter is ``with stage(snakemake) as params: <one swarmcore call>``. On entry this
puts the checkout's ``src/`` first on ``sys.path`` (so a copy of the repository runs its own
code, the code its artefact keys were computed from), caps numba's threads at the job's
``threads`` (Snakemake sets OMP_NUM_THREADS and friends, not NUMBA_NUM_THREADS), and sends
stderr and logging to the rule's log file. On success it writes the provenance record
(``output.provenance``) from the job's params, inputs, outputs and wall time, and makes the
outputs readable as the umask allows. Before and after the work it checks that the rule's
code still has the fingerprint its artefact key was computed with (an edit during a run fails
the job instead of mislabelling its artefact), and before the work that every stored input
has the checksum its record lists (a corrupted artefact fails the job, naming the file,
instead of reaching a table).

What this file does cannot change an artefact's content, so it is not part of the code
fingerprints that key the artefacts (the adapter script of each rule is).
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

SRC = Path(__file__).resolve().parents[2] / "src"


@contextlib.contextmanager
def stage(smk: Any) -> Iterator[Any]:
    threads = max(1, int(smk.threads))
    os.environ["NUMBA_NUM_THREADS"] = str(threads)  # read when numba is first imported
    sys.path.insert(0, str(SRC))
    log = open(smk.log[0], "w", buffering=1)  # noqa: SIM115 - kept open for the job's lifetime
    sys.stderr = log
    logging.basicConfig(
        stream=log, level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s"
    )
    from swarmcore import provenance
    from swarmcore.audit import check_inputs
    from swarmcore.io import give_plain_mode
    from swarmcore.plan.stages import check_code

    stamp = check_code(
        smk.rule, smk.params.code, SRC.parent, "since it was planned", spec=smk.params.spec
    )
    check_inputs(list(smk.input))
    started = provenance.now()
    t0 = time.perf_counter()
    logging.info("rule %s, key %s, %d thread(s)", smk.rule, smk.params.key, threads)
    note = provenance.resume_note(smk.output)
    if note is not None:  # an interrupted run of this artefact left its checkpoint
        logging.info(note)
        print(f"{smk.rule} {smk.params.key[:16]}: {note}", file=sys.__stderr__, flush=True)
    yield smk.params
    check_code(
        smk.rule, smk.params.code, SRC.parent, "while the job ran", stamp, spec=smk.params.spec
    )
    outputs = [f for name, f in smk.output.items() if name != "provenance"]
    provenance.write_provenance(
        smk.output.provenance,
        rule=smk.rule,
        key=smk.params.key,
        params=smk.params.spec,
        seeds=smk.params.seeds,
        code=smk.params.code,
        inputs=list(smk.input),
        outputs=outputs,
        started=started,
        wall_seconds=time.perf_counter() - t0,
        threads=threads,
    )
    give_plain_mode(*outputs, smk.output.provenance)
    logging.info("done in %.1f s", time.perf_counter() - t0)
