"""The validating loader: the taxi, the documented example, and every way a domain can be wrong.

Each bad-input test starts from ``VALID`` (a small domain that loads), breaks one thing and checks
that the :class:`SpecError` names the file, the line and the key path of the problem.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from flexhrl_cli.errors import FlexHRLError, GrammarError, SpecError
from flexhrl_cli.domain import load_domain
from flexhrl_cli.domain.model import ChooseEffect, CopyEffect, MoveEffect, SetEffect, UniformEffect

ROOT = Path(__file__).resolve().parents[2]
TAXI = ROOT / "domains" / "taxi.yaml"
DOMAIN_SPEC = ROOT / "docs" / "domain-spec.md"

VALID = """\
format: 1
name: toy
discount: 0.9
variables:
  answer: [yes, no, unknown]
  asked: [unasked, done]
  loc: {grid: {width: 4, height: 3}}
  truth: {values: [yes, no], hidden: true}
maps:
  home: {start: "0,0", end: "3,2"}
start:
  - set: {answer: unknown, asked: unasked}
  - choose: {truth: {yes: 0.5, no: 0.5}}
  - uniform: {loc: all}
success: "answer == truth"
actions:
  ask:
    precondition: "asked == unasked"
    effects:
      - copy: {answer: truth}
        p: 0.8
        otherwise: other
        among: [yes, no]
        user: "{truth}"
      - set: {asked: done}
  step:
    parameters: {D: [north, east]}
    effects: [{move: {loc: "{D}"}, p: 0.9, otherwise: neighbour}]
  bye: {say: "Bye."}
subtasks:
  root:
    variables: [answer, asked]
    actions: [ask, drive, bye]
    goal: "answer == truth and asked == done"
    q: tabular
    rewards:
      step: -1
      rules: [{when: "answer == unknown", value: -2, actions: [bye]}]
  drive:
    variables: [loc, asked]
    actions: ["step(north)", "step(east)"]
    goal: "loc == home[end]"
    q: {features: [loc, [loc, asked]]}
    rewards: {same_state: -1, terminal: 0}
events:
  - probability: 0.1
    subtasks: [drive]
    when: "asked in [unasked]"
    effects: [{copy: {answer: truth}, p: 0.8}]
transitions:
  - {from: [drive], when: "answer != unknown", to: root, probability: 1.0}
"""


def write(tmp_path: Path, text: str, name: str = "toy.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def broken(tmp_path: Path, old: str, new: str, name: str = "toy.yaml") -> tuple[Path, str]:
    assert VALID.count(old) == 1, f"{old!r} must occur exactly once in VALID"
    text = VALID.replace(old, new)
    return write(tmp_path, text, name), text


def line_of(text: str, pattern: str) -> int:
    """The 1-based line of the first line matching ``pattern`` (a regular expression)."""
    for number, line in enumerate(text.splitlines(), start=1):
        if re.search(pattern, line):
            return number
    raise AssertionError(f"no line matches {pattern!r}")


def spec_error(path: Path, **kwargs) -> SpecError:
    with pytest.raises(SpecError) as info:
        load_domain(path, **kwargs)
    return info.value


# -- what loads ---------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def taxi():
    return load_domain(TAXI)


def test_taxi_hierarchy(taxi):
    assert [s.name for s in taxi.subtasks] == [
        "root", "get", "put", "nav(R)", "nav(B)", "nav(G)", "nav(Y)", "where", "pay"]
    assert taxi.root.name == "root"
    assert taxi.subtask("get").actions == ("nav(R)", "nav(B)", "nav(G)", "nav(Y)", "pickup")
    assert {taxi.subtask(f"nav({x})").family for x in "RBGY"} == {"nav"}
    assert taxi.subtask("nav(G)").goal.text == "taxiLoc == landmark[G]"


def test_taxi_initial_states_from_the_grammar(taxi):
    counts = {s.name: taxi.initial_states_of(s.name) for s in taxi.subtasks}
    assert {k: len(v) for k, v in counts.items() if v is not None} == {
        "root": 114, "get": 250, "put": 1000, "where": 9, "pay": 12}
    assert all(counts[f"nav({x})"] is None for x in "RBGY")  # no grammar symbol: full product
    assert taxi.grammar_path == str((ROOT / "grammars" / "taxi.cfg").resolve())


def test_taxi_variables_and_q(taxi):
    assert [v.name for v in taxi.observed_variables] == [
        "taxiLoc", "passengerLoc", "passengerDest", "destination", "payment", "salutation",
        "confScore"]
    assert taxi.variable("taxiLoc").grid == (10, 5)
    assert taxi.variable("changedMind").values == ("no", "yes")
    assert taxi.subtask("root").q.kind == "tabular" and not taxi.subtask("root").q.bias
    assert taxi.subtask("where").q.templates == (("destination",), ("confScore",))
    assert taxi.subtask("where").q.bias


def test_valid_toy_loads(tmp_path):
    domain = load_domain(write(tmp_path, VALID))
    assert [s.name for s in domain.subtasks] == ["root", "drive"]
    assert [a.name for a in domain.actions] == ["ask", "step(north)", "step(east)", "bye"]
    assert domain.subtask("drive").actions == ("step(north)", "step(east)")
    assert domain.subtask("drive").q.templates == (("loc",), ("loc", "asked"))
    assert domain.action("step(east)").effects == (MoveEffect("loc", "east", 0.9),)
    kinds = [type(e) for e in domain.start]
    assert kinds == [SetEffect, ChooseEffect, UniformEffect]
    copy = domain.action("ask").effects[0]
    assert isinstance(copy, CopyEffect) and copy.among == ("yes", "no") and copy.user == "{truth}"
    assert domain.discount == 0.9 and domain.success.text == "answer == truth"
    assert domain.initial_states == () and domain.grammar_path is None


def test_defaults(tmp_path):
    domain = load_domain(write(tmp_path, "name: d\nvariables: {x: [a, b]}\nactions: {go: }\n"
                                         "subtasks: {top: {variables: [x], actions: [go]}}\n"))
    assert domain.discount == 0.95 and domain.max_steps == 1000 and domain.success is None
    assert domain.learning.episodes == 2000 and domain.learning.alpha == 0.1
    assert domain.subtask("top").q.kind == "linear" and domain.subtask("top").q.bias
    assert domain.subtask("top").rewards.goal == 0.0 and domain.description == ""


def test_root_learning_and_episode_keys(tmp_path):
    text = VALID.replace("format: 1\n", "format: 1\nroot: root\nepisode: {max_steps: 50}\n"
                         "learning: {episodes: 10, alpha: 0.5, epsilon: {end: 0.1, decay: 0.5}}\n"
                         ).replace(
        "  root:\n", "  helper:\n    variables: []\n    actions: [bye]\n  root:\n").replace(
        "[ask, drive, bye]", "[ask, drive, helper]")
    domain = load_domain(write(tmp_path, text))
    assert [s.name for s in domain.subtasks] == ["root", "helper", "drive"]
    assert domain.max_steps == 50 and domain.learning.episodes == 10
    assert (domain.learning.alpha, domain.learning.epsilon_start, domain.learning.epsilon_end,
            domain.learning.epsilon_decay) == (0.5, 1.0, 0.1, 0.5)


def test_yaml_12_booleans_yes_and_no_stay_strings(tmp_path):
    domain = load_domain(write(tmp_path, VALID.replace(
        "  asked: [unasked, done]", "  asked: [unasked, done]\n  switch: [on, off, true, no]")))
    assert domain.variable("answer").values == ("yes", "no", "unknown")
    assert domain.variable("truth").values == ("yes", "no")
    assert domain.variable("switch").values == ("on", "off", "true", "no")
    assert dict(domain.start[1].distribution) == {"yes": 0.5, "no": 0.5}


def test_documented_example_loads(tmp_path):
    """The first ```yaml block of docs/domain-spec.md is a complete domain: it must load."""
    match = re.search(r"^```yaml\n(.*?)^```", DOMAIN_SPEC.read_text(encoding="utf-8"),
                      re.MULTILINE | re.DOTALL)
    assert match, "docs/domain-spec.md has no ```yaml block"
    domain = load_domain(write(tmp_path, match.group(1), "example.yaml"))
    assert len(domain.subtasks) == 2
    assert domain.root.name == domain.subtasks[0].name


# -- files and YAML -----------------------------------------------------------------------------

def test_missing_file(tmp_path):
    path = tmp_path / "absent.yaml"
    error = spec_error(path)
    assert error.where == str(path) and "not found" in error.message


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"name: caf\xe9\n")
    error = spec_error(path)
    assert error.where == f"{path}:1" and "not valid UTF-8" in error.message  # with its line


def test_yaml_syntax_error_names_line_and_column(tmp_path):
    path, text = broken(tmp_path, '  bye: {say: "Bye."}', '  bye: {say: "Bye."')
    error = spec_error(path)
    assert re.fullmatch(re.escape(str(path)) + r":\d+:\d+", error.where)
    line = int(error.where.rsplit(":", 2)[1])
    assert line in (line_of(text, r'^  bye: \{say'), line_of(text, r'^  bye: \{say') + 1)
    assert error.message.startswith("YAML does not parse")


def test_top_level_must_be_a_mapping(tmp_path):
    error = spec_error(write(tmp_path, "- name\n- toy\n"))
    assert error.where.startswith(f"{tmp_path / 'toy.yaml'}:1")
    assert "expected a domain mapping" in error.message


def test_missing_required_top_level_key(tmp_path):
    path, _ = broken(tmp_path, "name: toy\n", "")
    error = spec_error(path)
    assert error.where == f"{path}:1" and "missing required key 'name'" in error.message


def test_a_domain_needs_variables(tmp_path):
    path = write(tmp_path, "name: x\nvariables: {}\nsubtasks: {r: {variables: [], actions: [a]}}\n")
    error = spec_error(path)
    assert error.where == f"{path}:2 variables" and "at least one variable" in error.message


def test_a_domain_needs_subtasks(tmp_path):
    path = write(tmp_path, "name: x\nvariables: {x: [a]}\nsubtasks: {}\n")
    error = spec_error(path)
    assert error.where == f"{path}:3 subtasks" and "at least one subtask" in error.message


# -- one broken thing at a time -----------------------------------------------------------------
# (id, text in VALID, replacement, key path, regex of the reported line, part of the message)

CASES = [
    # top level
    ("unknown top-level key", "transitions:", "transitons:", "transitons", r"^transitons:",
     "'transitions' (did you mean it?)"),
    ("unsupported format", "format: 1", "format: 2", "format", r"^format:",
     "unsupported domain format"),
    ("empty name", "name: toy", 'name: ""', "name", r"^name:", "expected a name"),
    ("description not a text", "name: toy", "name: toy\ndescription: [a]", "description",
     r"^description:", "expected a text"),
    ("discount out of range", "discount: 0.9", "discount: 1.5", "discount", r"^discount:",
     "number out of range"),
    ("grammar not a path", "discount: 0.9", "discount: 0.9\ngrammar: 3", "grammar", r"^grammar:",
     "expected a path to a grammar file"),
    ("unknown root", "discount: 0.9", "discount: 0.9\nroot: rot", "root", r"^root:",
     "unknown root subtask"),
    # variables
    ("invalid variable name", "  asked: [unasked, done]", "  2asked: [unasked, done]",
     "variables.2asked", r"^  2asked:", "invalid name"),
    ("variable neither list nor mapping", "  asked: [unasked, done]", "  asked: 3",
     "variables.asked", r"^  asked:", "expected a list of values or a mapping"),
    ("unknown variable key", "hidden: true", "hiden: true", "variables.truth.hiden",
     r"^  truth:", "'hidden' (did you mean it?)"),
    ("hidden: yes is a string", "hidden: true", "hidden: yes", "variables.truth.hidden",
     r"^  truth:", "expected true or false (found 'yes'"),
    ("values and grid", "{values: [yes, no], hidden: true}",
     "{values: [yes, no], grid: {width: 1, height: 1}, hidden: true}", "variables.truth",
     r"^  truth:", "exactly one of 'values' or 'grid'"),
    ("neither values nor grid", "  asked: [unasked, done]", "  asked: {hidden: false}",
     "variables.asked", r"^  asked:", "exactly one of 'values' or 'grid'"),
    ("grid width 0", "width: 4", "width: 0", "variables.loc.grid.width", r"^  loc:",
     "expected a whole number"),
    ("grid without height", "{width: 4, height: 3}", "{width: 4}", "variables.loc.grid",
     r"^  loc:", "missing required key 'height'"),
    ("unknown grid key", "{width: 4, height: 3}", "{width: 4, height: 3, depth: 2}",
     "variables.loc.grid.depth", r"^  loc:", "unknown key 'depth'"),
    ("values not a list", "{values: [yes, no], hidden: true}", "{values: yes, hidden: true}",
     "variables.truth.values", r"^  truth:", "expected a list"),
    ("value not a scalar", "[unasked, done]", "[unasked, [done]]", "variables.asked.values[1]",
     r"^  asked:", "expected a value"),
    ("no values", "  asked: [unasked, done]", "  asked: []", "variables.asked.values",
     r"^  asked:", "at least one value"),
    ("duplicate value", "[unasked, done]", "[unasked, done, unasked]", "variables.asked.values",
     r"^  asked:", "duplicate value (found 'unasked'"),
    # maps
    ("invalid map name", "  home: {start", "  2home: {start", "maps.2home", r"^  2home:",
     "invalid name"),
    ("map shares a variable's name", "  home: {start", "  asked: {start", "maps.asked",
     r"^  asked: \{start", "may not share a variable's name"),
    ("map not a mapping", '  home: {start: "0,0", end: "3,2"}', "  home: [a, b]", "maps.home",
     r"^  home:", "expected a mapping of key: value"),
    ("map value not a scalar", 'end: "3,2"', "end: [3, 2]", "maps.home.end", r"^  home:",
     "expected a value"),
    # effects
    ("unknown value in set", "{answer: unknown, asked: unasked}",
     "{answer: maybe, asked: unasked}", "start[0].set.answer", r"^  - set:",
     "unknown value for variable 'answer' (found 'maybe'"),
    ("unknown variable in set", "{answer: unknown, asked: unasked}",
     "{answr: unknown, asked: unasked}", "start[0].set.answr", r"^  - set:",
     "'answer' (did you mean it?)"),
    ("effects not a list", '  bye: {say: "Bye."}', '  bye: {say: "Bye.", effects: {set: {}}}',
     "actions.bye.effects", r"^  bye:", "expected a list of effects"),
    ("effect not a mapping", '  bye: {say: "Bye."}', '  bye: {say: "Bye.", effects: [done]}',
     "actions.bye.effects[0]", r"^  bye:", "expected an effect mapping"),
    ("unknown effect key", "p: 0.9,", "q: 0.9,", "actions.step.effects[0].q",
     r"^    effects: \[\{move", "unknown key 'q'"),
    ("effect without a kind", "  - uniform: {loc: all}", '  - when: "asked == done"',
     "start[2]", r'^  - when: "asked', "exactly one kind"),
    ("effect with two kinds", "  - uniform: {loc: all}",
     "  - {uniform: {loc: all}, set: {asked: done}}", "start[2]", r"^  - \{uniform",
     "exactly one kind (found 'set, uniform'"),
    ("effect body not a mapping", "  - uniform: {loc: all}", "  - uniform: loc",
     "start[2].uniform", r"^  - uniform:", "expected a mapping under 'uniform'"),
    ("empty effect body", "  - uniform: {loc: all}", "  - uniform: {}", "start[2].uniform",
     r"^  - uniform:", "'uniform' needs at least one variable"),
    ("copy of two variables", "{copy: {answer: truth}, p: 0.8}",
     "{copy: {answer: truth, asked: asked}, p: 0.8}", "events[0].effects[0].copy",
     r"^    effects: \[\{copy", "'copy' takes exactly one variable"),
    ("p on a set", "  - set: {answer: unknown, asked: unasked}",
     "  - {set: {answer: unknown, asked: unasked}, p: 0.5}", "start[0].p", r"^  - \{set:",
     "'p' only applies to copy and move effects"),
    ("p out of range", "        p: 0.8", "        p: 1.8", "actions.ask.effects[0].p",
     r"^        p: 1.8", "number out of range"),
    ("copy otherwise neighbour", "        otherwise: other", "        otherwise: neighbour",
     "actions.ask.effects[0].otherwise", r"^        otherwise: neighbour",
     "unknown 'otherwise' for copy"),
    ("move otherwise other", "otherwise: neighbour}", "otherwise: other}",
     "actions.step.effects[0].otherwise", r"^    effects: \[\{move",
     "unknown 'otherwise' for move"),
    ("move on a non-grid variable", '{move: {loc: "{D}"}', '{move: {asked: "{D}"}',
     "actions.step.effects[0].move.asked", r"^    effects: \[\{move",
     "'move' needs a grid variable"),
    ("unknown direction", "{D: [north, east]}", "{D: [north, up]}",
     "actions.step.effects[0].move.loc", r"^    effects: \[\{move",
     "unknown direction (found 'up'"),
    ("copy source not a name", "{copy: {answer: truth}, p: 0.8}",
     "{copy: {answer: [truth]}, p: 0.8}", "events[0].effects[0].copy.answer",
     r"^    effects: \[\{copy", "expected a variable or map[variable] to copy from"),
    ("copy from an unknown variable", "{copy: {answer: truth}, p: 0.8}",
     "{copy: {answer: truht}, p: 0.8}", "events[0].effects[0].copy.answer",
     r"^    effects: \[\{copy",
     "'truth' (did you mean it?)"),
    ("copy from an unknown map", "{copy: {answer: truth}, p: 0.8}",
     '{copy: {loc: "house[asked]"}, p: 0.8}', "events[0].effects[0].copy.loc",
     r"^    effects: \[\{copy", "unknown map (found 'house'"),
    ("copy among an unknown value", "        among: [yes, no]", "        among: [yes, nope]",
     "actions.ask.effects[0].among[1]", r"^        among:", "unknown value for variable 'answer'"),
    ("uniform neither all nor a list", "{loc: all}", "{loc: everything}", "start[2].uniform.loc",
     r"^  - uniform:", "expected 'all' or a list of values"),
    ("uniform over an unknown value", "{loc: all}", '{loc: ["0,0", "9,9"]}',
     "start[2].uniform.loc[1]", r"^  - uniform:", "unknown value for variable 'loc'"),
    ("choose not a mapping", "{truth: {yes: 0.5, no: 0.5}}", "{truth: [yes, no]}",
     "start[1].choose.truth", r"^  - choose:", "expected a mapping value: probability"),
    ("probability out of range", "{truth: {yes: 0.5, no: 0.5}}", "{truth: {yes: 1.5, no: -0.5}}",
     "start[1].choose.truth.yes", r"^  - choose:", "number out of range"),
    ("probabilities not summing to 1", "{truth: {yes: 0.5, no: 0.5}}",
     "{truth: {yes: 0.5, no: 0.4}}", "start[1].choose.truth", r"^  - choose:",
     "probabilities must sum to 1 (found 0.9"),
    ("choose an unknown value", "{truth: {yes: 0.5, no: 0.5}}", "{truth: {yes: 0.5, maybe: 0.5}}",
     "start[1].choose.truth.maybe", r"^  - choose:", "unknown value for variable 'truth'"),
    # conditions
    ("condition does not parse", 'goal: "answer == truth and asked == done"',
     'goal: "answer == == truth"', "subtasks.root.goal", r'^    goal: "answer',
     "does not parse at column 11"),
    ("empty condition", 'success: "answer == truth"', 'success: ""', "success", r"^success:",
     "condition must be a non-empty string"),
    ("condition not a string", 'when: "answer != unknown"', "when: 3", "transitions[0].when",
     r"^  - \{from:", "condition must be a non-empty string"),
    ("unknown variable in a condition", 'precondition: "asked == unasked"',
     'precondition: "askd == unasked"', "actions.ask.precondition", r'^    precondition: "askd',
     "compares two values but no variable"),
    ("unknown value in a condition", 'precondition: "asked == unasked"',
     'precondition: "asked == unaskd"', "actions.ask.precondition",
     r'^    precondition: "asked ==', "unknown variable or value 'unaskd'"),
    ("unknown map in a condition", 'goal: "loc == home[end]"', 'goal: "loc == house[end]"',
     "subtasks.drive.goal", r'^    goal: "loc', "unknown map 'house'"),
    ("unknown map key in a condition", 'goal: "loc == home[end]"', 'goal: "loc == home[finish]"',
     "subtasks.drive.goal", r'^    goal: "loc', "map 'home' has no key 'finish'"),
    # actions and families
    ("unknown action key", '  bye: {say: "Bye."}', '  bye: {sya: "Bye."}', "actions.bye.sya",
     r"^  bye:", "'say' (did you mean it?)"),
    ("action not a mapping", '  bye: {say: "Bye."}', '  bye: "Bye."', "actions.bye", r"^  bye:",
     "expected an action mapping"),
    ("invalid action name", '  bye: {say: "Bye."}', '  bye!: {say: "Bye."}', "actions.bye!",
     r"^  bye!:", "invalid name"),
    ("action named like a variable", '  bye: {say: "Bye."}', '  bye: {say: "Bye."}\n  asked: {}',
     "actions.asked", r"^  asked: \{\}", "duplicate name (found 'asked'"),
    ("parameters not a mapping", "parameters: {D: [north, east]}", "parameters: [north, east]",
     "actions.step.parameters", r"^    parameters:", "expected a mapping of parameter: [values]"),
    ("empty parameters", "parameters: {D: [north, east]}", "parameters: {}",
     "actions.step.parameters", r"^    parameters:", "parameters must not be empty"),
    ("parameter named like a variable", "parameters: {D: [north, east]}",
     "parameters: {loc: [north, east]}", "actions.step.parameters.loc", r"^    parameters:",
     "a parameter may not share a variable's name"),
    ("parameter value not a scalar", "{D: [north, east]}", "{D: [north, [east]]}",
     "actions.step.parameters.D[1]", r"^    parameters:", "expected a value"),
    ("duplicate family member", "{D: [north, east]}", "{D: [north, north]}", "actions.step",
     r"^  step:", "duplicate name (found 'step(north)'"),
    # subtasks
    ("unknown subtask key", "    q: tabular", "    qq: tabular", "subtasks.root.qq",
     r"^    qq:", "unknown key 'qq'"),
    ("subtask without actions", '    actions: ["step(north)", "step(east)"]\n', "",
     "subtasks.drive",
     r"^  drive:", "missing required key 'actions'"),
    ("subtask named like an action", "events:\n", "  bye:\n    variables: []\n    actions: [ask]\n"
     "events:\n", "subtasks.bye", r"^  bye:$", "duplicate name (found 'bye'"),
    ("unknown variable in a subtask", "    variables: [answer, asked]",
     "    variables: [answer, askd]", "subtasks.root.variables[1]", r"^    variables: \[answer",
     "unknown variable (found 'askd', expected 'asked' (did you mean it?)"),
    ("hidden variable in a subtask", "    variables: [answer, asked]",
     "    variables: [answer, truth]", "subtasks.root.variables[1]", r"^    variables: \[answer",
     "a hidden variable cannot be part of a subtask's state"),
    ("variable listed twice", "    variables: [answer, asked]", "    variables: [answer, answer]",
     "subtasks.root.variables[1]", r"^    variables: \[answer", "variable listed twice"),
    ("unknown action reference", "[ask, drive, bye]", "[ask, drive, by]",
     "subtasks.root.actions[2]", r"^    actions: \[ask", "'bye' (did you mean it?)"),
    ("family without (*)", '["step(north)", "step(east)"]', "[step]", "subtasks.drive.actions[0]",
     r"^    actions: \[step\]", "'step' is a family (found 'step', expected 'step(*)'"),
    ("no actions", '    actions: ["step(north)", "step(east)"]', "    actions: []",
     "subtasks.drive.actions",
     r"^    actions: \[\]", "a subtask needs at least one action"),
    ("action listed twice", '"step(east)"]', '"step(east)", "step(north)"]',
     "subtasks.drive.actions", r'^    actions: \["step',
     "action listed twice (found 'step(north)'"),
    ("hierarchy cycle", '"step(east)"]', '"step(east)", root]', "subtasks.drive.actions",
     r'^    actions: \["step', "the hierarchy has a cycle (found 'root -> drive -> root'"),
    ("unreachable subtask", "[ask, drive, bye]", "[ask, bye]", "subtasks.drive", r"^  drive:",
     "subtask is never invoked (found 'drive'"),
    ("unknown q", "    q: tabular", "    q: quadratic", "subtasks.root.q", r"^    q: quadratic",
     "expected 'linear', 'tabular' or {features"),
    ("feature variable not in the subtask", "[loc, [loc, asked]]", "[loc, [loc, answer]]",
     "subtasks.drive.q.features[1]", r"^    q: \{features",
     "feature variable is not one of the subtask's variables (found 'answer'"),
    ("no feature templates", "    q: {features: [loc, [loc, asked]]}", "    q: {features: []}",
     "subtasks.drive.q.features", r"^    q: \{features", "at least one feature template"),
    ("initial_states without a grammar", "    q: tabular",
     "    q: tabular\n    initial_states: $root", "subtasks.root.initial_states",
     r"^    initial_states:", "initial_states needs a grammar file"),
    ("initial_states not a symbol", "    q: tabular", "    q: tabular\n    initial_states: [a]",
     "subtasks.root.initial_states", r"^    initial_states:", "expected a grammar symbol"),
    # rewards
    ("unknown reward key", "{same_state: -1, terminal: 0}", "{same_state: -1, terminl: 0}",
     "subtasks.drive.rewards.terminl", r"^    rewards: \{same", "'terminal' (did you mean it?)"),
    ("reward not a number", "      step: -1", "      step: lots", "subtasks.root.rewards.step",
     r"^      step: lots", "expected a number (found 'lots'"),
    ("reward rule without value", 'value: -2, actions: [bye]}', "actions: [bye]}",
     "subtasks.root.rewards.rules[0]", r"^      rules:", "missing required key 'value'"),
    ("reward rule on an unknown action", "actions: [bye]}", "actions: [by]}",
     "subtasks.root.rewards.rules[0].actions[0]", r"^      rules:",
     "unknown action (found 'by'"),
    # events and transitions
    ("unknown event key", "  - probability: 0.1", "  - probability: 0.1\n    chance: 0.2",
     "events[0].chance", r"^    chance:", "unknown key 'chance'"),
    ("event without probability", "  - probability: 0.1\n    subtasks", "  - subtasks",
     "events[0]", r"^  - subtasks",
     "missing required key 'probability'"),
    ("event probability out of range", "probability: 0.1", "probability: 2",
     "events[0].probability", r"^  - probability: 2", "number out of range"),
    ("event in an unknown subtask", "    subtasks: [drive]", "    subtasks: [ask]",
     "events[0].subtasks[0]", r"^    subtasks: \[ask\]", "unknown action or subtask (found 'ask'"),
    ("transition to an unknown subtask", "to: root,", "to: rot,", "transitions[0].to",
     r"^  - \{from:", "unknown subtask (found 'rot', expected 'root' (did you mean it?)"),
    ("transition without when", 'when: "answer != unknown", ', "", "transitions[0]",
     r"^  - \{from:", "missing required key 'when'"),
    ("transition probability out of range", "probability: 1.0}", "probability: 1.5}",
     "transitions[0].probability", r"^  - \{from:", "number out of range"),
    ("transition from an unknown subtask", "{from: [drive],", "{from: [drives],",
     "transitions[0].from[0]", r"^  - \{from:", "'drive' (did you mean it?)"),
    # learning and episode
    ("unknown learning key", "name: toy", "name: toy\nlearning: {alpah: 0.5}", "learning.alpah",
     r"^learning:",
     "'alpha' (did you mean it?)"),
    ("no episodes", "name: toy", "name: toy\nlearning: {episodes: 0}", "learning.episodes",
     r"^learning:",
     "expected a whole number"),
    ("alpha out of range", "name: toy", "name: toy\nlearning: {alpha: 5}", "learning.alpha",
     r"^learning:",
     "number out of range"),
    ("unknown epsilon key", "name: toy", "name: toy\nlearning: {epsilon: {stop: 0}}",
     "learning.epsilon.stop",
     r"^learning:", "unknown key 'stop'"),
    ("epsilon out of range", "name: toy", "name: toy\nlearning: {epsilon: {end: 2}}",
     "learning.epsilon.end", r"^learning:",
     "number out of range"),
    ("max_steps 0", "name: toy", "name: toy\nepisode: {max_steps: 0}", "episode.max_steps",
     r"^episode:",
     "expected a whole number"),
    ("unknown episode key", "name: toy", "name: toy\nepisode: {max_step: 50}", "episode.max_step",
     r"^episode:", "'max_steps' (did you mean it?)"),
    # the grammar
    ("grammar file not found", "discount: 0.9", "discount: 0.9\ngrammar: nope.cfg", "grammar",
     r"^grammar:", "grammar file not found"),
]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    """One directory for all the broken copies of VALID (a fresh tmp_path each costs time)."""
    return tmp_path_factory.mktemp("broken")


@pytest.mark.parametrize("number, old, new, key_path, line_pattern, fragment",
                         [(i, *case[1:]) for i, case in enumerate(CASES)],
                         ids=[case[0] for case in CASES])
def test_bad_input(workdir, number, old, new, key_path, line_pattern, fragment):
    path, text = broken(workdir, old, new, f"case{number}.yaml")
    error = spec_error(path)
    assert error.where == f"{path}:{line_of(text, line_pattern)} {key_path}"
    assert fragment in str(error)


# -- initial state spaces from a grammar --------------------------------------------------------

GRAMMAR = '<$drive> ::= <asked(unasked)>\n<$root> ::= <answer(unknown)> ∧ <asked(unasked)>\n'


def with_grammar(tmp_path: Path, symbol: str = "$drive",
                 grammar: str = GRAMMAR) -> tuple[Path, str]:
    (tmp_path / "toy.cfg").write_text(grammar, encoding="utf-8")
    text = VALID.replace("discount: 0.9", "discount: 0.9\ngrammar: toy.cfg").replace(
        "    rewards: {same_state", f"    initial_states: {symbol}\n    rewards: {{same_state")
    return write(tmp_path, text), text


def test_grammar_initial_states(tmp_path):
    path, _ = with_grammar(tmp_path)
    domain = load_domain(path)
    states = domain.initial_states_of("drive")
    assert len(states) == 12  # loc is not in the rule: it ranges over all 4 x 3 cells
    assert {s[1] for s in states} == {"unasked"}
    assert domain.initial_states_of("root") is None  # no symbol: the full product
    assert domain.grammar_path == str((tmp_path / "toy.cfg").resolve())


def test_undefined_grammar_symbol(tmp_path):
    path, text = with_grammar(tmp_path, "$driv")
    error = spec_error(path)
    assert error.where == f"{path}:{line_of(text, r'^    initial_states:')} " \
                          "subtasks.drive.initial_states"
    assert "symbol not defined in toy.cfg" in error.message
    assert "'drive' (did you mean it?)" in error.expected


def test_grammar_state_space_over_the_limit(tmp_path):
    path, text = with_grammar(tmp_path)
    error = spec_error(path, grammar_limit=10)
    assert error.where == f"{path}:{line_of(text, r'^    initial_states:')} " \
                          "subtasks.drive.initial_states"
    assert "initial state space too large (found '12 states'" in str(error)
    assert load_domain(path, grammar_limit=12).initial_states_of("drive")


def test_grammar_expansion_over_the_limit_is_a_grammar_error(tmp_path):
    """The grammar's own expansion is checked by the grammar room: its error names the .cfg."""
    path, _ = with_grammar(tmp_path, grammar=GRAMMAR + "<$both> ::= <asked(unasked)> | "
                                                       "<asked(done)>\n", symbol="$both")
    with pytest.raises(GrammarError) as info:
        load_domain(path, grammar_limit=1)
    assert info.value.where.startswith(f"{tmp_path / 'toy.cfg'}:3")
    assert isinstance(info.value, FlexHRLError)


def test_family_subtask_errors_name_the_family(tmp_path):
    text = VALID.replace("  drive:\n", "  drive:\n    parameters: {T: [end, start]}\n").replace(
        'goal: "loc == home[end]"', 'goal: "loc == home[{T}]"').replace(
        "[ask, drive, bye]", '[ask, "drive(*)", bye]').replace("[drive]", '["drive(*)"]').replace(
        "{from: [drive],", '{from: ["drive(*)"],')
    domain = load_domain(write(tmp_path, text))
    assert [s.name for s in domain.subtasks] == ["root", "drive(end)", "drive(start)"]
    assert domain.subtask("drive(start)").goal.text == "loc == home[start]"
    assert domain.events[0].subtasks == ("drive(end)", "drive(start)")
    path = write(tmp_path, text.replace("home[{T}]", "home[{T}x]"))
    error = spec_error(path)
    assert error.where == f"{path}:{line_of(text, r'^    goal: .loc')} subtasks.drive.goal"
    assert "map 'home' has no key 'endx'" in error.message


def test_action_family_star_reference(tmp_path):
    text = VALID.replace('["step(north)", "step(east)"]', '["step(*)"]')
    domain = load_domain(write(tmp_path, text))
    assert domain.subtask("drive").actions == ("step(north)", "step(east)")


# -- checks added with the quiz robot, and --set overrides ---------------------------------------
@pytest.mark.parametrize("old, new, fragment", [
    ("  - uniform: {loc: all}", "  - uniform: {loc: []}", "uniform needs at least one value"),
    ("format: 1", "format: true", "unsupported domain format"),
    ("    effects: [{move: {loc: \"{D}\"}, p: 0.9, otherwise: neighbour}]",
     "    effects: [{move: {loc: \"{D}\"}, p: 0.9, otherwise: neighbour, among: [start]}]",
     "'among' only applies to copy effects"),
    ("      - set: {asked: done}", "      - copy: {asked: \"home[start]\"}",
     "a copy from a map needs a variable as its key"),
])
def test_later_checks(tmp_path, old, new, fragment):
    assert old in VALID
    with pytest.raises(SpecError) as info:
        load_domain(write(tmp_path, VALID.replace(old, new)))
    assert fragment in info.value.message
    assert "toy.yaml" in info.value.where


def test_overrides_set_values_and_change_the_hash(tmp_path):
    path = write(tmp_path, VALID)
    plain = load_domain(path)
    changed = load_domain(path, overrides=["events.0.probability=0.5", "discount=0.5"])
    assert changed.events[0].probability == 0.5 and changed.discount == 0.5
    assert changed.spec_hash != plain.spec_hash


@pytest.mark.parametrize("override, fragment", [
    ("discount", "expected KEY.PATH=VALUE"),
    ("events.7.probability=0", "no such list item"),
    ("name.x=1", "cannot descend into a plain value"),
    ("discount=[1, 2", "value is not valid YAML"),
])
def test_bad_overrides_are_one_line_usage_errors(tmp_path, override, fragment):
    with pytest.raises(FlexHRLError) as info:
        load_domain(write(tmp_path, VALID), overrides=[override])
    assert fragment in info.value.message and info.value.where == f"--set {override}"
