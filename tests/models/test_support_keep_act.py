"""models.support.keep_act: an initiative act the fitted user drew is kept where T lacks the
evidence for it (docs/corpus-format.md, "The support"), by hand on the 6-dialogue corpus."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.errors import FlexHRLError  # noqa: E402
from flexhrl_cli.world.compile import CompiledEffect  # noqa: E402
from flexhrl_cli.world.declared import _Event  # noqa: E402

from .test_support import QUIZ, _constant, _fit_tiny, _start, _worlds  # noqa: E402

INITIATIVE = {"SwitchRole(Asker=user)", "SwitchRole(Asker=robot)", "Stop(Game)",
              "Provide(QuizGame=keepPlaying)", "Accept"}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    return _fit_tiny(tmp_path_factory, "context")


def _with(domain, keep: bool):
    return load_domain(QUIZ, overrides=[f"models.corpus={domain.models.corpus}",
                                        f"models.output={domain.models.output}",
                                        "models.support.min_count=5", "models.user=context",
                                        "models.support.insist_declared=false",
                                        "models.initiative=user",
                                        f"models.support.keep_act={'true' if keep else 'false'}"])


def _set(kb, domain, **values):
    names = [v.name for v in domain.variables]
    for name, value in values.items():
        var = domain.variables[names.index(name)]
        kb[names.index(name)] = list(var.values).index(value)


def _get(kb, domain, name):
    names = [v.name for v in domain.variables]
    return domain.variables[names.index(name)].values[kb[names.index(name)]]


def _undone_by_t(learnt, act_name):
    """The fitted user, on its support, draws ``act_name``; T scribbles and lacks evidence."""
    act = learnt.acts.index(act_name)
    learnt.user.evidence = lambda *args: 99
    learnt.user.draw = lambda *args: act
    learnt.t.step = lambda kb, *rest: kb.__setitem__(slice(None), [0] * len(kb))
    learnt._t_evidence = type("E", (), {"least": staticmethod(lambda *args: 0)})()


def test_keep_act_is_a_switch_the_quiz_turns_on_and_must_be_true_or_false(tiny):
    domain, _, fitted = tiny
    assert domain.models.keep_act is False  # the tiny corpus's domain says false
    assert load_domain(QUIZ).models.keep_act is True  # the quiz's default, the rule's pick
    learnt, _ = _worlds(domain, fitted)
    assert learnt._initiative is None
    kept, _ = _worlds(_with(domain, True), fitted)
    assert {kept.acts[a] for a in kept._initiative} == INITIATIVE
    with pytest.raises(FlexHRLError) as err:
        load_domain(QUIZ, overrides=["models.support.keep_act=maybe"])
    assert "models.support.keep_act" in str(err.value.where) + err.value.message
    assert "true or false" in (err.value.expected or "")


def _robot_asks(domain, learnt):
    kb = _start(learnt, domain)
    _set(kb, domain, Quiz="RobotAsks", Asker="robot", QuestionState="askedWithAnswers",
         AnswerState="unclassified", PlayGame="ready", QuizGame="playing", wants="none")
    return kb


def test_a_request_undone_by_t_is_kept_and_its_event_fires(tiny):
    """Classify(Answer) in RobotAsks after a question: the fitted user asks to switch, T lacks
    the evidence. Without keep_act the declared step runs and its person asks only at the
    event's rate (u = 0.99: not); with it the declared step runs and "let me ask" fires."""
    domain, _, fitted = tiny
    task = [s.name for s in domain.subtasks].index("RobotAsks")
    for keep in (False, True):
        learnt, declared = _worlds(_with(domain, keep), fitted)
        _undone_by_t(learnt, "SwitchRole(Asker=user)")
        action = learnt.action_names.index("Classify(Answer)")
        kb = _robot_asks(domain, learnt)
        expected = list(kb)
        declared.execute(action, expected, _constant(0.99), None)
        said: list = []
        learnt.execute(action, kb, _constant(0.99), said)
        assert kb == expected and learnt._declared_step  # the declared step's effects
        assert learnt._kept == ("SwitchRole(Asker=user)" if keep else None)
        learnt.react(task, kb, _constant(0.99), said)
        spoken = [act for role, _, act in said if role == "user" and act]
        if keep:
            assert _get(kb, domain, "wants") == "userAsks" and _get(kb, domain, "Asker") == "user"
            assert spoken[-1] == "SwitchRole(Asker=user)"
            assert learnt.acts[learnt._memory] == "SwitchRole(Asker=user)"
        else:
            assert _get(kb, domain, "wants") == "none" and "SwitchRole(Asker=user)" not in spoken
        assert learnt._kept is None  # used once
    # an act that is not the person's initiative is undone as before
    learnt, _ = _worlds(_with(domain, True), fitted)
    _undone_by_t(learnt, "Provide(Answer)")
    learnt.execute(action, _robot_asks(domain, learnt), _constant(0.99), None)
    assert learnt._declared_step and learnt._kept is None


def test_the_next_step_forgets_a_kept_act_react_did_not_use(tiny):
    domain, _, fitted = tiny
    learnt, _ = _worlds(_with(domain, True), fitted)
    _undone_by_t(learnt, "SwitchRole(Asker=user)")
    action = learnt.action_names.index("Classify(Answer)")
    kb = _robot_asks(domain, learnt)
    learnt.execute(action, kb, _constant(0.99), None)
    assert learnt._kept == "SwitchRole(Asker=user)"
    learnt._t_evidence = type("E", (), {"least": staticmethod(lambda *args: 99)})()
    learnt.execute(action, kb, _constant(0.99), None)
    assert not learnt._declared_step and learnt._kept is None
    learnt._kept = "Accept"
    learnt.reset(kb, _constant(0.5))
    assert learnt._kept is None


def test_a_kept_act_no_event_can_say_leaves_the_declared_events(tiny):
    """No question asked (QuestionState unasked): "let me ask" cannot fire, so the declared
    events run as declared (u = 0: "stop" fires, and "give up" after it), to the value."""
    domain, _, fitted = tiny
    task = [s.name for s in domain.subtasks].index("RobotAsks")
    learnt, declared = _worlds(_with(domain, True), fitted)
    kb = _robot_asks(domain, learnt)
    _set(kb, domain, QuestionState="unasked")
    expected, said, said_d = list(kb), [], []
    learnt._declared_step, learnt._kept = True, "SwitchRole(Asker=user)"
    learnt.react(task, kb, _constant(0.0), said)
    declared.react(task, expected, _constant(0.0), said_d)
    assert kb == expected and said == said_d
    assert [act for _, _, act in said] == ["Stop(Game)", "Accept"]  # they did run


def test_the_kept_event_fires_once_others_that_speak_do_not_and_silent_ones_run(tiny):
    """Hand-made events in order: one saying another act (p 0.5), one saying nothing (p 0.5),
    two saying the act kept (p 0.01 each): with u = 0.3 only the silent one and the first that
    says the act fire; with u = 0.7 the silent one does not."""
    domain, _, fitted = tiny
    learnt, _ = _worlds(_with(domain, True), fitted)

    def event(var, act, p):
        def apply(kb, u, var=var):
            kb[var] = 1
        return _Event(f"e{var}", p, None, (CompiledEffect(None, apply, None, act),))
    learnt._events = [[event(0, "Stop(Game)", 0.5), event(1, None, 0.5),
                       event(2, "SwitchRole(Asker=user)", 0.01),
                       event(3, "SwitchRole(Asker=user)", 0.01)]]
    for u, silent in ((0.3, 1), (0.7, 0)):
        kb = [0] * 4
        said: list = []
        learnt._declared_step, learnt._kept = True, "SwitchRole(Asker=user)"
        learnt.react(0, kb, _constant(u), said)
        assert kb == [0, silent, 1, 0]
        assert [act for _, _, act in said] == ["SwitchRole(Asker=user)"]
        assert learnt._kept is None


def test_the_compiled_loop_packs_the_step_with_keep_act(tiny):
    """... as it packs the one without (tests/engine/test_compiled_keep_act.py: the same run)."""
    from flexhrl_cli.engine.compiled_learnt import declared_tables

    domain, _, fitted = tiny
    for keep in (True, False):
        world, _ = _worlds(_with(domain, keep), fitted)
        assert not isinstance(declared_tables(world), str), keep
