"""The artefact store: canonical JSON, artefact keys, and the lookup of artefacts."""

from __future__ import annotations

import shutil

import pytest

from swarmcore import store


def test_canonical_json_ignores_key_order_and_rejects_nan():
    assert store.canonical_json({"b": 1, "a": [1, 2]}) == store.canonical_json(
        {"a": [1, 2], "b": 1}
    )
    with pytest.raises(ValueError):
        store.canonical_json({"x": float("nan")})


def test_key_changes_with_every_ingredient_and_only_with_them():
    base = dict(rule="r", params={"a": 1}, inputs={"x": "k1"}, code="c")
    k = store.artefact_key(**base)
    assert k == store.artefact_key(**base)
    assert len(k) == 64
    for change in ({"rule": "s"}, {"params": {"a": 2}}, {"inputs": {"x": "k2"}}, {"code": "d"}):
        assert store.artefact_key(**{**base, **change}) != k


def test_keys_chain_down_the_dag_and_sources_count_by_content(tmp_path):
    src = tmp_path / "paper.csv"
    src.write_text("a,b\n1,2\n")
    up = store.Artefact("cell", {"n": 1}, {}, "code", {"episodes": "episodes.csv"})
    down = store.Artefact(
        "table", {}, {"cells": [up], "paper": store.Source.of(src)}, "code", {"table": "t.csv"}
    )
    up2 = store.Artefact("cell", {"n": 2}, {}, "code", {"episodes": "episodes.csv"})
    down2 = store.Artefact(
        "table", {}, {"cells": [up2], "paper": store.Source.of(src)}, "code", {"table": "t.csv"}
    )
    assert up.key != up2.key and down.key != down2.key
    # the same content under another name gives the same key; other content another key
    other = tmp_path / "copy.csv"
    shutil.copy(src, other)
    same = store.Artefact(
        "table", {}, {"cells": [up], "paper": store.Source.of(other)}, "code", {"table": "t.csv"}
    )
    assert same.key == down.key
    other.write_text("a,b\n1,3\n")
    changed = store.Artefact(
        "table", {}, {"cells": [up], "paper": store.Source.of(other)}, "code", {"table": "t.csv"}
    )
    assert changed.key != down.key
    assert down.path() == f"results/store/table/{down.key}/t.csv"
    assert down.input_paths() == {"cells": [up.path()], "paper": str(src)}
    assert down.output_paths()["provenance"].endswith(f"{down.key}/provenance.json")


def test_store_lookup_names_the_missing_artefact():
    st = store.Store()
    a = st.add(store.Artefact("cell", {"n": 1}, {}, "code", {"episodes": "e.csv"}))
    assert st.get("cell", a.key) is a
    with pytest.raises(store.UnknownArtefactError, match="no cell artefact with key"):
        st.get("cell", "0" * 16)
