"""docs/models-format.md, checked: a small corpus is fitted and every file read back as the page
says, with other tools' readers (json, pgmpy, numpy) and no flexhrl code."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.models.corpus import write_corpus
from flexhrl_cli.models.fit import fit_models

from .test_fit import import_make_corpus, load_quiz

PAGE = Path(__file__).resolve().parents[2] / "docs" / "models-format.md"


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> tuple[Path, object]:
    directory = tmp_path_factory.mktemp("models-format")
    header, turns = import_make_corpus().generate(8, 3, 0.2, 0.3)
    domain = load_quiz(directory, **{"models.user": "context"})  # the format page's file
    write_corpus(directory / "corpus.jsonl", header, turns, domain=domain)
    fit_models(domain)
    return directory / "models", domain


def token(text: str, taken: set[str]) -> str:
    """The page's rule, written out from the page (not imported from flexhrl)."""
    base = re.sub(r"[^A-Za-z0-9_]", "_", text) or "_"
    base = "v" + base if base[0].isdigit() else base
    out, k = base, 1
    while out in taken:
        k += 1
        out = f"{base}_{k}"
    taken.add(out)
    return out


def test_the_page_names_every_file_and_the_folder_holds_them(folder) -> None:
    models, _ = folder
    page = PAGE.read_text(encoding="utf-8")
    names = sorted(p.name for p in models.iterdir())
    assert names == ["compiled.npz", "fallback.json", "manifest.json", "rules.json",
                     "subtasks.bif", "transitions.bif", "user.json"]
    # fallback.json: the quiz's fallback: fitted; rules.json: its subtask_fallback: fitted
    for name in names:
        assert f"`{name}`" in page


def test_the_manifest_is_as_documented(folder) -> None:
    models, domain = folder
    manifest = json.loads((models / "manifest.json").read_text(encoding="utf-8"))
    page = PAGE.read_text(encoding="utf-8")
    for field in manifest:
        assert f"`{field}`" in page, f"manifest field {field} is not on the page"
    assert manifest["format"] == "flexhrl-models" and manifest["domain"] == domain.name
    assert f"`{manifest['version']}`" in page
    for name, digest in manifest["files"].items():  # 16 hex digits of SHA-256 of the bytes
        assert hashlib.sha256((models / name).read_bytes()).hexdigest()[:16] == digest
    corpus = (models / manifest["corpus"]).resolve()
    assert hashlib.sha256(corpus.read_bytes()).hexdigest()[:16] == manifest["corpus_hash"]
    states, tokens = manifest["states"], manifest["tokens"]
    assert set(states) == set(tokens)
    for variable, values in states.items():  # the page's token rule, value by value
        taken: set[str] = set()
        assert [token(v, taken) for v in values] == tokens[variable], variable
    names = [v.name for v in domain.variables]
    assert states["a_sys"] == [a.name for a in domain.actions]
    assert states["m"] == states["next_m"] == [s.name for s in domain.subtasks]
    assert states["a_usr"][0] == "None"
    for variable in states:
        base = variable[5:] if variable.startswith("next_") else variable
        assert base in names or base in ("a_sys", "a_usr", "m"), variable


def test_pgmpy_reads_the_networks_with_their_targets_marked(folder) -> None:
    from pgmpy.readwrite import BIFReader

    models, _ = folder
    manifest = json.loads((models / "manifest.json").read_text(encoding="utf-8"))
    for network in ("transitions", "subtasks"):
        part = manifest["parts"][network]
        reader = BIFReader(str(models / part["bif"]), include_properties=True)
        model = reader.get_model()
        for variable in model.nodes():  # BIF states are the manifest's tokens, in order
            assert reader.variable_states[variable] == manifest["tokens"][variable]
        marked = {v: model.nodes[v] for v in model.nodes() if model.nodes[v]}
        assert sorted(marked) == sorted(part["targets"])
        assert all(p["flexhrl_role"] == "target" for p in marked.values())
        order = {v: int(p["flexhrl_order"]) for v, p in marked.items()}
        assert sorted(order, key=order.get) == part["targets"]
        for target in part["targets"]:
            assert set(model.get_parents(target)) == set(part["parents"][target])
        if network == "transitions":
            assert all(t.startswith("next_") for t in part["targets"])
        else:
            assert part["targets"] == ["next_m"]


def test_the_compiled_tables_are_as_documented(folder) -> None:
    models, _ = folder
    manifest = json.loads((models / "manifest.json").read_text(encoding="utf-8"))
    arrays = np.load(models / "compiled.npz", allow_pickle=False)
    cards = {v: len(s) for v, s in manifest["states"].items()}
    for network in ("transitions", "subtasks"):
        part = manifest["parts"][network]
        for target in part["targets"]:
            table = arrays[f"{network}/{target}"]
            parents = part["parents"][target]
            assert table.dtype == np.float64
            assert table.shape == (int(np.prod([cards[p] for p in parents])), cards[target])
            assert np.allclose(table.sum(axis=1), 1.0)
            support = arrays[f"support/{network}/{target}"]
            assert support.dtype == np.int64 and support.shape == (table.shape[0],)
            assert support.min() >= 0 and support.sum() > 0
    from pgmpy.readwrite import BIFReader  # the row order: last parent fastest, as the page says

    part = manifest["parts"]["subtasks"]
    cpd = BIFReader(str(models / part["bif"])).get_model().get_cpds("next_m")
    parents = part["parents"]["next_m"]
    values = cpd.values  # (target, *evidence in cpd.variables[1:] order)
    axes = [cpd.variables[1:].index(p) + 1 for p in parents]
    ordered = np.transpose(values, [0, *axes]).reshape(values.shape[0], -1).T
    assert np.allclose(ordered, arrays["subtasks/next_m"], atol=1e-9)
    assert {k.split("/")[0] for k in arrays.files} <= {"transitions", "subtasks", "change",
                                                        "support"}


def test_the_user_file_is_as_documented(folder) -> None:
    models, _ = folder
    user = json.loads((models / "user.json").read_text(encoding="utf-8"))
    manifest = json.loads((models / "manifest.json").read_text(encoding="utf-8"))
    assert user["format"] == "flexhrl-witten-bell-context" and user["version"] == 1
    bigram = user["bigram"]
    assert bigram["format"] == "flexhrl-witten-bell-bigram"
    assert bigram["events"][0] == "None"
    assert set(bigram["events"]) <= set(manifest["states"]["a_usr"])
    for system, row in bigram["counts"].items():
        assert system in bigram["contexts"]
        assert all(act in bigram["events"] and count > 0 for act, count in row.items())
    for system, previous in user["counts"].items():
        for before, row in previous.items():
            assert before in bigram["events"] and set(row) <= set(bigram["events"])
    assert isinstance(user["repeats"], list)
