"""The booking domain, written with one template: it trains, simulates and learns what the
confidence bins are for, with tiny budgets; and the CLI shows its expansion."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.experiment.simulate import run_dialogues
from flexhrl_cli.experiment.train import TrainConfig, train
from flexhrl_cli.domain import load_domain

ROOT = Path(__file__).resolve().parents[2]
BOOKING = ROOT / "domains" / "booking.yaml"


@pytest.fixture(scope="module")
def trained():
    domain = load_domain(BOOKING)
    # the domain's 3,000 dialogues: about 2 s.  Seed 1: with γ on one clock (primitive steps),
    # seeds 0-5 all confirm at low confidence; seeds 1, 2, 3 and 5 accept all three slots at
    # high confidence, seeds 0 and 4 accept the day only (measured)
    result = train(domain, TrainConfig(seed=1))
    dialogues, summary = run_dialogues(result.learner, domain, 200, record=200)
    return domain, result, dialogues, summary


def test_booking_trains_and_simulates(trained):
    _, result, _, summary = trained
    assert result.primitive_steps > 0
    assert summary.success_rate >= 0.9  # seeds 0-5 measured: 0.95-1.00 (seed 1: 1.00)
    assert summary.flexible_transitions > 0.2        # the customer does switch sub-dialogues


def test_the_policy_checks_low_confidence_and_mostly_trusts_high(trained):
    _, _, dialogues, _ = trained
    chosen: dict[str, set[str]] = {}
    for dialogue in dialogues:
        for row in dialogue.rows:
            match = re.search(r"conf-(\w+)\((low|medium|high)\)", row.state)
            if match and row.action.endswith("-" + match.group(1)):   # the slot's own action
                chosen.setdefault(match.group(2), set()).add(row.action)
    assert chosen["low"] == {"confirm-day", "confirm-time", "confirm-party"}
    assert len({a for a in chosen["high"] if a.startswith("accept-")}) >= 2


def test_switching_runs_another_sub_dialogue_before_the_current_one_ends(trained):
    _, _, dialogues, _ = trained
    notes = [row.operations() for d in dialogues for row in d.rows]
    assert any("(flexible, case 2)" in n for n in notes)
    assert any("control back to the root" in n for n in notes)


def test_a_switch_sets_the_topic_and_the_root_resets_it(trained):
    domain, result, _, _ = trained
    topic = [v.name for v in domain.variables].index("topic")
    world, kb = result.world, [0] * len(domain.variables)
    world.on_focus(2, kb)
    assert domain.variables[topic].values[kb[topic]] == "Time"
    world.on_focus(0, kb)
    assert domain.variables[topic].values[kb[topic]] == "none"


def test_info_and_validate_show_the_expanded_subtasks():
    runner = CliRunner()
    shown = runner.invoke(app, ["info", str(BOOKING)])
    assert shown.exit_code == 0
    for name in ("Day", "Time", "Party"):
        assert f"{name}  (template slot: S={name.lower()}" in shown.output
    assert "ask-party, confirm-party, accept-party" in shown.output
    checked = runner.invoke(app, ["validate", str(BOOKING)])
    assert checked.exit_code == 0 and "subtask Party = template slot(S=party" in checked.output


def test_the_manual_and_readme_list_the_domain():
    manual = (ROOT / "docs" / "domains" / "booking.md").read_text(encoding="utf-8")
    assert "flexhrl train domains/booking.yaml" in manual
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for name in ("taxi", "quiz", "booking"):
        assert f"domains/{name}.yaml" in readme


def test_set_reaches_into_the_template_for_every_instance():
    domain = load_domain(BOOKING, overrides=["templates.slot.events.0.probability=0"])
    assert [e.probability for e in domain.events] == [0.0, 0.0, 0.0]
    assert domain.spec_hash != load_domain(BOOKING).spec_hash
