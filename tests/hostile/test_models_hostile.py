"""Fitted models under attack: damaged or mixed sets, hostile model files, fits that fail.

One small corpus (domains/quiz/make_corpus.py, 8 dialogues) is fitted once into a temporary
folder, with max_indegree 2 as in tests/models/test_fit.py, and copied for each case.
"""

from __future__ import annotations

import importlib.util
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.errors import FlexHRLError, SpecError
from flexhrl_cli.experiment.runs import ensure_models
from flexhrl_cli.experiment.train import TrainConfig, train
from flexhrl_cli.models import fit as fit_module
from flexhrl_cli.models.corpus import write_corpus
from flexhrl_cli.models.fit import fit_models, models_status
from flexhrl_cli.domain import load_domain

from . import make

QUIZ = make.ROOT / "domains" / "quiz.yaml"
MAKE_CORPUS = make.ROOT / "domains" / "quiz" / "make_corpus.py"


def load_quiz(directory: Path):
    return load_domain(QUIZ, overrides=[f"models.corpus={directory / 'corpus.jsonl'}",
                                        f"models.output={directory / 'models'}",
                                        "models.structure.max_indegree=2"])


@pytest.fixture(scope="module")
def fitted(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("hostile-fit")
    spec = importlib.util.spec_from_file_location("quiz_make_corpus", MAKE_CORPUS)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    header, turns = module.generate(8, 3, 0.2, 0.3)
    write_corpus(directory / "corpus.jsonl", header, turns, domain=load_quiz(directory))
    fit_models(load_quiz(directory))
    return directory


@pytest.fixture
def copy(fitted, tmp_path) -> Path:
    shutil.copy(fitted / "corpus.jsonl", tmp_path / "corpus.jsonl")
    shutil.copytree(fitted / "models", tmp_path / "models")
    return tmp_path


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def one_line(error: FlexHRLError, place: str) -> str:
    line = error.line()
    assert "\n" not in line and place in line, line
    return line


def test_fitted_set_is_up_to_date_and_hashed(copy):
    manifest = json.loads((copy / "models" / "manifest.json").read_text())
    assert set(manifest["files"]) == {"user.json", "transitions.bif", "subtasks.bif",
                                      "compiled.npz", "fallback.json", "rules.json"}
    assert models_status(load_quiz(copy)) is None
    assert not [p for p in copy.iterdir() if p.name.startswith(".")]  # no staging left


@pytest.mark.parametrize("damage", ["change", "remove", "swap-in-older"])
def test_a_mixed_or_damaged_set_is_refitted(copy, damage):
    domain = load_quiz(copy)
    target = copy / "models" / "user.json"
    if damage == "change":
        target.write_text(target.read_text().replace("0", "1", 1))
    elif damage == "remove":
        target.unlink()
    else:  # another fit's user.json next to this manifest: what a half-replaced set looks like
        data = json.loads(target.read_text())
        target.write_text(json.dumps(data, indent=1))
    reason = models_status(domain)
    assert reason is not None and "user.json" in reason
    assert ensure_models(domain) == reason  # train and simulate refit before using them
    assert models_status(domain) is None


def test_a_failing_fit_leaves_the_earlier_models_exactly(copy, monkeypatch):
    domain = load_quiz(copy)
    before = snapshot(copy / "models")
    corpus = copy / "corpus.jsonl"  # a different corpus: the new user.json differs from the old
    corpus.write_text("".join(corpus.read_text().splitlines(keepends=True)[:-12]))
    calls = []

    def fail_second(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError("disk full, say")
        return real(*args, **kwargs)

    from flexhrl_cli.models import bayesnet
    real = bayesnet.fit_network  # fit_models imports it when it runs
    monkeypatch.setattr(bayesnet, "fit_network", fail_second)
    with pytest.raises(RuntimeError):
        fit_models(domain)
    assert snapshot(copy / "models") == before  # user.json was fitted, and is not in place
    monkeypatch.undo()
    fit_models(domain)  # the next fit removes what the failed one left aside
    assert not [p for p in copy.iterdir() if p.name.startswith(".")]


def _cut(arrays: dict) -> str:
    for key in list(arrays):  # every table cut to one row: the change tables and the networks'
        arrays[key] = arrays[key][:1]
    return "compiled.npz"


def _cut_changes(arrays: dict) -> str:
    arrays["change/targets"] = arrays["change/targets"][:1]  # T's joint changes lose targets
    return "compiled.npz"


def _nan(arrays: dict) -> str:
    first = next(k for k, a in arrays.items() if a.dtype.kind == "f" and a.ndim == 2)
    arrays[first] = arrays[first].copy()
    arrays[first][0, 0] = np.nan
    return first


@pytest.mark.parametrize("damage", [None, _cut, _cut_changes, _nan],
                         ids=["truncated", "one-row", "changes-cut", "nan"])
def test_a_damaged_compiled_table_is_one_line(copy, damage):
    """Damage that the manifest's hashes cannot see (they are made to agree) still is caught."""
    domain = load_quiz(copy)
    path = copy / "models" / "compiled.npz"
    if damage is None:
        path.write_bytes(path.read_bytes()[:-100])
        place = "compiled.npz"
    else:
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        place = damage(arrays)
        np.savez_compressed(path, **arrays)
    _refresh_hashes(copy)
    with pytest.raises(SpecError) as info:
        train(domain, TrainConfig(control="flexible", world="learnt", episodes=1, seed=0))
    one_line(info.value, place)


def test_a_deep_user_model_is_one_line(copy):
    domain = load_quiz(copy)
    (copy / "models" / "user.json").write_text(make.deep_json(100_000))
    _refresh_hashes(copy)
    with pytest.raises(SpecError) as info:
        train(domain, TrainConfig(control="flexible", world="learnt", episodes=1, seed=0))
    one_line(info.value, "user.json")


def test_a_deep_manifest_means_refit(copy):
    (copy / "models" / "manifest.json").write_text(make.deep_json(100_000))
    assert "unreadable" in models_status(load_quiz(copy))


@pytest.mark.parametrize("keep, place", [(1, "too few turns"), (2, "too few turns")])
def test_a_corpus_too_small_to_fit_is_one_line(copy, keep, place):
    path = copy / "corpus.jsonl"
    path.write_text("".join(path.read_text().splitlines(keepends=True)[:keep]))
    with pytest.raises(SpecError) as info:
        fit_models(load_quiz(copy))
    one_line(info.value, "corpus.jsonl")
    assert place in info.value.line()


def test_an_unknown_recognised_act_is_one_line(copy):
    path = copy / "corpus.jsonl"
    lines = path.read_text().splitlines()
    turn = json.loads(lines[3])
    turn["recognised_act"] = "Bogus(Act)"
    lines[3] = json.dumps(turn)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpecError) as info:
        fit_models(load_quiz(copy))
    one_line(info.value, "corpus.jsonl:4 recognised_act")


def _refresh_hashes(folder: Path) -> None:
    """Make the manifest agree with a hand-damaged file, so the damage reaches the reader."""
    path = folder / "models" / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["files"] = {name: fit_module.file_hash(folder / "models" / name)
                         for name in manifest["files"]}
    path.write_text(json.dumps(manifest))


DEAD_PID = 2**31 - 5  # beyond any pid_max: a process that is gone


def _left_overs(copy: Path) -> tuple[Path, Path]:
    dead = copy / f".models.staging-{DEAD_PID}"
    live = copy / ".models.staging-1"  # pid 1 is alive: a run still building its set
    for folder in (dead, live):
        folder.mkdir()
        (folder / "user.json").write_text("{}")
    return dead, live


def test_a_killed_fits_staging_folder_goes_on_the_next_train(copy):
    """Models up to date: nothing is fitted, but what a killed fit left is removed."""
    dead, live = _left_overs(copy)
    before = snapshot(copy / "models")
    assert ensure_models(load_quiz(copy)) is None  # no refit
    assert not dead.exists() and live.exists()
    assert snapshot(copy / "models") == before


def test_a_killed_fits_staging_folder_goes_even_when_the_next_fit_fails(copy):
    dead, live = _left_overs(copy)
    (copy / "corpus.jsonl").write_text("not json\n")
    with pytest.raises(SpecError):
        fit_models(load_quiz(copy))
    assert not dead.exists() and live.exists()
