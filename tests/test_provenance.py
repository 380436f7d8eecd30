"""The provenance record every artefact is written with."""

from __future__ import annotations

import json
from pathlib import Path

from swarmcore import provenance, store


def test_provenance_record_has_every_field_and_tolerates_no_git(tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_text("x\n1\n")
    out = tmp_path / "out.csv"
    out.write_text("y\n2\n")
    path = provenance.write_provenance(
        tmp_path / "provenance.json",
        rule="cell",
        key="k" * 64,
        params={"b": 1, "a": 2},
        seeds={"seed": 0},
        code="c",
        inputs=[inp],
        outputs=[out],
        started=provenance.now(),
        wall_seconds=1.23456,
        threads=2,
        cwd=tmp_path,
    )
    rec = json.loads(path.read_text())
    for field in (
        "rule",
        "key",
        "params",
        "seeds",
        "code",
        "git",
        "packages",
        "inputs",
        "outputs",
        "wall_seconds",
        "host",
        "started_utc",
        "python",
        "threads",
    ):
        assert field in rec, field
    assert rec["git"] == {"commit": None, "dirty": None}
    assert rec["inputs"] == {str(inp): store.sha256_file(inp)}
    assert rec["code"]["swarmcore_fingerprint"] and rec["code"]["stage_fingerprint"] == "c"
    assert rec["packages"]["numpy"] and rec["wall_seconds"] == 1.235


def _record(tmp_path: Path) -> dict:
    return provenance.provenance_record(
        rule="train", key="k", params={}, seeds={}, code="c", inputs=[], outputs=[],
        started=provenance.now(), wall_seconds=0.0, cwd=tmp_path,
    )  # fmt: skip


def test_provenance_names_the_cpu_and_torchs_kernel_branch_only_where_torch_ran(
    tmp_path, monkeypatch
):
    # torch's float32 bits depend on the instruction-set branch its kernels take, so a record
    # of a job that used torch says which; a job that did not import torch does not pay for it.
    import sys

    import torch

    monkeypatch.setenv("MKL_CBWR", "COMPATIBLE")
    host = _record(tmp_path)["host"]
    assert host["cpu"] == provenance.cpu_model()
    assert host["torch_cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert host["MKL_CBWR"] == "COMPATIBLE" and "ATEN_CPU_CAPABILITY" in host
    monkeypatch.delitem(sys.modules, "torch")
    assert "torch_cpu_capability" not in _record(tmp_path)["host"]


def test_cpu_model_reads_cpuinfo_and_falls_back_to_the_platform(tmp_path, monkeypatch):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nvendor_id\t: X\nmodel name\t: Some CPU @ 2.0GHz\n")
    assert provenance.cpu_model(info) == "Some CPU @ 2.0GHz"
    monkeypatch.setattr(provenance.platform, "processor", lambda: "x86_64")
    assert provenance.cpu_model(tmp_path / "missing") == "x86_64"


def test_a_job_says_when_it_resumes_and_from_where(tmp_path):
    from swarmcore.provenance import resume_note

    folder = tmp_path / "results/store/evolve/0123456789abcdef"
    folder.mkdir(parents=True)
    outputs = [folder / "weights.pt", folder / "history.csv"]
    assert resume_note(outputs) is None  # a fresh start says nothing
    (folder / "checkpoint.json").write_text(json.dumps({"generation": 7, "history": []}))
    note = resume_note(outputs)
    assert note.startswith(f"resuming from {folder / 'checkpoint.json'}")
    assert "at generation 7" in note and "bytes, written 20" in note
    (folder / "checkpoint.json").unlink()
    (folder / "checkpoint.pt").write_bytes(b"x" * 10)
    assert "checkpoint.pt (10 bytes" in resume_note(outputs)
    (folder / "checkpoint.pt").unlink()
    # a DAgger run killed in its first retraining, then after its first round
    (folder / "checkpoint.training1.pt").write_bytes(b"x" * 12)
    assert "checkpoint.training1.pt (12 bytes" in resume_note(outputs)
    (folder / "checkpoint.json").write_text(json.dumps({"rounds_done": 1, "rows": []}))
    assert "1 DAgger rounds done" in resume_note(outputs)
