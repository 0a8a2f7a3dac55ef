"""``models.initiative: events`` (world/initiative.py; docs/corpus-format.md, "The person's
initiative from the events"): the pure initiative acts of the quiz by hand; the events that run
after a step on the support; the fitted user's rows without those acts, by hand and over a
fitted latent user (its evidence unchanged); one step's events, driven by hand (the act fired
is the memory and the act G is asked with); and training in C byte-identical to the reference,
with the option mattering."""

from __future__ import annotations

from itertools import chain, repeat

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ  # noqa: E402
from flexhrl_cli.engine import compiled  # noqa: E402
from flexhrl_cli.errors import FlexHRLError  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import fit_models, read_fitted  # noqa: E402
from flexhrl_cli.world.initiative import fitted_step_events, pure_acts, quiet_row  # noqa: E402
from flexhrl_cli.world.learnt import LearntWorld  # noqa: E402

from .corpora import make_corpus  # noqa: E402
from .test_compiled_equal import ROOT, episode_key, needs_cloop, state_of, train  # noqa: E402
from .test_compiled_learnt import make  # noqa: E402

QUIZ = ROOT / "domains" / "quiz.yaml"
PURE = {"SwitchRole(Asker=user)", "SwitchRole(Asker=robot)", "Stop(Game)", "Accept"}


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    """The quiz with a latent user of two kinds and the fitted fallback person, on a small
    corpus; the domain without and with models.initiative: events, and the fitted models."""
    folder = tmp_path_factory.mktemp("quiz-initiative")
    module = make_corpus("quiz")
    header, turns = module.generate(30, 5, 0.2, 0.3)
    base = [f"models.corpus={folder / 'corpus.jsonl'}", f"models.output={folder / 'models'}",
            "models.support.min_count=5", "models.user=latent", "models.kinds=2",
            "models.fallback=fitted"]
    plain = load_domain(QUIZ, overrides=[*base, "models.initiative=user"])  # the quiz: events
    write_corpus(folder / "corpus.jsonl", header, turns, domain=plain)
    fit_models(plain)
    events = load_domain(QUIZ, overrides=[*base, "models.initiative=events"])
    return plain, events, read_fitted(plain)


def test_the_quiz_pure_initiative_acts_by_hand():
    """Acts a declared event says and no system act's effect says: the requests, stop and the
    Accept of giving up; resume's act is also the answer to Request(KeepPlaying)."""
    domain = load_domain(QUIZ)
    acts = sorted({e.act for ev in domain.events for e in ev.effects if e.act}
                  | {e.act for a in domain.actions for e in a.effects if e.act})
    index = {a: i for i, a in enumerate(acts)}
    assert {acts[j] for j in pure_acts(domain, index)} == PURE
    assert "Provide(QuizGame=keepPlaying)" in index  # said by resume, and as an answer


def test_the_events_after_a_step_on_the_support_by_hand():
    """Per task, in declared order: bookkeeping (request met) and the events that say pure
    acts only run; resume (its act is also an answer) does not."""
    domain = load_domain(QUIZ)
    tasks = {"root": 0, "RobotAsks": 1, "UserAsks": 2}
    flags = fitted_step_events(domain, tasks, False, PURE)
    names = {m: [e.name for e in domain.events if e.subtasks is None or t in e.subtasks]
             for t, m in tasks.items()}
    runs = {t: [n for n, f in zip(names[m], flags[m]) if f] for t, m in tasks.items()}
    assert runs["root"] == ["request met", "give up", "give up"]
    assert "resume" in names[0]
    assert runs["RobotAsks"] == ["let me ask", "stop", "request met", "give up", "give up"]
    assert runs["UserAsks"] == ["you ask me", "stop", "request met", "give up", "give up"]


def test_a_quiet_row_by_hand():
    assert quiet_row((0.1, 0.2, 0.3, 0.4), {1, 3}) == (0.25, 0.25, 1.0, 1.0)
    assert quiet_row((0.0, 0.5, 0.5), {1, 2}) == (1.0, 1.0, 1.0)  # all on them: the null act
    assert quiet_row((0.5, 0.5, 0.0), {0}) == (0.0, 1.0, 1.0)


def test_the_quiet_user_draws_no_pure_act_and_keeps_its_evidence(quiz):
    plain, events, fitted = quiz
    with_, without = (make(FlexHSMQ, d, fitted, "strict", seed=1).env for d in (events, plain))
    pure = with_._pure
    assert {with_.acts[j] for j in pure} == PURE
    for kind, (q, p) in enumerate(zip(with_.user.kinds, without.user.kinds)):
        for key, row in p.context._rows.items():
            quiet = np.diff((0.0, *q.context._rows[key]))
            full = np.diff((0.0, *row))
            assert quiet[list(pure)].sum() == 0.0, (kind, key)
            keep = [j for j in range(len(full)) if j not in pure]
            np.testing.assert_allclose(quiet[keep], full[keep] / full[keep].sum(), rtol=1e-9)
        for a, rows in enumerate(p._rows):
            for x, row in rows.items():
                assert np.diff((0.0, *q._rows[a][x]))[list(pure)].sum() == 0.0
    pooled, fit = with_.user.pooled, without.user.pooled  # the support's evidence: the fit's
    assert pooled.counts == fit.counts and pooled.context._evidence == fit.context._evidence
    assert pooled._evidence == fit._evidence
    assert with_._initiative is None and not with_._quiet and with_._insisting is None


def test_an_initiative_event_fires_after_a_step_on_the_support(quiz):
    """RobotAsks, nothing pending, a question asked with its answers: `let me ask` may fire.
    The first draw lets it, the next ones let nothing: the act is said, the person wants the
    switch, the memory holds the act and G is asked with it."""
    plain, events, fitted = quiz
    env = make(FlexHSMQ, events, fitted, "flexible", seed=1).env
    env.take_kind(1)
    kb = [0] * env.n_vars
    for name, value in (("Quiz", "RobotAsks"), ("wants", "none"),
                        ("QuestionState", "askedWithAnswers")):
        kb[env.index[name]] = env.names[env.index[name]].index(value)
    env._declared_step, env._last, env._memory = False, (3, 5), 0
    draws = chain([0.0], repeat(0.99))
    said: list = []
    env.react(1, kb, lambda: next(draws), said)
    act = env._act_index["SwitchRole(Asker=user)"]
    assert [e[2] for e in said if e[0] == "user"] == ["SwitchRole(Asker=user)"]
    assert env.names[env.index["wants"]][kb[env.index["wants"]]] == "userAsks"
    assert env._memory == act and env._last == (3, act)
    said2: list = []  # without the option, a step on the support runs its bookkeeping only
    other = make(FlexHSMQ, plain, fitted, "flexible", seed=1).env
    other._declared_step = False
    other.react(1, list(kb), lambda: 0.0, said2)
    assert said2 == []


def _run(cls, domain, fitted, control):
    learner = make(cls, domain, fitted, control, seed=4)
    rows, keys = train(learner, domain, control, 250)
    learner.reseed(np.random.default_rng(9))
    greedy = [episode_key(learner.run_episode(0.0, learn=False)) for _ in range(30)]
    return rows, keys, greedy, state_of(learner), learner.env.support_tally()


@needs_cloop
@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_initiative_events_train_identically_in_the_loop_and_the_reference(quiz, control,
                                                                           monkeypatch):
    plain, events, fitted = quiz
    loop = make(compiled.CompiledLearner, events, fitted, control, seed=4)
    assert loop._learnt is not None and loop._calls is False  # the step runs in C
    fired = []
    plain_react = LearntWorld._react_initiative

    def counted(self, task, kb, u, said):
        heard: list = []
        plain_react(self, task, kb, u, heard)
        fired.extend(1 for e in heard if e[0] == "user" and e[2] in PURE)
        if said is not None:
            said.extend(heard)
    monkeypatch.setattr(LearntWorld, "_react_initiative", counted)
    reference = _run(FlexHSMQ, events, fitted, control)
    monkeypatch.setattr(LearntWorld, "_react_initiative", plain_react)
    assert len(fired) > 30  # the events fire on steps on the support: their step is compared
    assert reference == _run(compiled.CompiledLearner, events, fitted, control)
    assert _run(compiled.CompiledLearner, plain, fitted, control)[1] != reference[1]


def test_initiative_is_a_known_choice():
    assert load_domain(QUIZ).models.initiative == "events"  # the rule's pick, eleventh session
    assert load_domain(QUIZ, overrides=["models.initiative=user"]).models.initiative == "user"
    with pytest.raises(FlexHRLError) as err:
        load_domain(QUIZ, overrides=["models.initiative=person"])
    assert "models.initiative" in str(err.value.where) + err.value.message
