"""One name per quantity (issue 23, item 5): the full |S×A|, the initial |S×A| and the |S×A| in
use, the same figures under the same names in validate, info and train."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment.train import make_learner
from flexhrl_cli.render.info import initial_total, totals

DOMAINS = Path(__file__).resolve().parents[2] / "domains"
runner = CliRunner()


def run(*args) -> str:
    result = runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "250"})
    assert result.exit_code == 0, result.output
    return result.output


@pytest.mark.parametrize("name", ["taxi", "quiz", "booking"])
def test_the_initial_space_is_where_the_learner_starts(name: str) -> None:
    domain = load_domain(DOMAINS / f"{name}.yaml")
    for control in ("flexible", "strict"):
        learner = make_learner(domain, control, np.random.default_rng(0))[0]
        assert initial_total(domain) == learner.state_action_size()
    assert initial_total(domain) <= totals(domain)[0]


def test_validate_info_and_train_use_the_same_names(tmp_path: Path) -> None:
    taxi = DOMAINS / "taxi.yaml"
    text = run("validate", taxi)
    assert "full |S×A| 10,710 (a flat MDP's: 6,000,000); initial |S×A| 7,818" in text
    assert "hierarchical" not in text
    text = run("info", taxi)
    assert "full |S×A|" in text and "initial |S×A|" in text and "|S×A| in use" in text
    total = next(line for line in text.splitlines() if "total" in line)
    assert "10,710" in total and "7,818" in total
    text = run("train", taxi, "--episodes", 3, "--evaluate", 0, "-q", "--world", "declared",
               "--out", tmp_path / "run")
    assert "initial 7,818 → in use 7,8" in text and "full 10,710" in text
    assert "initially" not in text
