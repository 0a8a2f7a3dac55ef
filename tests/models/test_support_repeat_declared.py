"""models.support.repeat_declared: keep_choice, except that a repeat (an act the memory skips:
insisting) the fitted user drew where T lacks the evidence runs the declared events as keep_act
alone does, so the declared person may give up; and models.repeat_turns: same_subtask, which
judges a repeat on the turns in which G did not move.  By hand on the 6-dialogue corpus."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.errors import FlexHRLError  # noqa: E402
from flexhrl_cli.models.corpus_format import Turn  # noqa: E402
from flexhrl_cli.models.fit import repeat_acts  # noqa: E402
from flexhrl_cli.models.fitted import inputs_hash  # noqa: E402
from flexhrl_cli.world.learnt import QUIET  # noqa: E402

from .test_support import QUIZ, _worlds  # noqa: E402
from .test_support_keep_act import tiny  # noqa: E402,F401
from .test_support_keep_choice import undone_answer  # noqa: E402

INSIST = "Insist"  # a repeat of the tiny corpus's memory (asserted below)


def _with(domain, *, choice: bool = True, loud: bool):
    return load_domain(QUIZ, overrides=[f"models.corpus={domain.models.corpus}",
                                        f"models.output={domain.models.output}",
                                        "models.support.min_count=5", "models.user=context",
                                        "models.memory=pending",
                                        "models.support.insist_declared=false",
                                        "models.initiative=user",
                                        f"models.support.keep_choice={str(choice).lower()}",
                                        f"models.support.repeat_declared={str(loud).lower()}"])


def test_repeat_declared_implies_keep_choice_and_must_be_true_or_false(tiny):
    domain, _, fitted = tiny
    spec = load_domain(QUIZ, overrides=["models.support.keep_act=false",
                                        "models.support.keep_choice=false",
                                        "models.support.repeat_declared=true"]).models
    assert spec.repeat_declared and spec.keep_choice and spec.keep_act
    world, _ = _worlds(_with(domain, loud=True), fitted)
    assert world._loud == world._repeats and INSIST in {world.acts[a] for a in world._loud}
    world, _ = _worlds(_with(domain, loud=False), fitted)
    assert world._loud == frozenset() and world._quiet
    with pytest.raises(FlexHRLError) as err:
        load_domain(QUIZ, overrides=["models.support.repeat_declared=sometimes"])
    assert "models.support.repeat_declared" in str(err.value.where) + err.value.message


@pytest.mark.parametrize("loud", [False, True])
def test_a_repeat_undone_by_t_lets_the_declared_person_give_up(tiny, loud):
    """A switch to UserAsks pending in RobotAsks; the fitted user insists, T lacks the
    evidence. With keep_choice alone the step is quiet: nobody gives up, at u = 0. With
    repeat_declared the declared events run: "give up" (p 0.25) fires at u = 0 and says
    Accept; at u = 0.99 it does not."""
    domain, _, fitted = tiny
    for u, gives_up in ((0.0, loud), (0.99, False)):
        learnt, _ = _worlds(_with(domain, loud=loud), fitted)
        declared, kept, spoken = undone_answer(domain, learnt, INSIST, u, wants="userAsks")
        assert declared and kept == (None if loud else QUIET)
        assert (spoken == ["Accept"]) is gives_up, (u, spoken)


def test_an_answer_undone_by_t_stays_quiet_with_repeat_declared(tiny):
    """Not a repeat: the step is quiet as with keep_choice (no "let me ask" at u = 0)."""
    domain, _, fitted = tiny
    learnt, _ = _worlds(_with(domain, loud=True), fitted)
    _, kept, spoken = undone_answer(domain, learnt, "Provide(Answer)", 0.0)
    assert kept == QUIET
    assert spoken == []


def _turn(act: str, before: dict, after: dict, moved: bool) -> Turn:
    return Turn("d", 1, "A", "Ask", "", act, "", act, "0.5", before, after,
                "B" if moved else "A")


def test_repeat_turns_same_subtask_leaves_out_the_turns_where_g_moved():
    """By hand: "Insist" changes nothing in 2 of its 5 turns, and in the 3 others only the
    subtask changed (G moved). Over all turns it is no repeat (2 of 5); over the turns where
    the subtask stays it is (2 of 2). "Answer" changes the state: a repeat in neither."""
    same, moved = {"x": "0", "Quiz": "A"}, {"x": "0", "Quiz": "B"}
    changed = {"x": "1", "Quiz": "A"}
    turns = ([_turn("Insist", same, same, False)] * 2 + [_turn("Insist", same, moved, True)] * 3
             + [_turn("Answer", same, changed, False)] * 3)
    assert repeat_acts(turns, None) == []
    assert repeat_acts(turns, None, same_subtask=True) == ["Insist"]
    assert repeat_acts(turns[2:5], None, same_subtask=True) == []  # no turn left to judge


def test_repeat_turns_is_in_the_spec_hash_and_must_be_known():
    plain = load_domain(QUIZ)
    assert plain.models.repeat_turns == "all"
    other = load_domain(QUIZ, overrides=["models.repeat_turns=same_subtask"])
    assert other.models.repeat_turns == "same_subtask"
    assert inputs_hash(plain) != inputs_hash(other)
    with pytest.raises(FlexHRLError) as err:
        load_domain(QUIZ, overrides=["models.repeat_turns=some"])
    assert "models.repeat_turns" in str(err.value.where) + err.value.message


def test_the_fit_judges_repeats_as_the_spec_says():
    """The fit's repeats (user model and memory) follow models.repeat_turns."""
    from types import SimpleNamespace

    from flexhrl_cli.models.fit import _Fitting

    same, moved = {"x": "0", "Quiz": "A"}, {"x": "0", "Quiz": "B"}
    turns = [_turn("Insist", same, same, False)] * 2 + [_turn("Insist", same, moved, True)] * 3
    for value, expected in (("all", []), ("same_subtask", ["Insist"])):
        domain = load_domain(QUIZ, overrides=[f"models.repeat_turns={value}"])
        fitting = SimpleNamespace(domain=domain, train=turns)
        assert _Fitting.repeats(fitting) == expected, value


def _insist(domain, on: bool):
    return load_domain(QUIZ, overrides=[f"models.corpus={domain.models.corpus}",
                                        f"models.output={domain.models.output}",
                                        "models.support.min_count=5", "models.user=context",
                                        "models.memory=pending", "models.support.keep_choice=true",
                                        "models.initiative=user",
                                        f"models.support.insist_declared={str(on).lower()}"])


def test_insist_declared_implies_keep_choice_and_must_be_true_or_false(tiny):
    domain, _, fitted = tiny
    spec = load_domain(QUIZ, overrides=["models.support.keep_choice=false",
                                        "models.support.insist_declared=true"]).models
    assert spec.insist_declared and spec.keep_choice and spec.keep_act
    quiz = load_domain(QUIZ).models  # the quiz's default since the ninth session, the rule's pick
    assert quiz.insist_declared and quiz.kinds == 3
    world, _ = _worlds(_insist(domain, True), fitted)
    assert world._insisting is world._unresponsive is not None
    world, _ = _worlds(_insist(domain, False), fitted)
    assert world._insisting is None and world._quiet
    with pytest.raises(FlexHRLError) as err:
        load_domain(QUIZ, overrides=["models.support.insist_declared=1"])
    assert "models.support.insist_declared" in str(err.value.where) + err.value.message


@pytest.mark.parametrize("on", [False, True])
@pytest.mark.parametrize("wants", ["userAsks", "none"])
def test_a_step_that_starts_with_the_person_insisting_is_never_quiet(tiny, on, wants):
    """The fitted user answers (no repeat, no initiative), T lacks the evidence. A switch to
    UserAsks pending in RobotAsks (the quiz's `unresponsive` rule holds): with insist_declared
    the declared events run and at u = 0 "give up" fires (Accept); with keep_choice alone the
    step is quiet. Nothing pending: quiet either way (no "let me ask" at u = 0)."""
    domain, _, fitted = tiny
    learnt, _ = _worlds(_insist(domain, on), fitted)
    _, kept, spoken = undone_answer(domain, learnt, "Provide(Answer)", 0.0, wants=wants)
    loud = on and wants != "none"
    assert kept == (None if loud else QUIET)
    assert spoken == (["Accept"] if loud else []), spoken
