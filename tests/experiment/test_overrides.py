"""A policy across --set overrides: the world's knobs may change after training, nothing else,
and a refusal names the overrides that differ and how to repeat them (issue 23, item 4)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import PolicyFileError
from flexhrl_cli.experiment.policy import (is_knob, load_policy, override_changes,
                                           read_policy_info)
from flexhrl_cli.experiment.runs import train_and_save
from flexhrl_cli.experiment.train import make_learner

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"
CALM = ["events.0.probability=0"]  # passengers never change their mind
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})


def one_line(result) -> str:
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), result.output
    return lines[0]


@pytest.fixture(scope="module")
def calm(tmp_path_factory) -> Path:
    """A taxi policy trained where no passenger changes their mind."""
    folder = tmp_path_factory.mktemp("calm")
    train_and_save(load_domain(TAXI, overrides=CALM), "flexible", folder, episodes=400, seed=3,
                   evaluate=0, world="declared", overrides=CALM)
    return folder / "policy.npz"


def test_the_policy_records_its_overrides(calm: Path) -> None:
    assert read_policy_info(calm).meta["overrides"] == CALM


def test_evaluated_where_passengers_change_their_mind(calm: Path) -> None:
    """The robustness test: trained with probability 0, evaluated at the file's 0.08."""
    result = invoke("evaluate", TAXI, "--policy", calm, "--dialogues", 30,
                    "--set", "events.0.probability=0.08")
    assert result.exit_code == 0, result.output
    assert "world changed by --set since training: events.0.probability=0.08" in result.output
    assert "trained with events.0.probability=0" in result.output
    data = json.loads(invoke("evaluate", TAXI, "--policy", calm, "--dialogues", 30, "--json",
                             "--set", "events.0.probability=0.08").output)
    assert data["set"] == ["events.0.probability=0.08"]
    assert data["trained_with"] == CALM
    assert data["world_changes"] == ["events.0.probability=0.08"]
    repeated = json.loads(invoke("evaluate", TAXI, "--policy", calm, "--dialogues", 30, "--json",
                                 "--set", CALM[0]).output)
    assert repeated["world_changes"] == []
    # the events fire in the changed world and not in the policy's own: the knob took effect
    assert data["flexible_transitions"]["mean"] > repeated["flexible_transitions"]["mean"]


def test_simulate_and_dropping_the_override(calm: Path) -> None:
    """Leaving the --set out is a change of a knob too: the file's own probability."""
    result = invoke("simulate", TAXI, "--policy", calm, "--dialogues", 5, "--summary-only")
    assert result.exit_code == 0, result.output
    assert "events.0.probability as in the file" in result.output


def test_other_overrides_are_named_with_how_to_repeat_them(calm: Path) -> None:
    text = one_line(invoke("evaluate", TAXI, "--policy", calm, "--dialogues", 5,
                           "--set", "learning.alpha=0.3", "--set", CALM[0]))
    assert "learning.alpha: not set when trained, 0.3 now" in text
    assert "repeat the policy's own: --set events.0.probability=0" in text
    text = one_line(invoke("simulate", TAXI, "--policy", calm, "--set", "episode.max_steps=50",
                           "--set", "events.0.probability=0.2"))
    assert "episode.max_steps" in text and "events.0.probability" not in text.split("(")[0]


def test_a_changed_file_is_not_a_changed_knob(calm: Path, tmp_path: Path) -> None:
    """A knob may differ only when the rest is the policy's domain: an edited file is refused
    even when the --set given are knobs."""
    (tmp_path / "domains").mkdir()
    (tmp_path / "grammars").symlink_to(TAXI.parents[1] / "grammars")
    (tmp_path / "domains" / "taxi").symlink_to(TAXI.parent / "taxi")
    edited = tmp_path / "domains" / "taxi.yaml"
    text = TAXI.read_text().replace("max_steps: 400", "max_steps: 300")
    assert text != TAXI.read_text()
    edited.write_text(text)
    domain = load_domain(edited, overrides=["events.0.probability=0.08"])
    learner, _ = make_learner(domain, "flexible", np.random.default_rng(0))
    with pytest.raises(PolicyFileError, match="the file changed since"):
        load_policy(calm, learner, domain, overrides=["events.0.probability=0.08"])


def test_which_keys_are_knobs() -> None:
    for key in ("events.0.probability", "transitions.3.probability",
                "models.recognition.error_rate", "actions.north.effects.0.p", "start.1.p"):
        assert is_knob(key), key
    for key in ("learning.alpha", "events.0.when", "variables.x.values", "episode.max_steps",
                "models.recognition.confidence", "events.probability", "actions.p"):
        assert not is_knob(key), key
    assert override_changes(["a.b=1", "c=2"], ["c=2", "a.b = 3", "d=4"]) == [
        ("a.b", "1", "3"), ("d", None, "4")]


def test_train_init_names_the_overrides_to_repeat(calm: Path, tmp_path: Path) -> None:
    text = one_line(invoke("train", TAXI, "--init", calm, "--episodes", 3, "-q", "--out",
                           tmp_path / "a", "--set", "learning.alpha=0.2"))
    assert "(--set events.0.probability: 0 then, not set now)" in text
    assert "repeat its --set: events.0.probability=0" in text
    result = invoke("train", TAXI, "--init", calm, "--episodes", 3, "-q", "--out", tmp_path / "b",
                    "--set", "learning.alpha=0.2", "--set", CALM[0])
    assert result.exit_code == 0, result.output


def test_overrides_that_no_longer_apply_mean_the_file_changed(tmp_path: Path) -> None:
    """A policy's recorded --set that the file can no longer take (an event since removed):
    one line saying the file changed, not an error about a --set the user never typed."""
    folder = tmp_path / "gone"
    train_and_save(load_domain(TAXI), "flexible", folder, episodes=1, seed=0, evaluate=0,
                   world="declared", overrides=["events.9.probability=0"])
    text = one_line(invoke("evaluate", TAXI, "--policy", folder / "policy.npz",
                           "--dialogues", 2, "--set", "events.0.probability=0.5"))
    assert "the file changed since" in text and "no such list item" not in text
