"""docs/evaluation-format.md, checked: evaluate --json validated against the shipped schema."""

from __future__ import annotations

import json
import re
from pathlib import Path

import jsonschema
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment import evaluate as ev
from flexhrl_cli.experiment.runs import train_and_save

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "evaluation-format.md"
BOOKING = ROOT / "domains" / "booking.yaml"


@pytest.fixture(scope="module")
def output(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("evaluation")
    train_and_save(load_domain(BOOKING), "flexible", folder, episodes=60, seed=0, evaluate=0,
                   world="declared")
    result = CliRunner().invoke(app, ["evaluate", str(BOOKING), "--policy",
                                      str(folder / "policy.npz"), "--json", "--dialogues", "30",
                                      "--min-success", "0.5"])
    assert result.exit_code in (0, 1), result.output
    return json.loads(result.stdout)


def schema() -> dict:
    return json.loads(ev.SCHEMA.read_text(encoding="utf-8"))


def test_the_output_is_valid_under_the_shipped_schema(output) -> None:
    jsonschema.Draft202012Validator.check_schema(schema())
    jsonschema.validate(output, schema(), cls=jsonschema.Draft202012Validator)
    assert output["spec_hash"] == load_domain(BOOKING).spec_hash
    assert output["format"] == "flexhrl-evaluation" and output["version"] == 1


def test_the_schema_refuses_what_the_page_rules_out(output) -> None:
    validator = jsonschema.Draft202012Validator(schema())
    for change in ({"spec_hash": "not-a-hash"}, {"control": "greedy"}, {"extra": 1},
                   {"passed": "yes"}, {"dialogues": 0}):
        assert not validator.is_valid({**output, **change}), change
    missing = dict(output)
    del missing["spec_hash"]
    assert not validator.is_valid(missing)


def test_the_page_the_schema_and_the_output_name_the_same_fields(output) -> None:
    page = PAGE.read_text(encoding="utf-8")
    documented = set()
    for cell in re.findall(r"^\| (`[^|]+`) \|", page, flags=re.M):
        documented |= set(re.findall(r"`(\w+)`", cell))
    optional = {"support", "corpus_interval", "against", "lead"}  # learnt world; --bootstrap;
    # --against
    properties, required = set(schema()["properties"]), set(schema()["required"])
    assert documented == properties == required | optional
    assert required <= set(output) <= properties


def test_the_schema_ships_in_the_package() -> None:
    import tomllib

    data = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    patterns = data["tool"]["setuptools"]["package-data"]["flexhrl_cli"]
    package = Path(ev.__file__).resolve().parents[1]  # the installed flexhrl_cli, or this tree
    assert ev.SCHEMA.is_file()
    relative = ev.SCHEMA.resolve().relative_to(package).as_posix()
    assert any(Path(relative).match(p) for p in patterns)
