"""Code fingerprints: what a stage's code is, followed through what it uses."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from conftest import REPO

from swarmcore import codeprint


def make_pkg(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        p = root / "swarmcore" / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return root


PKG = {
    "__init__.py": "",
    "engine.py": '''
        """The engine."""
        import numpy as np

        FACTOR = 2

        def simulate(n):
            """Docstring."""
            return np.arange(n) * FACTOR

        def unrelated():
            return 1
    ''',
    "plots.py": """
        def plot(x):
            return x
    """,
    "experiments.py": """
        from .engine import simulate
        from . import plots

        def run_cell(n):
            return helper(simulate(n))

        def helper(x):
            return x

        def assemble_table(rows):
            return sorted(rows)

        def figure(x):
            return plots.plot(x)
    """,
}


PKG = {name: textwrap.dedent(text) for name, text in PKG.items()}


def fingerprints(root: Path) -> dict[str, str]:
    fp = codeprint.CodeFingerprinter(root)
    return {
        e: fp.fingerprint([e])
        for e in (
            "swarmcore.experiments:run_cell",
            "swarmcore.experiments:assemble_table",
            "swarmcore.experiments:figure",
        )
    }


def test_fingerprint_ignores_docstrings_comments_and_formatting(tmp_path):
    before = fingerprints(make_pkg(tmp_path / "a", PKG))
    edited = dict(PKG)
    edited["engine.py"] = PKG["engine.py"].replace(
        '"""Docstring."""', '"""Another text."""  # note'
    )
    edited["engine.py"] = edited["engine.py"].replace(
        "np.arange(n) * FACTOR", "np.arange( n )*FACTOR"
    )
    assert fingerprints(make_pkg(tmp_path / "b", edited)) == before


def test_fingerprint_follows_what_a_function_uses(tmp_path):
    before = fingerprints(make_pkg(tmp_path / "a", PKG))
    # a change in the imported simulator changes run_cell only
    sim = dict(PKG, **{"engine.py": PKG["engine.py"].replace("FACTOR = 2", "FACTOR = 3")})
    after = fingerprints(make_pkg(tmp_path / "b", sim))
    assert after["swarmcore.experiments:run_cell"] != before["swarmcore.experiments:run_cell"]
    assert (
        after["swarmcore.experiments:assemble_table"]
        == before["swarmcore.experiments:assemble_table"]
    )
    assert after["swarmcore.experiments:figure"] == before["swarmcore.experiments:figure"]
    # a function nobody selected changes nothing
    unused = dict(PKG, **{"engine.py": PKG["engine.py"].replace("return 1", "return 2")})
    assert fingerprints(make_pkg(tmp_path / "c", unused)) == before
    # a helper in the same module counts for the function that calls it
    helper = dict(
        PKG,
        **{
            "experiments.py": PKG["experiments.py"].replace(
                "def helper(x):\n    return x", "def helper(x):\n    return -x"
            )
        },
    )
    after = fingerprints(make_pkg(tmp_path / "d", helper))
    assert after["swarmcore.experiments:run_cell"] != before["swarmcore.experiments:run_cell"]
    assert (
        after["swarmcore.experiments:assemble_table"]
        == before["swarmcore.experiments:assemble_table"]
    )
    # a module imported whole counts whole
    plots = dict(PKG, **{"plots.py": PKG["plots.py"].replace("return x", "return 2 * x")})
    after = fingerprints(make_pkg(tmp_path / "e", plots))
    assert after["swarmcore.experiments:figure"] != before["swarmcore.experiments:figure"]
    assert after["swarmcore.experiments:run_cell"] == before["swarmcore.experiments:run_cell"]


def test_fingerprint_lists_third_party_versions_and_extra_files(tmp_path):
    root = make_pkg(tmp_path, PKG)
    fp = codeprint.CodeFingerprinter(root)
    doc = fp.describe(["swarmcore.experiments:run_cell"])
    assert "numpy" in doc["packages"] and doc["python"].count(".") == 1
    script = tmp_path / "adapter.py"
    script.write_text("x = 1\n")
    a = fp.fingerprint(["swarmcore.experiments:run_cell"], [script])
    script.write_text('"""doc"""\nx = 1  # comment\n')
    assert fp.fingerprint(["swarmcore.experiments:run_cell"], [script]) == a
    script.write_text("x = 2\n")
    assert fp.fingerprint(["swarmcore.experiments:run_cell"], [script]) != a


REGISTRY_PKG = {
    "__init__.py": "",
    "strategies/__init__.py": """
        class Strategy:
            pass

        from .fast import Fast
        from .slow import Slow

        REGISTRY = {"fast": Fast, "slow": Slow}

        def make(name):
            return REGISTRY[name]()
    """,
    "strategies/fast.py": """
        from . import Strategy

        class Fast(Strategy):
            step = 2
    """,
    "strategies/slow.py": """
        from . import Strategy

        class Slow(Strategy):
            step = 1
    """,
    "experiments.py": """
        from .strategies import make

        def run_cell(name):
            return make(name).step
    """,
}
REGISTRY_PKG = {name: textwrap.dedent(text) for name, text in REGISTRY_PKG.items()}


def registry_fingerprints(root: Path) -> dict[str, str]:
    fp = codeprint.CodeFingerprinter(root)
    shallow = ["swarmcore.strategies:REGISTRY"]
    return {
        "whole": fp.fingerprint(["swarmcore.experiments:run_cell"]),
        "fast": fp.fingerprint(
            ["swarmcore.experiments:run_cell", "swarmcore.strategies.fast:Fast"], shallow=shallow
        ),
        "slow": fp.fingerprint(
            ["swarmcore.experiments:run_cell", "swarmcore.strategies.slow:Slow"], shallow=shallow
        ),
    }


def test_a_shallow_registry_keys_each_strategy_by_its_own_code(tmp_path):
    before = registry_fingerprints(make_pkg(tmp_path / "a", REGISTRY_PKG))
    assert len(set(before.values())) == 3
    # an edit to one strategy rekeys the stages that run it, and the whole registry's
    slow = dict(REGISTRY_PKG, **{"strategies/slow.py": REGISTRY_PKG["strategies/slow.py"].replace(
        "step = 1", "step = 3")})  # fmt: skip
    after = registry_fingerprints(make_pkg(tmp_path / "b", slow))
    assert after["slow"] != before["slow"] and after["whole"] != before["whole"]
    assert after["fast"] == before["fast"]
    # the base class every strategy uses counts for each
    base = dict(REGISTRY_PKG, **{"strategies/__init__.py": REGISTRY_PKG[
        "strategies/__init__.py"].replace("    pass", "    step = 0")})  # fmt: skip
    after = registry_fingerprints(make_pkg(tmp_path / "c", base))
    assert all(after[k] != before[k] for k in before)
    # the registry's own statement is hashed: pointing a name at another class rekeys
    swap = dict(REGISTRY_PKG, **{"strategies/__init__.py": REGISTRY_PKG[
        "strategies/__init__.py"].replace('"fast": Fast', '"fast": Slow')})  # fmt: skip
    after = registry_fingerprints(make_pkg(tmp_path / "d", swap))
    assert after["fast"] != before["fast"]
    with pytest.raises(ValueError, match="not 'module:name'"):
        codeprint.CodeFingerprinter(tmp_path / "a").describe(["swarmcore.experiments:run_cell"],
                                                         ["swarmcore.strategies"])  # fmt: skip


def test_real_stages_fingerprint_the_code_they_run():
    fp = codeprint.CodeFingerprinter(REPO / "src")
    cell = fp.describe(["swarmcore.cells:run_cell"])["modules"]
    assert any(m.startswith("swarmcore.engine") for m in cell)
    assert any(m.startswith("swarmcore.strategies.pfsms") for m in cell)
    table = fp.describe(["swarmcore.tables:assemble_table"])["modules"]
    assert not any(m.startswith(("swarmcore.engine", "swarmcore.plots")) for m in table)
    plot = fp.describe(["swarmcore.plots:sweep_figure"])["modules"]
    assert not any(m.startswith("swarmcore.engine") for m in plot)
