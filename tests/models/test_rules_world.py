"""``models.subtask_fallback: fitted`` end to end on the quiz: ``flexhrl fit`` writes
rules.json, the learnt world asks G's declared rules with those probabilities (off G's support
and in declared steps), the default (``declared``) is unchanged, and bad files and values are one
error each (the compiled loop: tests/engine/test_compiled_rules.py).

The corpus is made as test_fit.py's: 20 synthetic quiz dialogues.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("pgmpy")

from flexhrl_cli.cli.main import app  # noqa: E402
from flexhrl_cli.errors import SpecError  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402
from flexhrl_cli.models.fitted import inputs_hash, models_status  # noqa: E402
from flexhrl_cli.world.learnt import FittedModels  # noqa: E402
from flexhrl_cli.world.world import build  # noqa: E402
from .test_fit import QUIZ, import_make_corpus, load_quiz  # noqa: E402

runner = CliRunner()


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("quiz-rules")
    header, turns = import_make_corpus().generate(20, 3, 0.2, 0.3)
    write_corpus(directory / "corpus.jsonl", header, turns, domain=load_quiz(directory))
    return directory


def fitted_domain(folder: Path, name: str, **models):
    domain = load_quiz(folder, **{"models.output": folder / name, "models.user": "context",
                                  **{f"models.{k}": v for k, v in models.items()}})
    return domain, fit_models(domain)


@pytest.fixture(scope="module")
def declared(folder):
    return fitted_domain(folder, "declared", subtask_fallback="declared")


@pytest.fixture(scope="module")
def fitted(folder):
    return fitted_domain(folder, "fitted", subtask_fallback="fitted")


def test_fit_writes_the_rules_and_the_manifest_lists_them(fitted, declared):
    domain, manifest = fitted
    doc = json.loads((Path(domain.models.output) / "rules.json").read_text())
    assert manifest["parts"]["rules"] == "rules.json" and "rules.json" in manifest["files"]
    assert doc["format"] == "flexhrl-rules" and doc["person_rates"] == "fitted"
    assert [r["to"] for r in doc["rules"]] == [r.target for r in domain.transitions]
    for r in doc["rules"]:
        assert r["probability"] == pytest.approx(
            (r["firings"] + 10 * r["declared"]) / (r["opportunities"] + 10), abs=1e-6)
    # the corpus's wizard follows at 0.5 and never in every third dialogue: fewer than all
    assert all(r["opportunities"] > 0 and r["probability"] < 0.9 for r in doc["rules"])
    assert models_status(domain) is None
    # the declared option writes nothing, and the two are fitted from different specs
    d_domain, d_manifest = declared
    assert "rules" not in d_manifest["parts"]
    assert not (Path(d_domain.models.output) / "rules.json").exists()
    assert read_fitted(d_domain).rules is None
    assert inputs_hash(domain) != inputs_hash(d_domain)
    models = read_fitted(domain)
    assert FittedModels(models.manifest, models.user, models.arrays, models.fallback).digest \
        != models.digest


def test_the_learnt_world_asks_the_rules_with_the_fitted_probabilities(fitted, declared):
    domain, _ = fitted
    doc = json.loads((Path(domain.models.output) / "rules.json").read_text())
    _, world, _ = build(domain, learnt=True, fitted=read_fitted(domain))
    _, plain, _ = build(domain)
    assert [[(r.target, r.probability) for r in task] for task in world._rules] == \
        [[(r.target, p) for r, p in zip(task, _fitted_of(task, domain, doc))]
         for task in plain._rules]
    d_domain, _ = declared
    _, d_world, _ = build(d_domain, learnt=True, fitted=read_fitted(d_domain))
    assert [[r.probability for r in task] for task in d_world._rules] == \
        [[r.probability for r in task] for task in plain._rules]


def _fitted_of(task, domain, doc):
    targets = {r["to"]: r["probability"] for r in doc["rules"]}  # one rule per target here
    assert len(targets) == len(doc["rules"])
    names = [s.name for s in domain.subtasks]
    return [targets[names[r.target]] for r in task]


def _pending(domain, world):
    """A knowledge base in RobotAsks with the person's request to ask pending."""
    kb = [0] * len(domain.variables)
    world.reset(kb, lambda: 0.5)
    index = {v.name: i for i, v in enumerate(domain.variables)}
    for name, value in (("Quiz", "RobotAsks"), ("wants", "userAsks")):
        kb[index[name]] = domain.variable(name).values.index(value)
    return kb


@pytest.mark.parametrize("p,moves", [(0.0, False), (0.4, False), (0.6, True), (1.0, True)])
def test_a_declared_step_follows_at_the_fitted_probability(fitted, p, moves):
    """u = 0.5: the rule to UserAsks fires when its probability is above 0.5 (0.6, 1.0) and not
    otherwise (0.0, 0.4), however the rule was declared (1.0)."""
    domain, _ = fitted
    models = read_fitted(domain)
    doc = json.loads(json.dumps(models.rules))
    for r in doc["rules"]:
        r["probability"] = p
    _, world, _ = build(domain, learnt=True, fitted=FittedModels(
        models.manifest, models.user, models.arrays, models.fallback, doc))
    names = [s.name for s in domain.subtasks]
    task = names.index("RobotAsks")
    kb = _pending(domain, world)
    world._declared_step, world._fresh = True, True
    assert (world.focus(task, kb, lambda: 0.5) == names.index("UserAsks")) is moves


def test_off_gs_support_the_fitted_rules_decide(fitted):
    """A step on the support whose G parent configuration lacks the evidence: the rules decide,
    with the fitted probabilities (0: the request is not followed; 1: it is)."""
    domain, _ = fitted
    models = read_fitted(domain)
    names = [s.name for s in domain.subtasks]
    task = names.index("RobotAsks")
    for p, expected in ((0.0, "RobotAsks"), (1.0, "UserAsks")):
        doc = json.loads(json.dumps(models.rules))
        for r in doc["rules"]:
            r["probability"] = p
        _, world, _ = build(domain, learnt=True, fitted=FittedModels(
            models.manifest, models.user, models.arrays, models.fallback, doc))

        class NoEvidence:
            def least(self, *args):
                return 0
        world._g_evidence = NoEvidence()
        kb = _pending(domain, world)
        world._declared_step, world._fresh, world._last = False, True, (0, 0)
        assert world.focus(task, kb, lambda: 0.5) == names.index(expected)


@pytest.mark.parametrize("change", ["format", "rules", "probability", "target", "missing"])
def test_a_bad_rules_file_is_refused_in_one_error(fitted, change):
    domain, _ = fitted
    models = read_fitted(domain)
    doc = json.loads(json.dumps(models.rules))
    if change == "format":
        doc["format"] = "other"
    elif change == "rules":
        doc["rules"] = doc["rules"][:-1]
    elif change == "probability":
        doc["rules"][0]["probability"] = float("nan")
    elif change == "target":
        doc["rules"][0]["to"] = "elsewhere"
    else:
        doc = None
    with pytest.raises(SpecError) as info:
        build(domain, learnt=True, fitted=FittedModels(models.manifest, models.user,
                                                       models.arrays, models.fallback, doc))
    assert "rules.json" in info.value.line()


@pytest.mark.parametrize("value", ["maybe", "1", "true"])
def test_a_bad_value_gives_one_line_and_exit_2(tmp_path, value):
    result = runner.invoke(app, ["fit", str(QUIZ), "--set", f"models.output={tmp_path / 'm'}",
                                 "--set", f"models.subtask_fallback={value}"],
                           env={"COLUMNS": "200"})
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), result.output
    assert "models.subtask_fallback" in lines[0] and "quiz.yaml" in lines[0]
    assert not (tmp_path / "m").exists()
