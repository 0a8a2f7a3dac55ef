"""The corpus interval (experiment/bootstrap.py and the grid's budget.bootstrap): the
resampling and the interval by hand, refitted worlds from one generator, and a tiny grid whose
rows count coverage as its cells say; without the option a grid's files are as before."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import SpecError
from flexhrl_cli.experiment import grid as g
from flexhrl_cli.experiment.bootstrap import Z, corpus_interval, refitted_worlds, resample
from flexhrl_cli.experiment.grid_spec import cells, read_grid, seeds
from flexhrl_cli.models.corpus import load_corpus

from .test_grid import TINY, outputs, write

ROOT = Path(__file__).resolve().parents[2]
BOOT = TINY.replace("budget: {runs: 2, episodes: 8, dialogues: 4}",
                    "budget: {runs: 2, episodes: 8, dialogues: 4, bootstrap: 2, "
                    "bootstrap_dialogues: 3}")


def test_resample_draws_whole_dialogues_with_replacement_and_renames_them() -> None:
    corpus = load_corpus(ROOT / "domains" / "quiz" / "corpus.jsonl")
    ids = corpus.dialogue_ids[:4]
    turns = [t for t in corpus.turns if t.dialogue in ids]
    out = resample(turns, np.random.default_rng(7))
    picks = np.random.default_rng(7).integers(0, 4, size=4)  # by hand: the same draw
    expected = []
    for j, k in enumerate(picks, start=1):
        expected += [replace(t, dialogue=f"{ids[k]}~{j}") for t in turns if t.dialogue == ids[k]]
    assert out == expected
    assert len(dict.fromkeys(t.dialogue for t in out)) == 4  # unique ids, four dialogues
    assert len(set(picks)) < 4  # this seed draws a dialogue twice: with replacement


def test_the_corpus_interval_by_hand() -> None:
    ci = corpus_interval(10.0, [8.0, 12.0, 13.0])
    sd = float(np.sqrt(((8 - 11) ** 2 + (12 - 11) ** 2 + (13 - 11) ** 2) / 2))
    assert ci.sd == pytest.approx(sd)
    assert (ci.low, ci.high) == pytest.approx((10 - 1.959964 * sd, 10 + 1.959964 * sd))
    assert ci.covers(10 + Z * sd - 1e-9) and not ci.covers(10 + Z * sd + 1e-6)
    assert ci.covers(ci.low) and not ci.covers(ci.low - 1e-6)
    with pytest.raises(ValueError):
        corpus_interval(1.0, [2.0])


def test_without_the_option_a_grid_is_as_before(tmp_path: Path) -> None:
    spec = read_grid(write(tmp_path))
    assert spec.as_dict()["budget"] == {"runs": 2, "episodes": 8, "dialogues": 4}
    assert all("bootstrap" not in seeds(spec, c) for c in cells(spec))
    boot = read_grid(write(tmp_path, BOOT, "boot.yaml"))
    assert boot.as_dict()["budget"] == {"runs": 2, "episodes": 8, "dialogues": 4,
                                        "bootstrap": 2, "bootstrap_dialogues": 3}
    for a, b in zip(cells(spec), cells(boot)):  # the other seeds are unchanged by it
        s, t = seeds(spec, a), seeds(boot, b)
        assert {k: t[k] for k in s} == s and isinstance(t["bootstrap"], int)


@pytest.mark.parametrize("value, found", [("bootstrap: 1", 1), ("bootstrap: -2", -2),
                                          ("bootstrap: 1001", 1001),
                                          ("bootstrap_dialogues: 0", 0)])
def test_bad_bootstrap_values_name_the_key(tmp_path: Path, value: str, found: int) -> None:
    text = TINY.replace("dialogues: 4}", f"dialogues: 4, {value}}}")
    with pytest.raises(SpecError) as err:
        read_grid(write(tmp_path, text))
    assert f":12 budget.{value.split(':')[0]}" in str(err.value.where)
    assert err.value.found == found


def test_refitted_worlds_come_from_the_one_generator(tmp_path: Path,
                                                     quiz_on_first_dialogues) -> None:
    domain = quiz_on_first_dialogues(5, QUICK)

    def run(seed: int, replicates: int = 2) -> list:
        out = []
        for refit, fitted, evaluation in refitted_worlds(domain, replicates,
                                                         np.random.default_rng(seed)):
            ids = load_corpus(refit.models.corpus).dialogue_ids
            user = (Path(refit.models.output) / "user.json").read_text(encoding="utf-8")
            out.append((ids, json.loads(user)["format"], evaluation, fitted is not None))
            assert all("~" in i for i in ids) and len(ids) == 5
        return out

    first = run(3)
    assert first == run(3)  # the same seed: the same corpora, fits and evaluation seeds
    assert first[0][0] != run(4, 1)[0][0]  # another seed, another draw
    assert first[0][0] != first[1][0]  # each replicate its own draw
    assert not (tmp_path / "models").exists()  # the refits live in a folder of their own


@pytest.fixture(scope="module")
def booted(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("booted")
    g.run_grid(read_grid(write(folder, BOOT, "boot.yaml")), folder / "out", jobs=1)
    return folder / "out"


def test_the_tiny_grid_counts_coverage_as_its_cells_say(booted: Path) -> None:
    table = json.loads((booted / "table.json").read_text())
    for row in table["rows"]:
        name = next(p for p in (booted / "cells").glob("*.json")
                    if json.loads(p.read_text())["cell"]["strict_every"] == row["strict_every"])
        data = json.loads(name.read_text())
        assert data["budget"]["bootstrap"] == 2 and "bootstrap" in data["seeds"]
        for control in ("strict", "flexible"):
            mine = [p for p in data["policies"] if p["control"] == control]
            inside = 0
            for p in mine:
                b = p["fitted"]["bootstrap"]
                assert len(b["replicates"]) == 2
                sd = float(np.std(b["replicates"], ddof=1))
                assert b["sd"] == pytest.approx(sd, abs=1e-5)
                assert b["low"] == pytest.approx(p["fitted"]["reward"] - Z * sd, abs=1e-5)
                assert b["high"] == pytest.approx(p["fitted"]["reward"] + Z * sd, abs=1e-5)
                inside += b["low"] <= p["source"]["reward"] <= b["high"]
            assert row["corpus_interval"][control]["covered"] == inside
            assert row["corpus_interval"][control]["policies"] == len(mine) == 2
    header = (booted / "table.csv").read_text().splitlines()[0].split(",")
    assert header[-4:] == ["covered_strict", "covered_flexible", "half_width_strict",
                           "half_width_flexible"]


def test_a_bootstrapped_grid_is_the_same_on_two_workers(booted: Path, tmp_path: Path) -> None:
    g.run_grid(read_grid(write(tmp_path, BOOT, "boot.yaml")), tmp_path / "out", jobs=2)
    assert outputs(tmp_path / "out") == outputs(booted)


def test_evaluate_bootstrap_adds_the_interval_and_changes_nothing_else(tmp_path: Path) -> None:
    import jsonschema
    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app
    from flexhrl_cli.experiment import evaluate as ev
    from flexhrl_cli.experiment.runs import train_and_save

    from .test_copied_domain import copy_taxi

    taxi = copy_taxi(tmp_path, name="taxi")
    train_and_save(load_domain(taxi), "flexible", tmp_path / "run", episodes=30, seed=1,
                   evaluate=0, world="learnt")

    def evaluate(*extra) -> dict:
        result = CliRunner().invoke(app, ["evaluate", str(taxi), "--policy",
                                          str(tmp_path / "run" / "policy.npz"), "--json",
                                          "--dialogues", "20", *extra])
        assert result.exit_code == 0, result.output
        return json.loads(result.stdout)

    plain = evaluate()
    boot = evaluate("--bootstrap", "2", "--bootstrap-dialogues", "5")
    corpus = boot.pop("corpus_interval")
    assert boot == plain  # the refits draw after the evaluation's own dialogues
    assert corpus["refits"] == 2 and corpus["dialogues"] == 5 and len(corpus["replicates"]) == 2
    sd = float(np.std(corpus["replicates"], ddof=1))
    assert corpus["sd"] == pytest.approx(sd, abs=1e-5)
    assert corpus["low"] == pytest.approx(plain["reward"]["mean"] - Z * sd, abs=1e-5)
    again = evaluate("--bootstrap", "2", "--bootstrap-dialogues", "5")
    assert again["corpus_interval"] == corpus  # one seed, the same refitted worlds
    jsonschema.validate({**boot, "corpus_interval": corpus},
                        json.loads(ev.SCHEMA.read_text(encoding="utf-8")),
                        cls=jsonschema.Draft202012Validator)


QUICK = ["models.user=bigram", "models.fallback=declared", "models.subtask_fallback=declared",
         "models.initiative=user"]  # the quiz fitted to five dialogues with these: quick fits


def test_policy_interval_runs_the_policy_in_each_refitted_world(tmp_path: Path,
                                                                quiz_on_first_dialogues) -> None:
    from flexhrl_cli.experiment.bootstrap import policy_interval
    from flexhrl_cli.experiment.policy import load_policy
    from flexhrl_cli.experiment.runs import train_and_save
    from flexhrl_cli.experiment.train import make_learner

    domain = quiz_on_first_dialogues(5, QUICK)
    train_and_save(domain, "flexible", tmp_path / "run", episodes=20, seed=1, evaluate=0,
                   world="learnt")
    policy = tmp_path / "run" / "policy.npz"
    ci = policy_interval(domain, policy, "flexible", 0.0, 2, 8, np.random.default_rng(9))
    by_hand, original = [], []  # the same draws: each refitted world's own models and seed
    for refit, fitted, seed in refitted_worlds(domain, 2, np.random.default_rng(9)):
        for world, models, out in ((refit, fitted, by_hand), (domain, None, original)):
            learner, _ = make_learner(world, "flexible", np.random.default_rng(seed),
                                      world="learnt", fitted=models)
            load_policy(policy, learner, world)
            out.append(float(np.mean([learner.run_episode(0.0, learn=False).reward
                                      for _ in range(8)])))
    assert list(ci.replicates) == by_hand
    assert by_hand != original  # the refitted worlds are not the corpus's own
