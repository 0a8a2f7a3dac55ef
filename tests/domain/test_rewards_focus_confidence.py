"""rewards.turn (a cost per primitive action), focus_values, and Beta confidences put into the
declared bins of an ordered categorical variable."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.engine.learner import FlexHSMQ
from flexhrl_cli.errors import SpecError
from flexhrl_cli.domain import load_domain
from flexhrl_cli.world.usersim import (BetaConfidence, confidence_bins,
                                       confidence_value_indices)
from flexhrl_cli.world.world import build, build_flat, kb_radices

ROOT = Path(__file__).resolve().parents[2]

BASE = """\
name: turns
discount: 1.0
focus_variable: where
focus_values: {root: none}
variables:
  where: [none, child]
  done: [no, yes]
  asked: [no, yes]
  conf: {values: [none, low, medium, high], bins: {low: 0.4, medium: 0.7, high: 1.0}}
episode: {max_steps: 20}
actions:
  ask: {precondition: "asked == no", effects: [{set: {asked: yes}}, {beta: {conf: [6, 2]}}]}
  finish: {precondition: "asked == yes", effects: [{set: {done: yes}}]}
  wait: {}
subtasks:
  root:
    variables: [done, asked]
    actions: [child, finish]
    goal: "done == yes"
    rewards: {turn: -1}
  child:
    variables: [asked]
    actions: [ask, wait]
    goal: "asked == yes"
    rewards: {turn: -1}
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "turns.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def load(tmp_path: Path, old: str = "", new: str = ""):
    if old:
        assert BASE.count(old) == 1, old
    return load_domain(write(tmp_path, BASE.replace(old, new) if old else BASE))


def fails(tmp_path: Path, old: str, new: str, where: str, fragment: str) -> None:
    with pytest.raises(SpecError) as info:
        load(tmp_path, old, new)
    message = str(info.value)
    assert where in message and fragment in message, message


# -- turn ---------------------------------------------------------------------------------------

def test_turn_is_read(tmp_path):
    domain = load(tmp_path)
    assert domain.root.rewards.turn == -1.0 and domain.root.rewards.step == 0.0


def test_turn_charges_primitive_actions_only(tmp_path):
    hierarchy, _, _ = build(load(tmp_path))
    root = hierarchy.tasks[0]
    kb = [0, 0, 0, 0]
    assert root.reward(0, False, 0, kb) == 0.0     # the composite action `child`
    assert root.reward(1, False, 0, kb) == -1.0    # the primitive `finish`
    step = load(tmp_path, "rewards: {turn: -1}\n  child", "rewards: {step: -1}\n  child")
    assert build(step)[0].tasks[0].reward(0, False, 0, kb) == -1.0   # step charges both


def test_the_dialogue_reward_counts_every_turn_once(tmp_path):
    domain = load(tmp_path)
    hierarchy, world, _ = build(domain)
    learner = FlexHSMQ(hierarchy, world, flexible=False, alpha=0.1,
                       rng=np.random.default_rng(3), max_steps=domain.max_steps,
                       kb_radices=kb_radices(domain))
    for _ in range(30):
        episode = learner.run_episode(0.3)
        assert episode.reward == -episode.steps   # γ = 1: one cost per primitive action


def test_the_flat_baseline_pays_the_roots_turn_cost_on_every_action(tmp_path):
    hierarchy, _, _ = build_flat(load(tmp_path))
    flat = hierarchy.tasks[0]
    assert [flat.reward(a, False, 0, [0, 0, 0, 0]) for a in range(3)] == [-1.0, -1.0, -1.0]


def test_bad_turn(tmp_path):
    fails(tmp_path, "rewards: {turn: -1}\n  child", "rewards: {turn: cheap}\n  child",
          "turns.yaml:20 subtasks.root.rewards.turn", "expected a number")


# -- focus_values -------------------------------------------------------------------------------

def test_focus_values_give_the_root_its_own_value(tmp_path):
    domain = load(tmp_path)
    assert domain.focus_value("root") == "none" and domain.focus_value("child") == "child"
    _, world, _ = build(domain)
    kb = [1, 0, 0, 0]
    world.on_focus(0, kb)
    assert kb[0] == 0                       # root: none
    world.on_focus(1, kb)
    assert kb[0] == 1                       # child: its own name


def test_without_focus_values_the_root_leaves_the_variable_alone(tmp_path):
    domain = load(tmp_path, "focus_values: {root: none}\n", "")
    _, world, _ = build(domain)
    kb = [1, 0, 0, 0]
    world.on_focus(0, kb)
    assert kb[0] == 1


def test_a_focus_variable_may_name_no_subtask_when_focus_values_do(tmp_path):
    text = BASE.replace("where: [none, child]", "where: [none, busy]").replace(
        "focus_values: {root: none}", "focus_values: {root: none, child: busy}")
    assert load_domain(write(tmp_path, text)).focus_value("child") == "busy"
    without = text.replace("focus_values: {root: none, child: busy}\n", "")
    with pytest.raises(SpecError, match="none of the variable's values names a subtask"):
        load_domain(write(tmp_path, without))


@pytest.mark.parametrize("old, new, where, fragment", [
    ("focus_variable: where\n", "", "turns.yaml:3 focus_values", "needs a focus_variable"),
    ("{root: none}", "{rot: none}", "turns.yaml:4 focus_values.rot", "'root' (did you mean it?)"),
    ("{root: none}", "{root: nowhere}", "turns.yaml:4 focus_values.root",
     "unknown value for variable 'where'"),
    ("{root: none}", "[root, none]", "turns.yaml:4 focus_values", "a mapping subtask: value"),
])
def test_bad_focus_values(tmp_path, old, new, where, fragment):
    fails(tmp_path, old, new, where, fragment)


# -- ordered categorical confidences ------------------------------------------------------------

def test_declared_bins_are_read_in_order(tmp_path):
    conf = load(tmp_path).variable("conf")
    assert conf.bins == (("low", 0.4), ("medium", 0.7), ("high", 1.0))
    assert conf.confidence_bins() == ((1, 0.4), (2, 0.7), (3, 1.0))


def test_numeric_confidences_keep_their_bins():
    score = load_domain(ROOT / "domains" / "quiz.yaml").variable("ConfScore")
    assert score.bins is None
    values = score.values
    assert score.confidence_bins() == tuple(zip(confidence_value_indices(values),
                                                confidence_bins(values)))


def test_a_categorical_confidence_follows_the_beta_distribution(tmp_path):
    _, world, compiler = build(load(tmp_path))
    ask = world._actions[0]
    rng = np.random.default_rng(11)
    counts = np.zeros(4)
    for _ in range(20_000):
        kb = [0, 0, 0, 0]
        for effect in ask:
            effect.apply(kb, rng.random)
        counts[kb[3]] += 1
    exact = BetaConfidence(6, 2, bins=(0.4, 0.7, 1.0)).probabilities
    assert counts[0] == 0                                # `none` is no bin
    assert np.allclose(counts[1:] / counts.sum(), exact, atol=0.012)


@pytest.mark.parametrize("old, new, where, fragment", [
    ("bins: {low: 0.4, medium: 0.7, high: 1.0}", "bins: {low: 0.4, mediun: 0.7, high: 1.0}",
     "turns.yaml:9 variables.conf.bins.mediun", "'medium' (did you mean it?)"),
    ("bins: {low: 0.4, medium: 0.7, high: 1.0}", "bins: {medium: 0.4, low: 0.7, high: 1.0}",
     "variables.conf.bins.low", "follow the order of the values"),
    ("bins: {low: 0.4, medium: 0.7, high: 1.0}", "bins: {low: 0.7, medium: 0.4, high: 1.0}",
     "variables.conf.bins.medium", "edges must increase"),
    ("bins: {low: 0.4, medium: 0.7, high: 1.0}", "bins: {low: 0.4, medium: 0.7, high: 0.9}",
     "variables.conf.bins", "must end at 1.0"),
    ("bins: {low: 0.4, medium: 0.7, high: 1.0}", "bins: {low: 0, medium: 0.7, high: 1.0}",
     "variables.conf.bins.low", "edges must increase and be above 0"),
    ("bins: {low: 0.4, medium: 0.7, high: 1.0}", "bins: {low: 0.4, medium: 0.7, high: 2}",
     "variables.conf.bins.high", "out of range"),
    ("bins: {low: 0.4, medium: 0.7, high: 1.0}", "bins: {}", "variables.conf.bins",
     "must not be empty"),
    ("{values: [none, low, medium, high], bins: {low: 0.4, medium: 0.7, high: 1.0}}",
     "[none, low, medium, high]", "turns.yaml:12 actions.ask.effects[1].beta.conf",
     "beta needs confidence bins"),
    ("{values: [none, low, medium, high], bins: {low: 0.4, medium: 0.7, high: 1.0}}",
     "{grid: {width: 2, height: 2}, bins: {low: 1.0}}", "variables.conf.bins",
     "a grid variable cannot hold confidence bins"),
    ("episode:", "models: {corpus: c.jsonl, output: m, recognition: {confidence: conf}}\n"
     "episode:", "models.recognition.confidence", "fitted recognition needs numeric"),
])
def test_bad_bins(tmp_path, old, new, where, fragment):
    fails(tmp_path, old, new, where, fragment)


def test_numeric_values_must_reach_one_for_beta(tmp_path):
    fails(tmp_path, "{values: [none, low, medium, high], bins: {low: 0.4, medium: 0.7, high: 1.0}}",
          '[none, "0.5", "0.9"]', "actions.ask.effects[1].beta.conf", "up to 1.0")


def test_the_documented_bin_probabilities():
    text = (ROOT / "docs" / "domain-spec.md").read_text(encoding="utf-8")
    good = BetaConfidence(6, 2, bins=(0.4, 0.7, 1.0)).probabilities
    bad = BetaConfidence(2, 6, bins=(0.4, 0.7, 1.0)).probabilities
    said = " ".join(text.split())
    assert ("Beta(6, 2) the three bins come out with probabilities {:.3f}, {:.3f} and {:.3f}; "
            "with Beta(2, 6), {:.3f}, {:.3f} and {:.3f}".format(*good, *bad)) in said
