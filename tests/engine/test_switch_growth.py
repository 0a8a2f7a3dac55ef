"""Growth that measures switching, on the quiz in its declared world: the switch state-actions
are zero when nobody switches (the people's switching events 0-3 off) and positive when they
do; the states outside S_0 are counted alike under both controls."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment.train import TrainConfig, train

QUIZ = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"
SWITCHING_OFF = tuple(f"events.{i}.probability=0" for i in range(4))
EPISODES = 400


@pytest.fixture(scope="module")
def runs():
    out = {}
    for switching in ("on", "off"):
        domain = load_domain(QUIZ, overrides=() if switching == "on" else SWITCHING_OFF)
        assert [e.name for e in domain.events[:4]] == ["let me ask", "you ask me", "stop",
                                                       "resume"]
        for control in ("flexible", "strict"):
            result = train(domain, TrainConfig(control=control, episodes=EPISODES, seed=1))
            out[switching, control] = result
    return out


def test_no_switching_adds_nothing(runs):
    flexible, strict = runs["off", "flexible"], runs["off", "strict"]
    assert sum(r.case1 + r.case2 for r in flexible.curve) == 0
    assert flexible.learner.switch_state_actions() == 0
    assert {r.switch_state_actions for r in flexible.curve} == {0}
    # nobody switches: both controls take the same dialogues and meet the same states
    assert flexible.learner.outside_state_actions() == strict.learner.outside_state_actions() > 0
    assert [s.unseen for s in flexible.learner.spaces] == [s.unseen for s in strict.learner.spaces]


def test_switching_adds_states_under_flexible_control_only(runs):
    flexible, strict = runs["on", "flexible"], runs["on", "strict"]
    assert flexible.learner.switch_state_actions() > 0
    assert flexible.curve[-1].switch_state_actions == flexible.learner.switch_state_actions()
    assert strict.learner.switch_state_actions() == 0
    assert strict.learner.outside_state_actions() > 0  # counted, though a static space
    assert strict.curve[-1].state_actions == strict.curve[0].state_actions
    for space in flexible.learner.spaces:
        assert space.switch <= space.unseen
