"""The JSON Schema of domain files: valid domains pass; broken ones fail in schema and loader."""

from __future__ import annotations

import json
import re
from importlib import resources
from pathlib import Path

import jsonschema
import pytest

from flexhrl_cli.errors import SpecError
from flexhrl_cli.domain import load_domain
from flexhrl_cli.domain.yamlsource import load_yaml

ROOT = Path(__file__).resolve().parents[2]
TAXI = ROOT / "domains" / "taxi.yaml"
DOMAIN_SPEC = ROOT / "docs" / "domain-spec.md"

SMALL = """\
name: small
variables:
  answer: [yes, no, unknown]
  loc: {grid: {width: 2, height: 2}}
  truth: {values: [yes, no], hidden: true}
start:
  - choose: {truth: {yes: 0.5, no: 0.5}}
actions:
  ask:
    precondition: "answer == unknown"
    effects: [{copy: {answer: truth}, p: 0.8, otherwise: other}]
  go:
    parameters: {D: [north, south]}
    effects: [{move: {loc: "{D}"}, p: 0.9}]
subtasks:
  root:
    variables: [answer]
    actions: [ask, drive]
    goal: "answer == truth"
    rewards: {goal: 1}
  drive:
    variables: [loc]
    actions: ["go(north)", "go(south)"]
    goal: 'loc == "1,1"'
    q: {features: [loc]}
"""


@pytest.fixture(scope="module")
def schema() -> dict:
    text = resources.files("flexhrl_cli.domain").joinpath("domain.schema.json").read_text("utf-8")
    return json.loads(text)


@pytest.fixture(scope="module")
def validator(schema) -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(schema)


def errors(validator, data) -> list[str]:
    return [f"{e.json_path}: {e.message}" for e in validator.iter_errors(data)]


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "domain.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_schema_is_a_valid_2020_12_schema(schema):
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(schema)


def test_every_property_has_a_description(schema):
    missing = []

    def walk(node, where):
        if isinstance(node, dict):
            for name, sub in node.get("properties", {}).items():
                if isinstance(sub, dict) and "description" not in sub:
                    missing.append(f"{where}.properties.{name}")
            extra = node.get("additionalProperties")
            if isinstance(extra, dict) and "description" not in extra:
                missing.append(f"{where}.additionalProperties")
            for key, sub in node.items():
                walk(sub, f"{where}.{key}")
        elif isinstance(node, list):
            for i, sub in enumerate(node):
                walk(sub, f"{where}[{i}]")

    walk(schema, "#")
    assert not missing


def test_top_level_keys_match_the_loader(schema):
    from flexhrl_cli.domain.loader import EFFECT_KINDS, TOP_KEYS

    assert set(schema["properties"]) == set(TOP_KEYS)
    effect = schema["$defs"]["effect"]
    assert {k for o in effect["oneOf"] for k in o["required"]} == set(EFFECT_KINDS)


@pytest.mark.parametrize("name", ["taxi", "quiz", "booking"])
def test_bundled_domains_validate(validator, name):
    data, _ = load_yaml(ROOT / "domains" / f"{name}.yaml")
    assert errors(validator, data) == []


def test_documented_example_validates(validator, tmp_path):
    block = re.search(r"^```yaml\n(.*?)^```", DOMAIN_SPEC.read_text(encoding="utf-8"),
                      re.MULTILINE | re.DOTALL).group(1)
    data, _ = load_yaml(write(tmp_path, block))
    assert errors(validator, data) == []


def test_the_tutorial_domain_validates(validator, tmp_path):
    text = DOMAIN_SPEC.read_text(encoding="utf-8")
    block = re.search(r"^```yaml\n(# file: tickets.yaml\n.*?)^```", text,
                      re.MULTILINE | re.DOTALL).group(1)
    data, _ = load_yaml(write(tmp_path, block))
    assert errors(validator, data) == []


# Documents the loader accepts: the schema must accept them too.
ACCEPTED = [
    ("as is", "", ""),
    ("empty action", "  ask:\n    precondition", "  hello:\n  ask:\n    precondition"),
    ("null goal", '    goal: "answer == truth"', "    goal: null"),
    ("blank lists", "subtasks:", "events:\ntransitions:\nsubtasks:"),
    ("format 1.0", "name: small", "format: 1.0\nname: small"),
    ("boolean condition", '    goal: "answer == truth"', "    goal: true"),
    ("placeholders in a family", "p: 0.9}]", 'p: 0.9, otherwise: "{O}"}]',
     ("{D: [north, south]}", "{D: [north, south], O: [neighbour]}"),
     ('["go(north)", "go(south)"]', '["go(north,neighbour)", "go(south,neighbour)"]')),
    ("numeric text", "name: small", "name: small\ndescription: 42"),
    ("turn cost", "{goal: 1}", "{goal: 1, turn: -1}"),
    ("categorical bins", "  answer: [yes, no, unknown]",
     "  answer: [yes, no, unknown]\n  conf: {values: [none, low, high], bins: {low: 0.5, high: 1.0}}"),
    ("focus_values", "name: small", "name: small\nfocus_variable: where\nfocus_values: {root: "
     "none}", ("  answer: [yes", "  where: [none, drive]\n  answer: [yes")),
    ("a template instance", "  drive:\n", "  drive: {template: t, with: {X: loc}}\n  unused:\n",
     ("subtasks:", "templates:\n  t:\n    parameters: [X]\n    subtask: {variables: [\"{X}\"], "
      "actions: [\"go(north)\", \"go(south)\"], goal: 'loc == \"1,1\"'}\nsubtasks:"),
     ("  unused:\n    variables: [loc]\n    actions: [\"go(north)\", \"go(south)\"]\n"
      "    goal: 'loc == \"1,1\"'\n    q: {features: [loc]}\n", "")),
]

# (id, text in SMALL, replacement): each broken document must fail in both schema and loader.
REJECTED = [
    ("unknown top-level key", "subtasks:", "subtask:"),
    ("missing subtasks", "subtasks:\n", "actions2:\n"),
    ("format 2", "name: small", "format: 2\nname: small"),
    ("effect with two kinds", "[{copy: {answer: truth}, p: 0.8, otherwise: other}]",
     "[{copy: {answer: truth}, set: {answer: yes}}]"),
    ("effect without a kind", "[{copy: {answer: truth}, p: 0.8, otherwise: other}]",
     '[{when: "answer == yes"}]'),
    ("p on a choose", "  - choose: {truth: {yes: 0.5, no: 0.5}}",
     "  - {choose: {truth: {yes: 0.5, no: 0.5}}, p: 0.5}"),
    ("copy otherwise neighbour", "otherwise: other}]", "otherwise: neighbour}]"),
    ("copy of two variables", "{copy: {answer: truth}, p", "{copy: {answer: truth, loc: loc}, p"),
    ("probability above 1", "p: 0.9}", "p: 1.9}"),
    ("unknown direction", "[{copy: {answer: truth}, p: 0.8, otherwise: other}]",
     "[{move: {loc: up}}]"),
    ("grid width 0", "width: 2", "width: 0"),
    ("hidden: yes", "hidden: true", "hidden: yes"),
    ("values and grid", "{values: [yes, no], hidden: true}",
     "{values: [yes, no], grid: {width: 1, height: 1}}"),
    ("no values", "  answer: [yes, no, unknown]", "  answer: []"),
    ("duplicate value", "[yes, no, unknown]", "[yes, no, yes]"),
    ("invalid variable name", "  answer: [yes", "  2answer: [yes"),
    ("unknown subtask key", "    rewards: {goal: 1}", "    reward: {goal: 1}"),
    ("unknown reward key", "{goal: 1}", "{gaol: 1}"),
    ("q quadratic", "    q: {features: [loc]}", "    q: quadratic"),
    ("no feature templates", "{features: [loc]}", "{features: []}"),
    ("subtask without actions", '    actions: ["go(north)", "go(south)"]\n', ""),
    ("no actions", '["go(north)", "go(south)"]', "[]"),
    ("empty parameters", "{D: [north, south]}", "{}"),
    ("transition without to", "subtasks:", 'transitions: [{when: "answer == yes"}]\nsubtasks:'),
    ("event without probability", "subtasks:", "events: [{effects: []}]\nsubtasks:"),
    ("learning episodes 0", "name: small", "name: small\nlearning: {episodes: 0}"),
    ("discount above 1", "name: small", "name: small\ndiscount: 2"),
    ("empty condition", '    goal: "answer == truth"', '    goal: ""'),
    ("null precondition", '    precondition: "answer == unknown"', "    precondition: null"),
    ("reward rule without value", "{goal: 1}", '{rules: [{when: "answer == yes"}]}'),
    ("turn not a number", "{goal: 1}", "{goal: 1, turn: cheap}"),
    ("bins on a grid", "{grid: {width: 2, height: 2}}", "{grid: {width: 2, height: 2}, bins: {x: 1}}"),
    ("bin edge above 1", "{values: [yes, no], hidden: true}", "{values: [yes, no], bins: {no: 2}}"),
    ("instance without template", "  drive:\n", "  drive: {with: {X: loc}}\n  unused:\n"),
    ("template without subtask", "subtasks:", "templates: {t: {parameters: [X]}}\nsubtasks:"),
]


def _edit(old: str, new: str, *more: tuple[str, str]) -> str:
    text = SMALL
    for before, after in ((old, new), *more):
        if before:
            assert text.count(before) == 1, before
            text = text.replace(before, after)
    return text


@pytest.mark.parametrize("edits", [c[1:] for c in ACCEPTED], ids=[c[0] for c in ACCEPTED])
def test_accepted_by_both(validator, tmp_path, edits):
    path = write(tmp_path, _edit(*edits))
    load_domain(path)
    data, _ = load_yaml(path)
    assert errors(validator, data) == []


@pytest.mark.parametrize("old, new", [c[1:] for c in REJECTED], ids=[c[0] for c in REJECTED])
def test_rejected_by_both(validator, tmp_path, old, new):
    path = write(tmp_path, _edit(old, new))
    data, _ = load_yaml(path)
    assert errors(validator, data), "the schema accepts it"
    with pytest.raises(SpecError):
        load_domain(path)
