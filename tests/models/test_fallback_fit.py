"""``models.fallback: fitted`` end to end: the spec key, ``flexhrl fit``'s fallback.json, the
learnt world running the fitted rates off the support (per kind for a latent user), and the
default (``declared``) unchanged.

The corpus is test_fit.py's: 8 synthetic quiz dialogues, networks of in-degree 2.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

pytest.importorskip("pgmpy")

from flexhrl_cli.cli.main import app  # noqa: E402
from flexhrl_cli.errors import SpecError  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402
from flexhrl_cli.models.fitted import inputs_hash, models_status  # noqa: E402
from flexhrl_cli.world.learnt import FittedModels, _digest  # noqa: E402
from flexhrl_cli.world.world import build  # noqa: E402
from .test_fit import QUIZ, import_make_corpus, load_quiz  # noqa: E402

runner = CliRunner()


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    directory = tmp_path_factory.mktemp("quiz-fallback")
    header, turns = import_make_corpus().generate(8, 3, 0.2, 0.3)
    write_corpus(directory / "corpus.jsonl", header, turns, domain=load_quiz(directory))
    return directory


def fitted_domain(folder: Path, name: str, **models):
    domain = load_quiz(folder, **{"models.output": folder / name,
                                  **{f"models.{k}": v for k, v in models.items()}})
    return domain, fit_models(domain)


@pytest.fixture(scope="module")
def declared(folder):  # the declared fallback, named (the quiz's YAML says fitted)
    return fitted_domain(folder, "declared", user="state", fallback="declared")


@pytest.fixture(scope="module")
def fitted(folder):  # pooled rates: a user model of one kind
    return fitted_domain(folder, "fitted", user="state", fallback="fitted", initiative="user")


def test_fit_writes_the_rates_and_the_manifest_lists_them(fitted):
    domain, manifest = fitted
    out = Path(domain.models.output)
    doc = json.loads((out / "fallback.json").read_text())
    assert manifest["parts"]["fallback"] == "fallback.json" and "fallback.json" in manifest["files"]
    assert doc["format"] == "flexhrl-fallback" and doc["kinds"] is None
    assert [e["name"] for e in doc["events"]] == [e.name for e in domain.events]
    for entry, event in zip(doc["events"], domain.events):
        assert entry["declared"] == event.probability
        assert entry["fitted"] == any(e.act for e in event.effects)
        if not entry["fitted"]:
            assert entry["probability"] == event.probability
        assert 0.0 <= entry["probability"] <= 1.0
    assert any(e["fitted"] and e["probability"] != e["declared"] for e in doc["events"])
    assert models_status(domain) is None


def test_the_declared_fallback_leaves_the_models_as_they_were(declared, fitted):
    domain, manifest = declared
    assert domain.models.fallback == "declared" and "fallback" not in manifest["parts"]
    assert not (Path(domain.models.output) / "fallback.json").exists()
    models = read_fitted(domain)
    assert models.fallback is None
    # the digest (what kept worlds key on) is the one computed before the fallback existed
    import hashlib
    h = hashlib.blake2b(digest_size=20)
    h.update(json.dumps([models.manifest, models.user], sort_keys=True, default=repr).encode())
    assert _digest(models.manifest, models.user, {}) == h.hexdigest()
    # ... and the fitted fallback changes it, and the spec's hash
    other = read_fitted(fitted[0])
    assert FittedModels(models.manifest, models.user, models.arrays, other.fallback).digest \
        != models.digest
    assert inputs_hash(domain) != inputs_hash(fitted[0])
    _, world, _ = build(domain, learnt=True, fitted=models)
    assert [[e.probability for e in task] for task in world._events] == \
        [[e.probability for e in task] for task in build(domain)[1]._events]


def _rates(domain) -> list[float]:
    doc = json.loads((Path(domain.models.output) / "fallback.json").read_text())
    return [e["probability"] for e in doc["events"]]


def test_the_learnt_world_runs_the_fitted_rates_off_the_support(fitted):
    domain, _ = fitted
    models = read_fitted(domain)
    _, world, _ = build(domain, learnt=True, fitted=models)
    rates = _rates(domain)
    index = {id(e): None for task in world._events for e in task}
    assert index
    names = [e.name for e in domain.events]
    for m, task in enumerate(world._events):
        declared = build(domain)[1]._events[m]
        assert [e.name for e in task] == [e.name for e in declared]
        for e in task:
            i = [j for j, n in enumerate(names) if n == e.name and
                 getattr(world.compiler.predicate(domain.events[j].when), "source", None)
                 == getattr(e.when, "source", None)][0]
            assert e.probability == rates[i]


def _in_robot_asks(domain, world):
    """A knowledge base in RobotAsks where 'let me ask' may fire (nothing pending)."""
    kb = [0] * len(domain.variables)
    world.reset(kb, lambda: 0.5)
    index = {v.name: i for i, v in enumerate(domain.variables)}
    for name, value in (("Quiz", "RobotAsks"), ("QuestionState", "askedWithAnswers"),
                        ("wants", "none")):
        kb[index[name]] = domain.variable(name).values.index(value)
    return kb, index


def test_a_declared_step_fires_with_the_fitted_rate(fitted):
    """A hand-set rate of 0.9 for 'let me ask': with u = 0.5 the fallback person asks in a
    declared step (off the support), the declared one (0.04) does not; on the support the
    fitted step's bookkeeping alone runs, whatever the rate."""
    domain, _ = fitted
    models = read_fitted(domain)
    doc = json.loads(json.dumps(models.fallback))
    ask = next(i for i, e in enumerate(domain.events) if e.name == "let me ask")
    doc["events"][ask]["probability"] = 0.9
    high = FittedModels(models.manifest, models.user, models.arrays, doc, models.rules)
    task = [s.name for s in domain.subtasks].index("RobotAsks")
    wanted = domain.variable("wants").values.index("userAsks")
    for fallback, asks in ((high, True), (None, False)):
        if fallback is None:
            domain_d = load_quiz(Path(domain.models.output).parent,
                                 **{"models.output": domain.models.output,
                                    "models.user": "state", "models.fallback": "declared",
                                    "models.initiative": "user"})
            _, world, _ = build(domain_d, learnt=True,
                                fitted=FittedModels(models.manifest, models.user, models.arrays,
                                                    None, models.rules))
        else:
            _, world, _ = build(domain, learnt=True, fitted=fallback)
        kb, index = _in_robot_asks(domain, world)
        world._declared_step = True
        world.react(task, kb, lambda: 0.5, None)
        assert (kb[index["wants"]] == wanted) is asks
        kb, index = _in_robot_asks(domain, world)
        world._declared_step = False
        world.react(task, kb, lambda: 0.5, None)
        assert kb[index["wants"]] != wanted


def test_a_latent_user_gets_its_kinds_rates_at_the_start_of_a_dialogue(folder):
    domain, _ = fitted_domain(folder, "latent", user="latent", kinds=2, fallback="fitted")
    doc = json.loads((Path(domain.models.output) / "fallback.json").read_text())
    assert len(doc["kinds"]) == 2 and sum(k["weight"] for k in doc["kinds"]) == \
        pytest.approx(1.0, abs=1e-5)
    # each kind's counts are the dialogues' weighted by its responsibilities: a share of the
    # pooled counts (the explanations' weights differ a little with the kinds' rates)
    for i, pooled in enumerate(doc["events"]):
        if pooled["fitted"] and pooled["opportunities"]:
            kinds = [k["events"][i]["opportunities"] for k in doc["kinds"]]
            assert all(k <= pooled["opportunities"] * 1.05 for k in kinds)
            assert sum(kinds) == pytest.approx(pooled["opportunities"], rel=0.05)
    _, world, _ = build(domain, learnt=True, fitted=read_fitted(domain))
    kb = [0] * len(domain.variables)
    seen = set()
    for u in (0.01, 0.99):
        world.reset(kb, lambda: u)
        kind = world.user.kind
        seen.add(kind)
        rates = [e["probability"] for e in doc["kinds"][kind]["events"]]
        for task in world._events:
            for e in task:
                j = [i for i, d in enumerate(domain.events) if d.name == e.name]
                assert any(rates[i] == e.probability for i in j)
        assert world._events is world._kind_events[kind]
    assert seen == {0, 1}


def one_line(*args: str) -> str:
    result = runner.invoke(app, list(args), env={"COLUMNS": "200"})
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), result.output
    return lines[0]


@pytest.mark.parametrize("value", ["maybe", "1", "true"])
def test_a_bad_fallback_gives_one_line_and_exit_2(tmp_path, value):
    line = one_line("fit", str(QUIZ), "--set", f"models.output={tmp_path / 'm'}",
                    "--set", f"models.fallback={value}")
    assert "models.fallback" in line and "quiz.yaml" in line and "declared" in line


@pytest.mark.parametrize("change", ["format", "events", "probability", "name", "missing"])
def test_a_bad_fallback_file_is_refused_in_one_error(fitted, change):
    domain, _ = fitted
    models = read_fitted(domain)
    doc = json.loads(json.dumps(models.fallback))
    if change == "format":
        doc["format"] = "other"
    elif change == "events":
        doc["events"] = doc["events"][:-1]
    elif change == "probability":
        doc["events"][0]["probability"] = 1.5
    elif change == "name":
        doc["events"][0]["name"] = "someone else"
    else:
        doc = None
    with pytest.raises(SpecError) as info:
        build(domain, learnt=True,
              fitted=FittedModels(models.manifest, models.user, models.arrays, doc))
    assert "fallback.json" in info.value.line()


def test_the_rates_on_few_firings_by_hand():
    from flexhrl_cli.cli.fit import few_firings_warning
    from flexhrl_cli.models.fallback import few_firings

    def ev(index, name, fitted, firings, chances):
        return {"index": index, "name": name, "declared": 0.1, "fitted": fitted,
                "probability": 0.1, "firings": firings, "opportunities": chances}
    pooled = [ev(0, "ask", True, 9.99, 100.0), ev(1, "stop", True, 10.0, 900.0),
              ev(2, "met", False, 0.0, 0.0), ev(3, "give up", True, 0.0, 3.0)]
    doc = {"events": pooled, "kinds": None}
    few, count = few_firings(doc)
    assert count == 3  # the unfitted event is no fitted rate
    assert [(r["index"], r["kind"]) for r in few] == [(3, None), (0, None)]  # 10.0 is enough
    kinds = [{"weight": 0.5, "events": [ev(0, "ask", True, 50.0, 100.0),
                                        ev(1, "stop", True, 2.0, 300.0)]},
             {"weight": 0.5, "events": [ev(0, "ask", True, 2.0, 10.0),
                                        ev(1, "stop", True, 1.5, 300.0)]}]
    few, count = few_firings({"events": pooled, "kinds": kinds})  # per kind, not pooled
    assert count == 4
    assert [(r["kind"], r["index"], r["firings"]) for r in few] == [
        (2, 1, 1.5), (1, 1, 2.0), (2, 0, 2.0)]
    assert few_firings({"events": pooled, "kinds": kinds}, below=1.5)[0] == []
    text = few_firings_warning(few, count, "d.yaml")
    assert text.startswith("warning: 3 of the 4 fitted rates of the person rest on fewer than 10")
    assert "kind 2, events[1] (stop) 1.5 firings in 300 chances; kind 1, events[1]" in text
    assert "..." not in text and "flexhrl evaluate d.yaml --policy POLICY --bootstrap 20" in text
    many = few_firings_warning(few * 2, 8)
    assert many.count(" chances") == 4 and "; ...)" in many
