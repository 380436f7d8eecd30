"""Do torch's instruction-set branches change the learned strategies' bits on this host?

Runs a probe under each setting of ``ATEN_CPU_CAPABILITY`` and ``MKL_CBWR`` (each in a fresh
process, as both are read when torch loads) and prints, per setting, the kernel branch torch
took and a hash of (a) a network's decisions on 20000 fixed rows and (b) its parameters after
20 Adam steps on fixed data. Hashes that differ between settings mean that a host whose CPU
takes another branch by default (AVX-512 against AVX2, Intel against AMD) trains and runs
other networks, and so produces other learned-strategy numbers (docs/reproducibility.md).

    .venv/bin/python benchmarks/torch_branches.py [--weights net.pt]

Without ``--weights`` the decisions are those of a freshly initialised network. A
measurement, not a test.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys

SETTINGS = (
    {},
    {"ATEN_CPU_CAPABILITY": "default"},
    {"ATEN_CPU_CAPABILITY": "avx2"},
    {"MKL_CBWR": "COMPATIBLE"},
    {"MKL_CBWR": "AVX2"},
    {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "AVX2"},
    {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "AVX2,STRICT"},
)


def probe(weights: str | None) -> str:
    """One line: the branch torch took, and the two hashes."""
    import numpy as np
    import torch

    from swarmcore.nets import FNN, Policy, Weights, init_weights, load_weights

    torch.set_num_threads(1)
    x = np.random.default_rng(0).normal(size=(20000, 30)).astype(np.float32)
    y = np.random.default_rng(1).normal(size=(20000, 2)).astype(np.float32)
    torch.manual_seed(0)
    net = FNN("relu")
    net.apply(init_weights)
    w = load_weights(weights) if weights else Weights.from_network(net, x.mean(0), x.std(0))
    heading, state = Policy(w).decide(x)
    decisions = hashlib.sha256(heading.tobytes() + state.tobytes()).hexdigest()[:16]

    opt = torch.optim.Adam(net.parameters())
    xt, yt = torch.from_numpy(x), torch.from_numpy(y)
    for i in range(20):
        rows = slice(512 * i, 512 * (i + 1))
        opt.zero_grad()
        ((net(xt[rows]) - yt[rows]) ** 2).mean().backward()
        opt.step()
    params = b"".join(p.detach().numpy().tobytes() for p in net.parameters())
    trained = hashlib.sha256(params).hexdigest()[:16]
    return f"{torch.backends.cpu.get_cpu_capability():8s} {decisions} {trained}"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--weights", help="a weights file (default: a fresh network)")
    ap.add_argument("--probe", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.probe:
        print(probe(args.weights))
        return
    cmd = [sys.executable, __file__, "--probe"] + (
        ["--weights", args.weights] if args.weights else []
    )
    print(f"{'setting':45s} {'branch':8s} {'decisions':16s} {'20 Adam steps':16s}")
    for extra in SETTINGS:
        env = {k: v for k, v in os.environ.items() if k not in ("ATEN_CPU_CAPABILITY", "MKL_CBWR")}
        out = subprocess.run(
            cmd, env={**env, **extra}, capture_output=True, text=True, check=True
        ).stdout.strip()
        label = " ".join(f"{k}={v}" for k, v in extra.items()) or "(this host's defaults)"
        print(f"{label:45s} {out}")


if __name__ == "__main__":
    main()
