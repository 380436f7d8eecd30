"""The learned numbers are the same on every x86-64 CPU (docs/reproducibility.md).

A probe runs every kind of arithmetic that a learned number goes through, in a fresh process
(as a workflow job runs), and hashes what comes out of each: the PFSMS data set (numba's
simulation, numpy's statistics), a K = 2 ensemble's trainings of a few hundred steps with SAE
pre-training (torch: MKL's products, ATen's kernels, Adam), network 0's decisions on fixed
rows (the ``mlp`` strategy's batched inference), and a 20-episode ``mlp`` simulation (the
network in the simulator's loop). The hashes are compared with those committed in
``tests/cross_cpu.json``, made on the host kind named there: a host of another kind that
passes gives the reference build's learned numbers to the last bit.

On one host the probe also runs with the host's AVX-512 branches hidden from numpy and numba
(the branches an AVX2-only host takes; torch's are pinned to AVX2 anyway), and without the
pins, where its torch hashes must change: a probe that cannot tell two branches apart would
pass everywhere and prove nothing. MKL's Intel-only branches cannot be hidden on an AMD host,
nor shown on one: the test on an Intel host is the check of MKL's AVX2 branch.

Regenerate the committed hashes (after a deliberate change of the arithmetic, with the reason
in the commit) with ``python tests/test_cross_cpu.py --write``.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

HASHES = Path(__file__).with_name("cross_cpu.json")
#: numpy's and numba's AVX-512 branches hidden: what an AVX2-only x86-64 host runs.
AVX2_HOST = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "NUMBA_CPU_NAME": "haswell",
}


def _digest(*arrays: object) -> str:
    import numpy as np

    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:16]


def probe() -> dict[str, str]:
    """The probe's hashes, one per kind of arithmetic (run in a fresh process)."""
    import numpy as np

    import swarmcore
    from swarmcore.dataset import build_dataset
    from swarmcore.nets import Policy, TrainConfig, load_weights
    from swarmcore.training import train_ensemble

    data = build_dataset(4000, seed=21, workers=1)
    out: dict[str, str] = {
        "dataset": _digest(*(getattr(data.train, f) for f in ("features", "heading", "state"))),
        "normalisation": _digest(data.mean, data.std),
    }
    kw = dict(
        net_type="ReLU_SAE", max_steps=300, eval_every=100, sae_steps=40, lr_decay=75,
        heading_error="wrapped", heading_frame="velocity",
    )  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        paths = [Path(tmp) / f"net{s}.pt" for s in (0, 1)]
        results = train_ensemble(data, [TrainConfig(seed=s, **kw) for s in (0, 1)], outs=paths)
        weights = [load_weights(p) for p in paths]
        for k, w in enumerate(weights):
            out[f"training_{k}"] = _digest(*(a for layer in w.layers for a in layer))
        out["validation_errors"] = _digest(np.array([r.validation_error for r in results]))
        rows = np.random.default_rng(5).normal(size=(5000, 30)) * data.std + data.mean
        heading, state = Policy(weights[0]).decide(rows)
        out["decisions"] = _digest(heading, state)
        sim = swarmcore.simulate(
            "mlp", weights=paths[0], targets=2, maps=4, runs_per_map=5, max_iters=1500, seed=3,
            workers=1,
        )  # fmt: skip
        out["simulation"] = _digest(sim.iterations, sim.censored)
    return out


def _run_probe(env: dict[str, str]) -> dict[str, str]:
    base = {k: v for k, v in os.environ.items() if k not in ("ATEN_CPU_CAPABILITY", "MKL_CBWR")}
    proc = subprocess.run(
        [sys.executable, __file__, "--probe"], env={**base, **env}, capture_output=True,
        text=True, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def committed() -> dict[str, str]:
    return json.loads(HASHES.read_text())["hashes"]


@pytest.fixture(scope="module")
def here() -> dict[str, str]:
    return _run_probe({})


def test_the_probe_gives_the_committed_hashes(here, committed):
    made_on = json.loads(HASHES.read_text())["made_on"]
    differ = sorted(k for k in committed if here.get(k) != committed[k])
    assert not differ, f"differ from the hashes made on {made_on}: {differ}"


def test_the_probe_gives_them_on_the_branches_of_an_avx2_host(here):
    assert _run_probe(AVX2_HOST) == here


def test_the_probe_sees_a_change_of_torch_branch(here):
    """Unpinned, with ATen's generic kernels: the same data set, other trainings."""
    other = _run_probe({"SWARMCORE_NATIVE_BRANCHES": "1", "ATEN_CPU_CAPABILITY": "default"})
    assert other["dataset"] == here["dataset"]
    assert other["training_0"] != here["training_0"]


if __name__ == "__main__":
    if "--probe" in sys.argv:
        print(json.dumps(probe()))
    elif "--write" in sys.argv:
        import platform

        import numba
        import numpy
        import torch

        from swarmcore.branches import host_kind

        record = {
            "made_on": f"{host_kind()}, {platform.machine()}",
            "versions": {"torch": torch.__version__, "numpy": numpy.__version__,
                         "numba": numba.__version__},
            "hashes": _run_probe({}),
        }  # fmt: skip
        HASHES.write_text(json.dumps(record, indent=1) + "\n")
        print(HASHES.read_text())
    else:
        sys.exit("usage: test_cross_cpu.py --probe | --write")
