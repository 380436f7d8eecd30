"""numba's cache of swarmcore's kernels (swarmcore.kernel_cache): shared by identical checkouts."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from swarmcore import kernel_cache
from swarmcore.codeprint import PACKAGE_DIR

SRC = Path(__file__).resolve().parents[1] / "src"

# Compile (or load) one small kernel of the checkout on sys.path[0]; report numba's counters.
_PROBE = """
import json, sys
import numpy as np
from swarmcore import rng
rng.uniform(np.uint64(7), 1, 2, 3)
stats = rng.uniform.stats
hits, misses = sum(stats.cache_hits.values()), sum(stats.cache_misses.values())
print(json.dumps({"hits": hits, "misses": misses, "dir": __import__("numba").config.CACHE_DIR}))
"""


def probe(src: Path, cache: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src), "NUMBA_CACHE_DIR": str(cache)}
    env.pop("NUMBA_CACHE_LOCATOR_CLASSES", None)
    r = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_a_copy_of_the_checkout_loads_the_kernels_compiled_by_another(tmp_path):
    cache = tmp_path / "cache"
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info")
    first, second = tmp_path / "a" / "src", tmp_path / "b" / "src"
    shutil.copytree(SRC, first, ignore=ignore)
    shutil.copytree(SRC, second, ignore=ignore)
    assert probe(first, cache) == {"hits": 0, "misses": 1, "dir": str(cache)}
    assert probe(second, cache)["hits"] == 1  # another path, the same code: no recompilation
    # an edit to the kernel's own file is seen (numba checks the file's SHA-256)
    path = second / "swarmcore" / "rng.py"
    path.write_text(path.read_text() + "\n_EDITED = 1\n")
    assert probe(second, cache)["misses"] == 1


def test_kernels_are_placed_by_their_module_inside_the_package():
    sub = kernel_cache.PackageCacheLocator.get_suitable_cache_subpath
    assert sub(str(PACKAGE_DIR / "rng.py")) == "swarmcore"
    assert sub(str(PACKAGE_DIR / "strategies" / "pfsms.py")) == "swarmcore_strategies"
    # a file outside the package is left to numba's own locators
    assert kernel_cache.PackageCacheLocator.from_function(len, "/elsewhere/x.py") is None


def test_the_cache_directory_follows_the_kernel_code(monkeypatch, tmp_path):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    fp = kernel_cache.kernel_fingerprint()[:16]
    assert kernel_cache.cache_dir() == tmp_path / "swarmcore" / "numba" / fp
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert kernel_cache.cache_dir() == tmp_path / "mine"
