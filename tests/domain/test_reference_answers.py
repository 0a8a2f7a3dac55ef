"""The questions docs/domain-spec.md answers ("Questions the reference answers"), one test each:
G rules may read hidden variables; G is consulted after an action that reached its own subtask's
goal; several events in one turn; a bare word that is also a variable's name."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.engine.learner import FlexHSMQ
from flexhrl_cli.domain import load_domain
from flexhrl_cli.world.world import build, kb_radices

ROOT = Path(__file__).resolve().parents[2]
DOMAIN_SPEC = ROOT / "docs" / "domain-spec.md"

ERRANDS = """\
name: errands
discount: 0.9
variables:
  hotel: [todo, done]
  taxi: [todo, done]
  topic: [none, hotel, taxi]
  wants: {values: [hotel, taxi], hidden: true}
  x: [a, b, c]
start: [{uniform: {wants: all}}]
actions:
  book: {effects: [{set: {hotel: done}}]}
  call: {effects: [{set: {taxi: done}}]}
subtasks:
  root:
    variables: [hotel, taxi]
    actions: [Hotel, Taxi]
    goal: "hotel == done and taxi == done"
  Hotel: {variables: [hotel], actions: [book], goal: "hotel == done"}
  Taxi: {variables: [taxi], actions: [call], goal: "taxi == done"}
transitions:
  - {from: [Hotel], when: "taxi == todo and wants == 'taxi'", to: Taxi}   # reads a hidden variable
events:
  - {name: first, probability: 1.0, when: "x == a", effects: [{set: {x: b}}]}
  - {name: second, probability: 1.0, when: "x == b", effects: [{set: {x: c}}]}
"""


def load(tmp_path: Path, text: str = ERRANDS, name: str = "errands.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return load_domain(path)


def kb_of(domain, **values) -> list[int]:
    return [v.values.index(values.get(v.name, v.values[0])) for v in domain.variables]


class Flexible:
    """A trace that keeps the flexible transitions and the subtasks' ends."""

    def __init__(self) -> None:
        self.events: list[tuple] = []

    def push(self, task, depth, kb, reason):
        self.events.append(("push", task))

    def pop(self, task, depth, kb, reason):
        self.events.append(("pop", task, reason))

    def step(self, task, kb_before, action, said_system, said):
        self.events.append(("step", task, action))

    def flexible(self, case, source, target, interrupted):
        self.events.append(("flexible", case, source, target))


def test_the_reference_answers_each_question():
    text = DOMAIN_SPEC.read_text(encoding="utf-8")
    section = text[text.index("## Questions the reference answers"):]
    for heading in ("May G rules read hidden variables?",
                    "Is G consulted after an action that reached its own subtask's goal?",
                    "Several events in one turn",
                    "A bare word that is also a variable's name"):
        assert f"### {heading}" in section


def test_g_rules_may_read_hidden_variables(tmp_path):
    domain = load(tmp_path)
    _, world, _ = build(domain)
    u = np.random.default_rng(0).random
    hotel, taxi = 1, 2
    assert world.focus(hotel, kb_of(domain, wants="taxi"), u) == taxi
    assert world.focus(hotel, kb_of(domain, wants="hotel"), u) == hotel


def test_g_is_consulted_after_an_action_that_reached_its_own_goal(tmp_path):
    domain = load(tmp_path)
    hierarchy, world, _ = build(domain)
    learner = FlexHSMQ(hierarchy, world, flexible=True, alpha=0.1,
                       rng=np.random.default_rng(1), max_steps=20,
                       kb_radices=kb_radices(domain))
    seen = []
    for _ in range(20):
        trace = Flexible()
        learner.run_episode(1.0, trace=trace)
        seen.append(trace.events)
    # some dialogue starts with Hotel, whose only action `book` reaches Hotel's goal; the user
    # wants the taxi: G moves the focus to Taxi (case 2) before Hotel ends
    hotel_first = [e for e in seen if e[1] == ("push", 1)]
    assert hotel_first
    for events in hotel_first:
        if ("flexible", 2, 1, 2) in events:
            at = events.index(("flexible", 2, 1, 2))
            assert events[at - 1] == ("step", 1, 0)          # right after `book`
            assert events[at + 1] == ("push", 2)             # Taxi runs ...
            assert ("pop", 1, "goal") not in events[:at]     # ... before Hotel has ended
            break
    else:
        pytest.fail("no dialogue made the transition")


def test_several_events_in_one_turn_fire_in_order_each_seeing_the_last(tmp_path):
    domain = load(tmp_path)
    _, world, _ = build(domain)
    kb = kb_of(domain)
    world.react(0, kb, np.random.default_rng(0).random, None)
    assert domain.variables[4].values[kb[4]] == "c"           # first a -> b, then second b -> c
    swapped = ERRANDS.replace("  - {name: first", "  - {name: second, probability: 1.0, when: "
                              "\"x == b\", effects: [{set: {x: c}}]}\n  - {name: first", 1)
    swapped = swapped[:swapped.rindex("  - {name: second")]
    domain = load(tmp_path, swapped)
    _, world, _ = build(domain)
    kb = kb_of(domain)
    world.react(0, kb, np.random.default_rng(0).random, None)
    assert domain.variables[4].values[kb[4]] == "b"           # second was tried before first


def test_each_event_draws_its_own_probability(tmp_path):
    text = ERRANDS.replace("{name: first, probability: 1.0, when: \"x == a\", effects: "
                           "[{set: {x: b}}]}", "{probability: 0.5, effects: [{set: {hotel: done}}]}")
    text = text.replace("{name: second, probability: 1.0, when: \"x == b\", effects: "
                        "[{set: {x: c}}]}", "{probability: 0.5, effects: [{set: {taxi: done}}]}")
    domain = load(tmp_path, text)
    _, world, _ = build(domain)
    u = np.random.default_rng(5).random
    both = one = 0
    for _ in range(4000):
        kb = kb_of(domain)
        world.react(0, kb, u, None)
        both += kb[0] == 1 and kb[1] == 1
        one += (kb[0] == 1) != (kb[1] == 1)
    assert abs(both / 4000 - 0.25) < 0.03 and abs(one / 4000 - 0.5) < 0.03


def test_a_bare_word_that_is_a_variable_warns_with_file_and_line(tmp_path, capsys):
    text = ERRANDS.replace('goal: "hotel == done"}', 'goal: "hotel == done", '
                           'precondition: "topic != hotel"}')
    domain = load(tmp_path, text)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "topic != hotel" in t)
    assert len(domain.warnings) == 1
    warning = domain.warnings[0]
    assert warning.startswith(f"{tmp_path / 'errands.yaml'}:{line} subtasks.Hotel.precondition:")
    assert "the bare word 'hotel' is read as the variable hotel, not as the value 'hotel' of " \
           "topic" in warning
    assert capsys.readouterr().err == f"warning: {warning}\n"


@pytest.mark.parametrize("condition, warns", [
    ('"topic != \\"hotel\\""', False),        # quoted: the value
    ('"topic in [none, hotel]"', True),       # membership too
    ('"hotel == topic"', True),               # either side
    ('"hotel == done"', False),               # a variable compared with its own values
])
def test_which_bare_words_warn(tmp_path, condition, warns):
    text = ERRANDS.replace('goal: "hotel == done"}', f'goal: "hotel == done", '
                           f'precondition: {condition}}}')
    assert bool(load(tmp_path, text).warnings) == warns


def test_a_repeated_warning_is_given_once(tmp_path):
    text = ERRANDS.replace("  - {name: first, probability: 1.0, when: \"x == a\"",
                           "  - {name: first, probability: 1.0, when: \"x == a and topic != taxi"
                           " and topic != taxi\"")
    assert len(load(tmp_path, text).warnings) == 1
