"""simulate's traces in the order things happened (issue 23, item 7): the user turn before the
flexible transition it causes, and a speaker on every line of the state layout."""

from __future__ import annotations

from pathlib import Path

import pytest
from rich.console import Console

from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment.simulate import Dialogue, Row, run_dialogues
from flexhrl_cli.experiment.train import TrainConfig, train
from flexhrl_cli.render.dialogue import conversation_table, dialogue_table

BOOKING = Path(__file__).resolve().parents[2] / "domains" / "booking.yaml"


def text(table) -> list[str]:
    console = Console(width=250, record=True, color_system=None)
    console.print(table)
    return [line for line in console.export_text().splitlines() if line.strip()]


@pytest.fixture(scope="module")
def switching() -> list[Dialogue]:
    """Booking dialogues in which the customer switched sub-dialogues."""
    domain = load_domain(BOOKING)
    learner = train(domain, TrainConfig(seed=0)).learner
    dialogues, _ = run_dialogues(learner, domain, 200, record=5, only_flexible=True)
    assert dialogues
    return dialogues


def test_the_turn_comes_before_the_transition_it_causes() -> None:
    row = Row("ask", "day(none)", "askDay", [("system", "Which day?", "Ask(Day)"),
                                            ("user", "Actually, the time first.", "Switch")],
              after="case 2: time is not on the stack")
    push = Row("ask", "day(none)", "time", stack="push time  (flexible, case 2)")
    lines = text(conversation_table(Dialogue([row, push], 0.0, 1, True, 0, 1), 1))
    order = [i for key in ("Which day?", "Actually, the time", "case 2: time is not",
                           "push time") for i, line in enumerate(lines) if key in line]
    assert order == sorted(order) and len(order) == 4, lines
    state = " ".join(text(dialogue_table(Dialogue([row, push], 0.0, 1, True, 0, 1), 1)))
    assert state.index("Actually, the time") < state.index("case 2: time is not")


def test_every_flexible_transition_follows_the_turns_that_caused_it(switching) -> None:
    """In the conversation layout, the last turn above each transition a row's turns caused is
    that row's last turn (usually the customer's switch), not one of a later row."""
    seen = 0
    for dialogue in switching:
        lines = text(conversation_table(dialogue, 1))
        cursor = 0
        for row in dialogue.rows:
            turns = [said for _, said, _ in row.utterances if said]
            if not row.after or not turns:
                continue
            at = next(i for i in range(cursor, len(lines)) if row.after[:30] in lines[i])
            spoken = [ln for ln in lines[cursor:at] if ln.lstrip("│ ").startswith(
                ("User", "Robot"))]
            assert spoken and turns[-1][:25] in spoken[-1], (row, lines[cursor:at + 1])
            cursor, seen = at + 1, seen + 1
    assert seen


def test_a_speaker_on_every_line_of_the_state_layout(switching) -> None:
    row = Row("ask", "day(none)", "askDay", [("system", "Which day?", "Ask(Day)"),
                                            ("user", "Friday.", "Provide(Day)")])
    body = "\n".join(text(dialogue_table(Dialogue([row], 0.0, 1, True, 0, 0), 1)))
    assert "Robot: Which day?" in body and "User: Friday." in body
    for dialogue in switching:
        body = "\n".join(text(dialogue_table(dialogue, 1)))
        said = [u for row in dialogue.rows for u in row.utterances if u[1]]
        assert body.count("Robot: ") + body.count("User: ") == len(said)
