"""Sub-dialogue templates: expansion, equivalence with a hand-written domain, and errors that
name both the template and the instance."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from flexhrl_cli.errors import SpecError
from flexhrl_cli.domain import load_domain
from flexhrl_cli.domain.model import BetaEffect, ChooseEffect, SetEffect

ROOT = Path(__file__).resolve().parents[2]
BOOKING = ROOT / "domains" / "booking.yaml"

TEMPLATED = """\
name: slots
variables:
  topic: [none, A, B]
templates:
  slot:
    parameters: [S, choices, p]
    variables:
      "{S}": [empty, done]
      "want-{S}": {values: "{choices}", hidden: true}
    start:
      - uniform: {"want-{S}": all}
    actions:
      "ask-{S}":
        say: "Which {S}? ({name})"
        precondition: "{S} == empty"
        effects: [{set: {"{S}": done}, user: "{want-{S}}"}]
    subtask:
      variables: ["{S}"]
      actions: ["ask-{S}"]
      goal: "{S} == done"
      rewards: {turn: -1}
    events:
      - {probability: "{p}", when: "topic != {name}", effects: [{set: {topic: "{name}"}}]}
    transitions:
      - {when: "topic == {name}", to: "{name}"}
subtasks:
  root:
    variables: [x, y]
    actions: [A, B]
  A: {template: slot, with: {S: x, choices: [one, two], p: 0.25}}
  B: {template: slot, with: {S: y, choices: [red, green, blue], p: 0.5}}
"""

HANDWRITTEN = """\
name: slots
variables:
  topic: [none, A, B]
  x: [empty, done]
  want-x: {values: [one, two], hidden: true}
  y: [empty, done]
  want-y: {values: [red, green, blue], hidden: true}
start:
  - uniform: {want-x: all}
  - uniform: {want-y: all}
actions:
  ask-x: {say: "Which x? (A)", precondition: "x == empty", effects: [{set: {x: done}, user: "{want-x}"}]}
  ask-y: {say: "Which y? (B)", precondition: "y == empty", effects: [{set: {y: done}, user: "{want-y}"}]}
subtasks:
  root:
    variables: [x, y]
    actions: [A, B]
  A: {variables: [x], actions: [ask-x], goal: "x == done", rewards: {turn: -1}}
  B: {variables: [y], actions: [ask-y], goal: "y == done", rewards: {turn: -1}}
events:
  - {probability: 0.25, when: "topic != A", effects: [{set: {topic: A}}]}
  - {probability: 0.5, when: "topic != B", effects: [{set: {topic: B}}]}
transitions:
  - {when: "topic == A", to: A}
  - {when: "topic == B", to: B}
"""


def write(tmp_path: Path, text: str, name: str = "slots.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def line_of(text: str, fragment: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


def error(tmp_path: Path, old: str, new: str, text: str = TEMPLATED) -> tuple[str, str]:
    assert text.count(old) == 1, old
    changed = text.replace(old, new)
    with pytest.raises(SpecError) as info:
        load_domain(write(tmp_path, changed))
    return str(info.value), changed


def _plain(domain):
    """The parts of a domain that must not depend on how it was written."""
    subtasks = tuple(dataclasses.replace(s, template=None) for s in domain.subtasks)
    return (domain.variables, domain.actions, subtasks, domain.start, domain.events,
            domain.transitions)


def test_a_templated_domain_equals_its_handwritten_expansion(tmp_path):
    templated = load_domain(write(tmp_path, TEMPLATED))
    handwritten = load_domain(write(tmp_path, HANDWRITTEN, "hand.yaml"))
    assert _plain(templated) == _plain(handwritten)
    assert [s.template for s in templated.subtasks] == [None, "slot", "slot"]
    assert [s.template for s in handwritten.subtasks] == [None, None, None]


def test_instances_record_what_they_added(tmp_path):
    domain = load_domain(write(tmp_path, TEMPLATED))
    a, b = domain.instances
    assert (a.name, a.template, a.variables, a.actions, a.events, a.transitions) == (
        "A", "slot", ("x", "want-x"), ("ask-x",), 1, 1)
    assert dict(b.binding) == {"S": "y", "choices": "[red, green, blue]", "p": "0.5"}


def test_whole_value_parameters_keep_their_type(tmp_path):
    domain = load_domain(write(tmp_path, TEMPLATED))
    assert domain.variable("want-y").values == ("red", "green", "blue")  # a list
    assert [e.probability for e in domain.events] == [0.25, 0.5]          # numbers


def test_parameters_are_substituted_in_keys(tmp_path):
    domain = load_domain(write(tmp_path, TEMPLATED))
    effect = domain.action("ask-y").effects[0]
    assert isinstance(effect, SetEffect) and effect.assignments == (("y", "done"),)


def test_family_parameters_are_substituted_in_keys_too(tmp_path):
    text = """\
name: fam
variables:
  a: [no, yes]
  b: [no, yes]
actions:
  fill:
    parameters: {V: [a, b]}
    effects: [{set: {"{V}": yes}}]
subtasks:
  root: {variables: [a, b], actions: ["fill(*)"]}
"""
    domain = load_domain(write(tmp_path, text))
    assert domain.action("fill(b)").effects[0].assignments == (("b", "yes"),)


def test_the_hash_follows_the_instances(tmp_path):
    one = load_domain(write(tmp_path, TEMPLATED)).spec_hash
    two = load_domain(write(tmp_path, TEMPLATED.replace("p: 0.25", "p: 0.3"))).spec_hash
    assert one != two


def test_booking_uses_one_template_for_three_sub_dialogues():
    domain = load_domain(BOOKING)
    assert [s.name for s in domain.subtasks] == ["root", "Day", "Time", "Party"]
    assert [s.template for s in domain.subtasks] == [None, "slot", "slot", "slot"]
    assert [a.name for a in domain.actions] == ["book"] + [
        f"{verb}-{s}" for s in ("day", "time", "party") for verb in ("ask", "confirm", "accept")]
    assert domain.variable("want-party").values == ("two", "four", "six")
    assert domain.variable("conf-time").bins == (("low", 0.4), ("medium", 0.7), ("high", 1.0))
    ask = domain.action("ask-time").effects
    assert isinstance(ask[1], ChooseEffect) and ask[1].target == "right-time"
    assert isinstance(ask[2], BetaEffect) and ask[2].target == "conf-time"
    assert [t.target for t in domain.transitions] == ["Day", "Time", "Party"]
    assert domain.focus_values == (("root", "none"),)
    assert domain.warnings == ()


def test_info_and_validate_show_the_expansion(capsys):
    from flexhrl_cli.render.console import out
    from flexhrl_cli.render.info import hierarchy_tree, print_validation

    domain = load_domain(BOOKING)
    print_validation(domain)
    with out.capture() as captured:
        out.print(hierarchy_tree(domain))
    text = capsys.readouterr().out + captured.get()
    assert "subtask Time = template slot(S=time, label=time, choices=[7pm, 8pm, 9pm])" in " ".join(
        text.split())
    assert "ask-time, confirm-time, accept-time" in text
    assert "Party  (template slot: S=party" in text


# -- errors: every one names the file, the line and key path, the template and the instance ----

def test_an_error_inside_a_template_names_template_and_instance(tmp_path):
    message, text = error(tmp_path, 'precondition: "{S} == empty"',
                          'precondition: "{S} == emtpy"')
    where = f"slots.yaml:{line_of(text, 'emtpy')} templates.slot.actions.ask-{{S}}.precondition"
    assert where in message
    assert f"template 'slot', instance 'A' at {tmp_path / 'slots.yaml'}:" \
           f"{line_of(text, '  A: {template')} subtasks.A" in message
    assert "emtpy" in message


def test_the_instance_whose_values_break_the_template_is_named(tmp_path):
    message, text = error(tmp_path, "choices: [red, green, blue]", "choices: [red, red]")
    assert f"slots.yaml:{line_of(text, 'want-{S}')} templates.slot.variables.want-{{S}}.values" \
        in message
    assert "instance 'B'" in message and "duplicate value" in message


def test_names_without_a_parameter_clash_between_instances(tmp_path):
    message, text = error(tmp_path, '"ask-{S}":\n', '"ask":\n')
    assert "templates.slot.actions.ask" in message
    assert "declared twice (in instance 'A' too)" in message and "instance 'B'" in message


@pytest.mark.parametrize("old, new, path, fragment", [
    ("{template: slot, with: {S: x,", "{template: slots, with: {S: x,", "subtasks.A.template",
     "'slot' (did you mean it?)"),
    (", p: 0.25}}", "}}", "subtasks.A.with", "does not give parameter 'p'"),
    ("p: 0.25}}", "p: 0.25, q: 1}}", "subtasks.A.with.q", "has no parameter 'q'"),
    ("{template: slot, with: {S: x,", "{template: slot, width: {S: x,", "subtasks.A.width",
     "unknown key 'width'"),
    ("choices: [one, two]", "choices: [one, [two]]", "subtasks.A.with.choices[1]",
     "a value or a list of values"),
    ("parameters: [S, choices, p]", "parameters: [S, choices, p, name]",
     "templates.slot.parameters[3]", "given by every instance"),
    ("parameters: [S, choices, p]", "parameters: [S, choices, p, T]", "templates.slot.parameters",
     "never used"),
    ('say: "Which {S}? ({name})"', 'say: "Which {S}? ({choices})"',
     "templates.slot.actions.ask-{S}.say", "a list parameter must be a whole value"),
    ('"want-{S}": {values', '"want-{choices}": {values', "templates.slot.variables.want-{choices}",
     "cannot be part of a key"),
    ("      goal:", "      parameters: {L: [a]}\n      goal:", "templates.slot.subtask.parameters",
     "may not have 'parameters'"),
    ("subtasks:\n  root:", "actions:\n  ask-x: {}\nsubtasks:\n  root:", "templates.slot.actions.ask-{S}",
     "the domain declares it too"),
])
def test_template_errors(tmp_path, old, new, path, fragment):
    message, _ = error(tmp_path, old, new)
    assert f" {path}" in message and fragment in message
    assert message.startswith(str(tmp_path / "slots.yaml") + ":")


def test_a_template_never_instantiated_is_an_error(tmp_path):
    text = TEMPLATED.replace("templates:\n", "templates:\n  unused:\n    parameters: [Z]\n"
                             "    subtask: {variables: [topic], actions: [\"{Z}\"]}\n")
    with pytest.raises(SpecError, match=r"slots.yaml:5 templates.unused: template is never"):
        load_domain(write(tmp_path, text))


def test_a_domain_without_templates_is_unchanged(tmp_path):
    domain = load_domain(write(tmp_path, HANDWRITTEN))
    assert domain.instances == ()
