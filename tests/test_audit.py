"""swarmcore.audit: a results tree checked against its provenance records, and traced."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from swarmcore import audit
from swarmcore.cli import main
from swarmcore.store import sha256_file


def _artefact(base: Path, rule: str, key: str, files: dict[str, str], inputs: list[str]) -> Path:
    """A stored artefact: its files and a provenance record listing their checksums."""
    folder = base / "results/store" / rule / key
    folder.mkdir(parents=True)
    outputs = {}
    for name, text in files.items():
        (folder / name).write_text(text)
        outputs[f"results/store/{rule}/{key}/{name}"] = sha256_file(folder / name)
    record = {
        "rule": rule, "key": key * 4, "params": {"p": rule}, "seeds": {"seed": 1},
        "code": {"stage_fingerprint": "a" * 64, "swarmcore_fingerprint": "b" * 64},
        "packages": {"numpy": "2"}, "git": {"commit": "c" * 40, "dirty": False},
        "host": {"cpu": "Test CPU"},
        "inputs": {p: sha256_file(base / p) for p in inputs}, "outputs": outputs,
    }  # fmt: skip
    (folder / "provenance.json").write_text(json.dumps(record))
    return folder


def _publish(base: Path, folder: Path, name: str, published: str) -> Path:
    out = base / "results/tables" / published
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes((folder / name).read_bytes())
    audit.record_of_published(out).write_bytes((folder / "provenance.json").read_bytes())
    return out


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """source -> cell (two) -> table -> published table4.csv; another cell unrelated."""
    (tmp_path / "config").mkdir()
    (tmp_path / "config/paper.csv").write_text("paper\n")
    a = _artefact(tmp_path, "cell", "a" * 16, {"episodes.csv": "1\n2\n"}, [])
    _artefact(tmp_path, "cell", "b" * 16, {"episodes.csv": "3\n"}, [])
    _artefact(tmp_path, "cell", "c" * 16, {"episodes.csv": "4\n"}, [])
    ins = ["config/paper.csv", f"results/store/cell/{'a' * 16}/episodes.csv",
           f"results/store/cell/{'b' * 16}/episodes.csv"]  # fmt: skip
    t = _artefact(tmp_path, "sweep_table", "d" * 16, {"table.csv": "mI\n1.5\n"}, ins)
    _publish(tmp_path, t, "table.csv", "table4.csv")
    assert a.is_dir()
    return tmp_path


def test_an_untouched_tree_matches_its_records(tree):
    rep = audit.verify(tree / "results")
    assert rep.ok and rep.artefacts == 4 and rep.published == 1


def test_a_truncated_stored_file_and_a_hand_edited_copy_are_found(tree):
    (tree / f"results/store/cell/{'a' * 16}/episodes.csv").write_text("1\n")
    (tree / "results/tables/table4.csv").write_text("mI\n9.9\n")
    rep = audit.verify(tree / "results")
    found = {f.path: f.problem for f in rep.findings}
    assert set(found) == {
        f"results/store/cell/{'a' * 16}/episodes.csv",
        "results/tables/table4.csv",
    }
    assert "recorded" in found[f"results/store/cell/{'a' * 16}/episodes.csv"]
    assert "differs from the stored file" in found["results/tables/table4.csv"]


def test_a_deleted_stored_file_is_missing(tree):
    (tree / f"results/store/cell/{'b' * 16}/episodes.csv").unlink()
    rep = audit.verify(tree / "results")
    assert [f.problem for f in rep.findings] == ["missing"]


def test_repair_removes_what_differs_and_everything_made_from_it(tree):
    (tree / f"results/store/cell/{'a' * 16}/episodes.csv").write_text("1\n")
    rep = audit.verify(tree / "results", repair=True)
    assert not (tree / f"results/store/cell/{'a' * 16}").exists()
    assert not (tree / f"results/store/sweep_table/{'d' * 16}").exists()  # read it
    assert not (tree / "results/tables/table4.csv").exists()
    assert not (tree / "results/tables/table4.provenance.json").exists()
    assert (tree / f"results/store/cell/{'b' * 16}").is_dir()  # an input, but not bad
    assert (tree / f"results/store/cell/{'c' * 16}").is_dir()  # unrelated
    assert len(rep.removed) == 4
    assert audit.verify(tree / "results").ok


def test_repair_of_a_hand_edited_copy_removes_the_copy_only(tree):
    (tree / "results/tables/table4.csv").write_text("mI\n9.9\n")
    audit.verify(tree / "results", repair=True)
    assert not (tree / "results/tables/table4.csv").exists()
    assert (tree / f"results/store/sweep_table/{'d' * 16}/table.csv").is_file()


def test_trace_follows_a_published_file_to_its_sources_and_checks_each_link(tree):
    t = audit.trace(tree / "results/tables/table4.csv", tree / "results")
    assert t["ok"] and t["made_by"]["rule"] == "sweep_table"
    files = {e["file"]: e for e in t["made_by"]["inputs"]}
    assert files["config/paper.csv"]["source"] and files["config/paper.csv"]["ok"]
    cell = files[f"results/store/cell/{'a' * 16}/episodes.csv"]
    assert cell["ok"] and cell["made_by"]["rule"] == "cell"
    assert cell["made_by"]["seeds"] == {"seed": 1}
    assert audit.trace_broken(t) == []
    text = audit.format_trace(t)
    assert "sweep_table" in text and "source config/paper.csv" in text and "Test CPU" in text
    (tree / "config/paper.csv").write_text("changed\n")
    assert audit.trace_broken(
        audit.trace(tree / "results/tables/table4.csv", tree / "results")
    ) == ["config/paper.csv"]


def test_the_cli_verifies_and_traces(tree, capsys, monkeypatch):
    monkeypatch.chdir(tree)
    assert main(["store", "verify"]) == 0
    assert "all match their records" in capsys.readouterr().out
    assert main(["store", "trace", "results/tables/table4.csv", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["made_by"]["rule"] == "sweep_table"
    (tree / "results/tables/table4.csv").write_text("x\n")
    assert main(["store", "verify"]) == 1
    assert "differs: results/tables/table4.csv" in capsys.readouterr().out
    assert main(["store", "trace", "results/tables/nosuch.csv"]) == 2
    assert main(["store", "verify", "--results", "nowhere"]) == 2


def test_a_job_refuses_an_input_that_is_not_what_its_record_lists(tree):
    cell = f"results/store/cell/{'a' * 16}/episodes.csv"
    paths = [cell, "config/paper.csv", f"results/store/cell/{'a' * 16}/provenance.json"]
    audit.check_inputs(paths, tree)  # untouched: fine; sources and records are not checked
    (tree / cell).write_text("1\n")
    with pytest.raises(audit.InputChangedError, match=r"cell/a{16}/episodes.csv is not the file"):
        audit.check_inputs(paths, tree)
    (tree / f"results/store/cell/{'a' * 16}/provenance.json").unlink()
    with pytest.raises(audit.InputChangedError, match="store verify --repair"):
        audit.check_inputs(paths, tree)


def test_publish_copies_only_files_that_match_their_record(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    folder = Path("results/store/slopes/0123456789abcdef")
    folder.mkdir(parents=True)
    table = folder / "slopes.csv"
    table.write_text("strategy,slope\npfsms,1.5\n")
    record = {"outputs": {table.as_posix(): sha256_file(table)}, "inputs": {}}
    (folder / "provenance.json").write_text(json.dumps(record))
    stored = {"table": table.as_posix(), "provenance": (folder / "provenance.json").as_posix()}
    published = {"table": "results/tables/t.csv", "provenance": "results/tables/t.provenance.json"}
    audit.publish(stored, published, "results/logs/publish.log")
    assert Path("results/tables/t.csv").read_bytes() == table.read_bytes()
    assert "results/tables/t.csv <- " in Path("results/logs/publish.log").read_text()
    table.write_text("strategy,slope\npfsms,9.9\n")  # changed after its job
    with pytest.raises(audit.InputChangedError, match="slopes.csv is not the file its record"):
        audit.publish(stored, {k: v.replace("t.", "u.") for k, v in published.items()})
    assert not Path("results/tables/u.csv").exists()
    assert not Path("results/tables/u.provenance.json").exists()
