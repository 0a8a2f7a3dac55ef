"""world/declaredperson.py: the declared person's own variables and which events only keep
them (bookkeeping: they run after every fitted step too), by hand on the quiz."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from flexhrl_cli.domain import load_domain
from flexhrl_cli.world.declaredperson import is_bookkeeping, own_variables

QUIZ = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"


def test_the_quiz_persons_own_variables_by_hand():
    # hidden ones, without the logged counters (asked, right, rounds: T models them)
    assert own_variables(load_domain(QUIZ)) == {"name", "insist", "wants", "resumed", "knows"}


def test_only_an_event_that_says_nothing_and_sets_only_own_variables_is_bookkeeping():
    domain = load_domain(QUIZ)
    own = own_variables(domain)
    met = next(e for e in domain.events if e.name == "request met")
    assert is_bookkeeping(met, own)  # wants: none, insist: -
    forget = met.effects[0]
    says = replace(met, effects=(replace(forget, act="Accept"),))
    observed = replace(met, effects=(replace(forget, assignments=(("Asker", "robot"),)),))
    logged = replace(met, effects=(replace(forget, assignments=(("asked", "0"),)),))
    assert not is_bookkeeping(says, own)
    assert not is_bookkeeping(observed, own)
    assert not is_bookkeeping(logged, own)
    assert [e.name for e in domain.events if is_bookkeeping(e, own)] == ["request met"] * 3
