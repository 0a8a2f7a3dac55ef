"""The compiled loop over a learnt world with ``models.support.keep_act``: the learnt step runs
in C (``_cloop_learnt_step.h``'s lw_react_kept), and trains and evaluates byte-identically to
the reference over a few hundred dialogues, in the quiz (a latent user's kinds, the fallback
person's fitted rates) and the taxi (one initiative event); and the option matters (without it
the same corpus trains otherwise)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ  # noqa: E402
from flexhrl_cli.engine import compiled  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402
from flexhrl_cli.world.learnt import LearntWorld  # noqa: E402

from .corpora import make_corpus  # noqa: E402
from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402
from .test_compiled_learnt import make  # noqa: E402

pytestmark = needs_cloop
CORPUS = {"quiz": (30, 5, 0.2, 0.3), "taxi": (30, 5, 0.3)}  # make_corpus.generate's arguments
DIALOGUES = 300  # training dialogues per run, then 40 greedy ones


def _fitted(name: str, folder, extra: list[str], source=None):
    module = make_corpus(name)
    header, turns = module.generate(*CORPUS[name])
    base = [f"models.corpus={folder / 'corpus.jsonl'}", f"models.output={folder / 'models'}",
            "models.support.min_count=5", "models.support.insist_declared=false",
            "models.initiative=user", *extra]
    source = source or ROOT / "domains" / f"{name}.yaml"
    # the quiz's own models.support.keep_act is true (and insist_declared, which implies it):
    # the plain domain says false
    domain = load_domain(source, overrides=[*base, "models.support.keep_act=false"])
    write_corpus(folder / "corpus.jsonl", header, turns, domain=domain)
    fit_models(domain)
    kept = load_domain(source, overrides=[*base, "models.support.keep_act=true"])
    return domain, kept, read_fitted(domain)


def _taxi_twice(folder):
    """The taxi with a second event that says the passenger's change of destination, whose
    `when` still holds after the first fired: a kept act fires one event only."""
    data = yaml.safe_load((ROOT / "domains" / "taxi.yaml").read_text(encoding="utf-8"))
    data["grammar"] = str((ROOT / "grammars" / "taxi.cfg").resolve())
    data.pop("play", None)
    data["events"].append({
        "name": "second change", "probability": 0.05, "subtasks": ["nav(*)"],
        "when": "passengerLoc == Taxi",
        "effects": [{"set": {"confScore": "low"}, "user": "Again.",
                     "act": "ChangeDestination"}]})
    path = folder / "taxi.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    return _fitted("quiz", tmp_path_factory.mktemp("quiz-keep-act-c"),
                   ["models.user=context", "models.fallback=fitted"])


@pytest.fixture(scope="module", params=["taxi", "taxi, its change said twice"])
def taxi(tmp_path_factory, request):
    folder = tmp_path_factory.mktemp("taxi-keep-act-c")
    source = _taxi_twice(folder) if request.param != "taxi" else None
    return _fitted("taxi", folder, [], source)


def _run(cls, domain, fitted, control):
    learner = make(cls, domain, fitted, control, seed=4)
    rows, keys = train(learner, domain, control, DIALOGUES)
    learner.reseed(np.random.default_rng(9))
    greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(40)]
    return rows, keys, greedy, state_of(learner), learner.env.support_tally()


def _reference(monkeypatch, domain, fitted, control):
    """The reference's run, and how often a declared step's event fired for the act it kept."""
    fired = []
    plain = LearntWorld._react_kept

    def counted(self, task, kb, u, said):
        kept = self._kept
        plain(self, task, kb, u, said)
        fired.extend(1 for entry in said if entry[0] == "user" and entry[2] == kept)
    monkeypatch.setattr(LearntWorld, "_react_kept", counted)
    out = _run(FlexHSMQ, domain, fitted, control)
    monkeypatch.setattr(LearntWorld, "_react_kept", plain)
    return out, len(fired)


@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_keep_act_trains_identically_in_the_loop_and_the_reference(quiz, control, monkeypatch):
    plain, kept, fitted = quiz
    loop = make(compiled.CompiledLearner, kept, fitted, control, seed=4)
    assert loop._learnt is not None and loop._calls is False  # the kept step runs in C
    reference, fired = _reference(monkeypatch, kept, fitted, control)
    assert fired > 50  # the kept acts' events fire: what is compared is their step
    assert reference == _run(compiled.CompiledLearner, kept, fitted, control)
    assert _run(compiled.CompiledLearner, plain, fitted, control)[1] != reference[1]


@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_keep_act_in_the_taxi_trains_identically(taxi, control, monkeypatch):
    _, kept, fitted = taxi
    assert make(compiled.CompiledLearner, kept, fitted, control, seed=4)._learnt is not None
    reference, fired = _reference(monkeypatch, kept, fitted, control)
    assert fired > 20  # the passenger's change of destination, kept
    assert reference == _run(compiled.CompiledLearner, kept, fitted, control)
