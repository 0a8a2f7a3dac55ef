"""models.support.keep_choice: keep_act, and an act of no initiative the fitted user drew where
T lacks the evidence keeps the declared step free of the person's initiative (the events that
say an act do not fire; those that say nothing run), by hand on the 6-dialogue corpus."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.errors import FlexHRLError  # noqa: E402
from flexhrl_cli.world.compile import CompiledEffect  # noqa: E402
from flexhrl_cli.world.declared import _Event  # noqa: E402
from flexhrl_cli.world.learnt import QUIET  # noqa: E402

from .test_support import QUIZ, _constant, _worlds  # noqa: E402
from .test_support_keep_act import _robot_asks, _set, _undone_by_t, tiny  # noqa: E402,F401


def _with(domain, choice: bool):
    return load_domain(QUIZ, overrides=[f"models.corpus={domain.models.corpus}",
                                        f"models.output={domain.models.output}",
                                        "models.support.min_count=5", "models.user=context",
                                        "models.support.keep_act=true",
                                        "models.support.insist_declared=false",
                                        "models.initiative=user",
                                        f"models.support.keep_choice={str(choice).lower()}"])


def test_keep_choice_implies_keep_act_and_must_be_true_or_false(tiny):
    domain, _, fitted = tiny
    spec = load_domain(QUIZ, overrides=["models.support.keep_act=false",
                                        "models.support.keep_choice=true"]).models
    assert spec.keep_choice and spec.keep_act
    assert load_domain(QUIZ).models.keep_choice is True  # implied by the quiz's insist_declared
    world, _ = _worlds(_with(domain, True), fitted)
    assert world._quiet and world._initiative
    world, _ = _worlds(_with(domain, False), fitted)
    assert not world._quiet
    with pytest.raises(FlexHRLError) as err:
        load_domain(QUIZ, overrides=["models.support.keep_choice=maybe"])
    assert "models.support.keep_choice" in str(err.value.where) + err.value.message


def _events(learnt):
    """Hand-made events in order: one saying an act (p 0.5), one saying nothing (p 0.5)."""
    def event(var, act, p):
        def apply(kb, u, var=var):
            kb[var] = 1
        return _Event(f"e{var}", p, None, (CompiledEffect(None, apply, None, act),))
    learnt._events = [[event(0, "Stop(Game)", 0.5), event(1, None, 0.5)]]


@pytest.mark.parametrize("u,silent", [(0.3, 1), (0.7, 0)])
def test_a_quiet_step_fires_no_event_that_speaks(tiny, u, silent):
    """u = 0.3: without keep_choice both events fire; with it only the silent one; u = 0.7:
    neither (the silent one at its own rate)."""
    domain, _, fitted = tiny
    for choice, speaks in ((False, int(u < 0.5)), (True, 0)):
        learnt, _ = _worlds(_with(domain, choice), fitted)
        _events(learnt)
        kb, said = [0] * 2, []
        learnt._declared_step, learnt._kept = True, QUIET if choice else None
        learnt.react(0, kb, _constant(u), said)
        assert kb == [speaks, silent], choice
        assert learnt._kept is None


def undone_answer(domain, learnt, drawn: str, u: float, **state):
    """Classify(Answer) in RobotAsks (the state ``state`` on top), the fitted user draws
    ``drawn``, T lacks the evidence: the step at u = 0.99, then the subtask's events at ``u``.
    Returns whether the step was declared, the act it kept, and the user acts the events
    said."""
    task = [s.name for s in domain.subtasks].index("RobotAsks")
    _undone_by_t(learnt, drawn)
    kb = _robot_asks(domain, learnt)
    _set(kb, domain, **state)
    said: list = []
    learnt.execute(learnt.action_names.index("Classify(Answer)"), kb, _constant(0.99), said)
    declared, kept, start = learnt._declared_step, learnt._kept, len(said)
    learnt.react(task, kb, _constant(u), said)
    return declared, kept, [act for role, _, act in said[start:] if role == "user" and act]


def test_an_answer_undone_by_t_keeps_the_step_quiet(tiny):
    """Classify(Answer) in RobotAsks: the fitted user answers, T lacks the evidence. With
    keep_choice the step keeps QUIET, and at u = 0 no event that speaks fires (the declared
    ones would: "let me ask" at once); without it, as before."""
    domain, _, fitted = tiny
    for choice in (False, True):
        learnt, _ = _worlds(_with(domain, choice), fitted)
        declared, kept, spoken = undone_answer(domain, learnt, "Provide(Answer)", 0.0)
        assert declared and kept == (QUIET if choice else None)
        assert (spoken == []) is choice, spoken


def test_a_kept_act_no_event_can_say_is_quiet_too(tiny):
    """A kept request where no event can say it (no question asked yet): with keep_choice
    nothing that speaks fires at u = 0; with keep_act alone the declared events run."""
    domain, _, fitted = tiny
    task = [s.name for s in domain.subtasks].index("RobotAsks")
    for choice in (False, True):
        learnt, _ = _worlds(_with(domain, choice), fitted)
        kb = _robot_asks(domain, learnt)
        _set(kb, domain, QuestionState="unasked")
        said: list = []
        learnt._declared_step, learnt._kept = True, "SwitchRole(Asker=user)"
        learnt.react(task, kb, _constant(0.0), said)
        spoken = [act for _, _, act in said if act]
        assert (spoken == []) is choice, spoken


def test_the_compiled_loop_runs_the_step_in_c_and_trains_as_the_reference(tiny):
    """(tests/engine/test_compiled_keep_choice.py compares longer runs of the bundled way.)"""
    from flexhrl_cli.engine import FlexHSMQ, compiled
    from flexhrl_cli.engine.compiled_learnt import declared_tables
    from flexhrl_cli.world.world import build, kb_radices

    domain, _, fitted = tiny
    chosen = _with(domain, True)
    world, _ = _worlds(chosen, fitted)
    assert not isinstance(declared_tables(world), str)
    if not compiled.available():
        pytest.skip("_cloop was not built")
    out = []
    for cls in (FlexHSMQ, compiled.CompiledLearner):
        hierarchy, env, _ = build(chosen, learnt=True, fitted=fitted)
        learner = cls(hierarchy, env, flexible=True, alpha=chosen.learning.alpha,
                      rng=np.random.default_rng(3), max_steps=chosen.max_steps,
                      kb_radices=kb_radices(chosen))
        if cls is not FlexHSMQ:
            assert learner._learnt is not None and not learner._calls  # the step in C
        rewards = [learner.run_episode(0.2).reward for _ in range(60)]
        out.append((rewards, env.support_tally()))
    assert out[0] == out[1]
