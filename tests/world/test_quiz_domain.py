"""The quiz robot (domains/quiz.yaml) against Cuayáhuitl et al. (2014), section 5.1 and Appendix A.

* Table IV: the 18 observed state variables and their values, written out here from the paper;
  the state variables of root (f1..f11, f17) and of RobotAsks / UserAsks (f4, f6, f11..f16, f18);
  over 60 primitive actions; a flat |S × A| above 10^12 (the numbers ``flexhrl info`` prints).
* Appendix A (grammars/quiz.cfg): the initial state spaces of the three agents.
* Equation (8) on the compiled tasks: −10 for remaining in the same state, 0 otherwise, +10 for
  a correct answer, +10 (pseudo-reward) for a terminal state of a child and the root's goal.
* End to end in the declared world: both controls train, only flexible control makes flexible
  transitions, and a seed fixes the learning curve.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from flexhrl_cli.engine.hierarchy import CONTINUE, GOAL, TERMINAL
from flexhrl_cli.experiment.train import TrainConfig, train
from flexhrl_cli.grammar import count_symbol, expand_symbol, load_grammar
from flexhrl_cli.domain import load_domain
from flexhrl_cli.world.world import build, flat_space

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"
# Table IV exactly as the paper's text gives it (Cuayáhuitl et al. 2014), kept with the tests
PAPER_TABLE_IV = Path(__file__).parent / "data" / "table_iv.txt"

# Table IV of the paper, "Discretized state variables for the reinforcement learning dialogue
# agents in the quiz domain", transcribed by hand: (ID, state variable, values).
TABLE_IV = [
    ("f1", "Quiz", ["root", "UserAsks", "RobotAsks"]),
    ("f2", "Salutation", ["null", "none", "greeting", "withName", "regreeting", "closing"]),
    ("f3", "UserName", ["null", "unknown", "filled", "known"]),
    ("f4", "ConfScore", ["null", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9",
                         "1.0"]),
    ("f5", "Confirmed", ["null", "no", "yes"]),
    ("f6", "PlayGame", ["null", "unknown", "no", "yes", "ready"]),
    ("f7", "Instructions", ["null", "unprovided", "provided"]),
    ("f8", "Asker", ["null", "unknown", "robot", "user"]),
    ("f9", "QuizGame", ["null", "unplayed", "playing", "semiplayed", "played", "interrupted",
                        "keepPlaying", "stopPlaying"]),
    ("f10", "GameFun", ["null", "unknown", "no", "yes"]),
    ("f11", "GameOver", ["null", "no", "yes"]),
    ("f12", "GameInstructions", ["null", "unprovided", "provided"]),
    ("f13", "QuestionState", ["null", "unknown", "unasked", "confirmed", "askedWithoutAnswers",
                              "askedWithAnswers", "reaskedWithoutAnswers", "reaskedWithAnswers",
                              "reaskedWithoutAcknowledgement", "askedButHeardBefore",
                              "askedButUnheardBefore", "askedWithUnknownQuestion"]),
    ("f14", "AnswerState", ["null", "unanswered", "unclassified", "correct", "incorrect",
                            "unknown", "revealed"]),
    ("f15", "MaxQuestions", ["null", "no", "yes"]),
    ("f16", "GameScore", ["null", "unknown", "good", "bad"]),
    ("f17", "GlobalGameScore", ["null", "unprovided", "semi-provided", "provided"]),
    ("f18", "ExpressedScore", ["null", "no", "yes"]),
]
F = {fid: name for fid, name, _ in TABLE_IV}
ROOT_VARS = [F[f"f{i}"] for i in (*range(1, 12), 17)]                 # {f1, ..., f11, f17}
CHILD_VARS = [F[f"f{i}"] for i in (4, 6, *range(11, 17), 18)]         # {f4, f6, f11, ..., f16, f18}

# Appendix A, counted by hand from grammars/quiz.cfg (rule by rule):
#   $root:    2+2+10+20+1+10+1+1+1+10+20+10+40+1+1+1+1+20 = 152
#   $subgame: 20+1+1+1+8+10+2+2+2+1+4+5+10 = 67
INITIAL = {"root": 152, "RobotAsks": 67, "UserAsks": 67}
L_EXPANSION = 152 + 67 + 67  # <L> = Quiz(root) ∧ $root ∨ Quiz(RobotAsks) ∧ $subgame ∨ ...


@pytest.fixture(scope="module")
def quiz():
    return load_domain(QUIZ)


@pytest.fixture(scope="module")
def compiled(quiz):
    hierarchy, world, compiler = build(quiz)
    return hierarchy, world, compiler


def task_named(hierarchy, name):
    (task,) = [t for t in hierarchy.tasks if t.name == name]
    return task


def kb_of(domain, **values: str) -> list[int]:
    """A knowledge base by hand: value indices per variable, index 0 (the default) elsewhere."""
    names = [v.name for v in domain.variables]
    kb = [0] * len(names)
    for name, value in values.items():
        kb[names.index(name)] = domain.variables[names.index(name)].values.index(value)
    return kb


def value_of(domain, kb, name):
    i = [v.name for v in domain.variables].index(name)
    return domain.variables[i].values[kb[i]]


# ------------------------------------------------------------------------------ Table IV


def test_the_quiz_loads(quiz):
    assert quiz.name == "quiz"
    assert [s.name for s in quiz.subtasks] == ["root", "RobotAsks", "UserAsks"]
    assert quiz.root.name == "root"
    assert quiz.focus_variable == "Quiz"
    assert len(quiz.variables) == 18 + sum(v.hidden for v in quiz.variables)


def test_table_iv_observed_variables_and_values(quiz):
    observed = [(v.name, list(v.values)) for v in quiz.observed_variables]
    assert len(observed) == 18
    assert observed == [(name, values) for _, name, values in TABLE_IV]


def test_table_iv_transcription_matches_the_paper_text():
    """Guard the hand transcription above against the paper's own text of Table IV."""
    text = PAPER_TABLE_IV.read_text(encoding="utf-8")
    start = text.index("Table IV. Discretized state variables")
    rows: list[list[str]] = []
    for line in text[start:].splitlines()[3:]:
        if not line.strip():
            break
        cells = line.split("\t")
        if re.match(r"f_(\{\d+\}|\d+)$", cells[0].strip()):
            fid = "f" + cells[0].strip()[2:].strip("{}")
            rows.append([fid, cells[1].strip(), cells[2]])
        else:  # a continuation line of the values
            rows[-1][2] += " " + line.strip()
    paper = [(fid, name, [v.strip() for v in values.split(",") if v.strip()])
             for fid, name, values in rows]
    assert paper == TABLE_IV


def test_subtask_state_variables(quiz):
    assert list(quiz.subtask("root").variables) == ROOT_VARS
    assert list(quiz.subtask("RobotAsks").variables) == CHILD_VARS
    assert list(quiz.subtask("UserAsks").variables) == CHILD_VARS


def test_over_sixty_primitive_actions(quiz):
    assert len(quiz.actions) > 60
    names = [a.name for a in quiz.actions]
    assert len(set(names)) == len(names)


def test_flat_state_action_space_exceeds_10_to_the_12(quiz):
    states, actions = flat_space(quiz)
    expected_states = 1
    for _, _, values in TABLE_IV:
        expected_states *= len(values)
    assert states == expected_states == 496_628_858_880
    assert actions == len(quiz.actions)
    assert states * actions > 10 ** 12


# ------------------------------------------------------------------------------ Appendix A


def test_appendix_a_initial_state_counts(quiz, compiled):
    hierarchy, _, _ = compiled
    for name, count in INITIAL.items():
        states = quiz.initial_states_of(name)
        assert states is not None and len(states) == count, name
        assert len(set(states)) == count, f"{name}: duplicate initial states"
        # compiled to distinct state keys of the subtask's own variables
        assert len(task_named(hierarchy, name).initial_states) == count, name
    # both children are selected from the same $subgame expansion over the same variables
    assert set(quiz.initial_states_of("RobotAsks")) == set(quiz.initial_states_of("UserAsks"))


def test_appendix_a_unfiltered_expansion_of_L(quiz):
    grammar = load_grammar(quiz.grammar_path)
    unchecked = expand_symbol(grammar, "L")
    assert len(unchecked) == L_EXPANSION == 286
    assert count_symbol(grammar, "L") == L_EXPANSION  # the alternatives do not overlap
    checked = expand_symbol(grammar, "L", {v.name: v.values for v in quiz.variables})
    assert checked == unchecked
    by_focus = {}
    for state in unchecked:
        by_focus[state["Quiz"]] = by_focus.get(state["Quiz"], 0) + 1
    assert by_focus == INITIAL
    assert len(expand_symbol(grammar, "root")) == INITIAL["root"]
    assert len(expand_symbol(grammar, "subgame")) == INITIAL["RobotAsks"]


def test_initial_states_use_null_for_unmentioned_variables(quiz):
    root_vars = list(quiz.subtask("root").variables)
    first = dict(zip(root_vars, quiz.initial_states_of("root")[0]))
    # <$root> ::= <Salutation($noneclosing)>: everything else is null, Quiz is selected
    assert first == {**{v: "null" for v in root_vars}, "Quiz": "root", "Salutation": "none"}


# ------------------------------------------------------------------------------ equation (8)


def test_remaining_in_the_same_state_costs_ten_in_every_task(quiz, compiled):
    hierarchy, _, _ = compiled
    kb = kb_of(quiz)
    for task in hierarchy.tasks:
        for a in range(len(task.actions)):
            assert task.reward(a, True, CONTINUE, kb) == -10, (task.name, task.actions[a])
            assert task.reward(a, False, CONTINUE, kb) == 0, (task.name, task.actions[a])


def test_ordinary_acts_give_zero_even_with_a_correct_answer_in_the_state(quiz, compiled):
    hierarchy, _, _ = compiled
    kb = kb_of(quiz, AnswerState="correct")
    rewarded = {"RobotAsks": {"Classify(Answer)"},
                "UserAsks": {"Provide(Answer)", "Provide(Answer,Guess)"}, "root": set()}
    for task in hierarchy.tasks:
        for a, name in enumerate(task.actions):
            expected = 10 if name in rewarded[task.name] else 0
            assert task.reward(a, False, CONTINUE, kb) == expected, (task.name, name)


def test_robot_asks_correct_answer_is_worth_ten(quiz, compiled):
    hierarchy, world, compiler = compiled
    task = task_named(hierarchy, "RobotAsks")
    a = task.actions.index("Classify(Answer)")
    action = task.primitives[a]
    assert quiz.actions[action].name == "Classify(Answer)"
    base = dict(Quiz="RobotAsks", Asker="robot", PlayGame="ready", GameInstructions="provided",
                QuestionState="askedWithAnswers", AnswerState="unclassified", ConfScore="0.8")
    for knows, answer, reward in (("yes", "correct", 10), ("no", "incorrect", 0)):
        kb = kb_of(quiz, **base, knows=knows)
        assert a in task.available(kb)
        before = task.state_key(kb)
        world.execute(action, kb, lambda: 0.5, None)  # Classify(Answer) is deterministic
        assert value_of(quiz, kb, "AnswerState") == answer
        assert task.state_key(kb) != before
        assert task.outcome(kb) == CONTINUE
        assert task.reward(a, False, CONTINUE, kb) == reward
    # classifying an unknown answer as correct is impossible, and an incorrect one pays nothing
    assert task.reward(a, False, CONTINUE, kb_of(quiz, AnswerState="incorrect")) == 0
    assert task.reward(a, False, CONTINUE, kb_of(quiz, AnswerState="unknown")) == 0


@pytest.mark.parametrize("act", ["Provide(Answer)", "Provide(Answer,Guess)"])
def test_user_asks_correct_answer_is_worth_ten(quiz, compiled, act):
    hierarchy, world, compiler = compiled
    task = task_named(hierarchy, "UserAsks")
    a = task.actions.index(act)
    action = task.primitives[a]
    assert quiz.actions[action].name == act
    base = dict(Quiz="UserAsks", Asker="user", PlayGame="ready", GameInstructions="provided",
                QuestionState="askedWithAnswers", AnswerState="unanswered", ConfScore="0.8")
    seen = {}
    for draw in (0.0, 0.999):  # the two ends of the choice between correct and incorrect
        kb = kb_of(quiz, **base)
        assert a in task.available(kb)
        world.execute(action, kb, lambda d=draw: d, None)
        answer = value_of(quiz, kb, "AnswerState")
        assert answer in ("correct", "incorrect")
        seen[answer] = task.reward(a, False, CONTINUE, kb)
    assert seen == {"correct": 10, "incorrect": 0}


def test_reaching_a_terminal_state_of_a_child_is_worth_ten(quiz, compiled):
    hierarchy, _, _ = compiled
    for name in ("RobotAsks", "UserAsks"):
        task = task_named(hierarchy, name)
        goal, terminal = task.pseudo
        assert (goal, terminal) == (0, 10), name
        assert task.outcome(kb_of(quiz, ExpressedScore="yes")) == TERMINAL
        assert task.outcome(kb_of(quiz, GameOver="yes")) == TERMINAL
        assert task.outcome(kb_of(quiz, ExpressedScore="no", GameOver="no")) == CONTINUE
        assert task.outcome(kb_of(quiz)) == CONTINUE
        # the pseudo-reward is not part of the reward passed up to the root
        for a in range(len(task.actions)):
            assert task.reward(a, False, TERMINAL, kb_of(quiz, ExpressedScore="yes")) == 0


def test_the_roots_goal_is_worth_ten(quiz, compiled):
    hierarchy, _, _ = compiled
    root = hierarchy.tasks[0]
    assert root.name == "root"
    goal, terminal = root.pseudo
    assert (goal, terminal) == (10, 0)
    assert root.outcome(kb_of(quiz, Salutation="closing")) == GOAL
    for value in ("null", "none", "greeting", "withName", "regreeting"):
        assert root.outcome(kb_of(quiz, Salutation=value)) == CONTINUE
    assert all(root.reward(a, False, GOAL, kb_of(quiz, Salutation="closing")) == 0
               for a in range(len(root.actions)))


# ------------------------------------------------------------------------------ end to end

EPISODES = 300


@pytest.fixture(scope="module")
def runs(quiz):
    return {control: train(quiz, TrainConfig(control=control, world="declared",
                                             episodes=EPISODES, seed=1))
            for control in ("flexible", "strict")}


def test_both_controls_train_in_the_declared_world(runs):
    for control, result in runs.items():
        assert len(result.curve) == EPISODES, control
        assert [r.episode for r in result.curve] == list(range(1, EPISODES + 1))
        assert sum(r.success for r in result.curve) > EPISODES // 2, control
        assert result.primitive_steps == sum(r.steps for r in result.curve)


def test_only_flexible_control_makes_flexible_transitions(runs):
    flexible, strict = runs["flexible"].curve, runs["strict"].curve
    assert sum(r.case1 for r in flexible) > 0
    assert sum(r.case2 for r in flexible) > 0
    assert all(r.case1 == 0 and r.case2 == 0 for r in strict)


def test_state_spaces_grow_only_under_flexible_control(quiz, runs):
    initial = sum(INITIAL[s.name] * len(t.actions)
                  for s, t in zip(quiz.subtasks, runs["strict"].learner.tasks))
    assert {r.state_actions for r in runs["strict"].curve} == {initial}
    assert runs["flexible"].curve[-1].state_actions > initial
    assert runs["strict"].curve[-1].unseen_states > 0  # counted, though not added


def test_same_seed_same_curve(quiz, runs):
    for control, result in runs.items():
        again = train(quiz, TrainConfig(control=control, world="declared",
                                        episodes=EPISODES, seed=1))
        assert again.curve_dicts() == result.curve_dicts(), control
    other = train(quiz, TrainConfig(control="flexible", world="declared",
                                    episodes=EPISODES, seed=2))
    assert other.curve_dicts() != runs["flexible"].curve_dicts()


# ------------------------------------------------------------------------------ events' ends
def _react(quiz, compiled, subtask, **values):
    hierarchy, world, _ = compiled
    kb = kb_of(quiz, **values)
    world.react(task_named(hierarchy, subtask).index, kb, lambda: 0.0, None)  # every event fires
    return kb


ROUND_OVER = dict(Quiz="RobotAsks", Salutation="regreeting", PlayGame="ready",
                  Instructions="provided", Asker="robot", QuizGame="played",
                  GameInstructions="provided", QuestionState="confirmed", MaxQuestions="yes",
                  GameScore="good", ExpressedScore="yes", GlobalGameScore="unprovided",
                  rounds="2", wants="stop", insist="I want to stop playing.")


def test_giving_up_stopping_after_the_round_leads_to_another_round_from_the_root(quiz, compiled):
    kb = _react(quiz, compiled, "RobotAsks", **ROUND_OVER)
    assert value_of(quiz, kb, "wants") == "none"
    assert value_of(quiz, kb, "QuizGame") == "keepPlaying"
    hierarchy = compiled[0]
    assert task_named(hierarchy, "RobotAsks").outcome(kb) != CONTINUE  # the round is over
    kb[[v.name for v in quiz.variables].index("Quiz")] = 0  # back at the root
    root = task_named(hierarchy, "root")
    assert {root.actions[a] for a in root.available(kb)} >= {"Provide(NewRound)"}


def test_giving_up_stopping_during_the_round_goes_on_with_it(quiz, compiled):
    kb = _react(quiz, compiled, "RobotAsks", **{**ROUND_OVER, "QuizGame": "stopPlaying",
                                                "MaxQuestions": "no", "GameScore": "null",
                                                "ExpressedScore": "null", "rounds": "1"})
    assert value_of(quiz, kb, "QuizGame") == "playing"
    assert value_of(quiz, kb, "GlobalGameScore") == "null"


STOPPED = dict(Quiz="root", Salutation="regreeting", PlayGame="ready", Instructions="provided",
               Asker="robot", QuizGame="stopPlaying", GlobalGameScore="provided", rounds="1",
               wants="none", resumed="no")


def test_a_person_may_resume_before_goodbye(quiz, compiled):
    kb = _react(quiz, compiled, "root", **STOPPED)
    assert value_of(quiz, kb, "QuizGame") == "playing" and value_of(quiz, kb, "resumed") == "yes"


def test_nobody_resumes_after_goodbye(quiz, compiled):
    kb = _react(quiz, compiled, "root", **{**STOPPED, "Salutation": "closing", "GameOver": "yes"})
    assert value_of(quiz, kb, "QuizGame") == "stopPlaying" and value_of(quiz, kb, "resumed") == "no"
