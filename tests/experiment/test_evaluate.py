"""flexhrl evaluate (intervals, --json, --min-success), flexhrl plot and flexhrl train --init."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.experiment import evaluate as ev
from flexhrl_cli.experiment.summary import moving_average
from flexhrl_cli.errors import PolicyFileError
from flexhrl_cli.experiment.policy import load_policy, policy_bytes
from flexhrl_cli.experiment.runs import train_and_save
from flexhrl_cli.experiment.train import make_learner
from flexhrl_cli.domain import load_domain

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"
runner = CliRunner()


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})


@pytest.fixture(scope="module")
def policies(tmp_path_factory) -> dict[str, Path]:
    """A good taxi policy (600 dialogues: 100 % greedy success) and an untrained one."""
    domain = load_domain(TAXI)
    out = {}
    for name, episodes in (("good", 600), ("untrained", 1)):
        folder = tmp_path_factory.mktemp(name)
        train_and_save(domain, "flexible", folder, episodes=episodes, seed=1, evaluate=0,
                       world="declared")
        out[name] = folder
    strict = tmp_path_factory.mktemp("strict")
    train_and_save(domain, "strict", strict, episodes=20, seed=1, evaluate=0, world="declared")
    out["strict"] = strict
    return out


# ------------------------------------------------------------------------------ intervals


def test_wilson_interval_known_values() -> None:
    # reference values: Wilson (1927) score interval, z = 1.959964
    low, high = ev.wilson_interval(8, 10)
    assert (low, high) == pytest.approx((0.490158, 0.943318), abs=1e-5)
    low, high = ev.wilson_interval(0, 50)
    assert low == 0.0 and high == pytest.approx(0.071348, abs=1e-5)
    low, high = ev.wilson_interval(200, 200)
    assert high == 1.0 and low == pytest.approx(0.981155, abs=1e-5)


def test_t_interval_is_students() -> None:
    from scipy import stats

    x = [3.0, 5.0, 4.0, 8.0, 6.0]
    mean, low, high = ev.t_interval(x)
    ref = stats.t.interval(0.95, len(x) - 1, loc=np.mean(x), scale=stats.sem(x))
    assert mean == pytest.approx(5.2) and (low, high) == pytest.approx(ref)
    assert ev.t_interval([2.0]) == (2.0, 2.0, 2.0)


# ------------------------------------------------------------------------------ evaluate


def test_evaluate_guards_a_good_policy_and_fails_an_untrained_one(policies) -> None:
    good = invoke("evaluate", TAXI, "--policy", policies["good"] / "policy.npz",
                  "--min-success", 0.9, "--dialogues", 100)
    assert good.exit_code == 0, good.output
    assert "Wilson" in good.output and "passed" in good.output
    bad = invoke("evaluate", TAXI, "--policy", policies["untrained"] / "policy.npz",
                 "--min-success", 0.9, "--dialogues", 30)
    assert bad.exit_code == 1, bad.output
    assert "failed" in bad.output


def test_evaluate_json_and_an_inclusive_threshold(policies) -> None:
    result = invoke("evaluate", TAXI, "--policy", policies["good"] / "policy.npz", "--json",
                    "--dialogues", 40, "--seed", 3, "--min-success", 1.0)
    assert result.exit_code == 0, result.output  # 100 % reaches a threshold of 100 %
    data = json.loads(result.output)
    assert data["success"]["rate"] == 1.0 and data["passed"] is True
    assert data["success"]["low"] == pytest.approx(ev.wilson_interval(40, 40)[0], abs=1e-6)
    assert data["dialogues"] == 40 and data["seed"] == 3 and data["world"] == "declared"
    r = data["reward"]
    assert r["low"] <= r["mean"] <= r["high"]
    again = json.loads(invoke("evaluate", TAXI, "--policy", policies["good"] / "policy.npz",
                              "--json", "--dialogues", 40, "--seed", 3).output)
    assert again["reward"] == data["reward"] and again["length"] == data["length"]


def test_evaluate_means_are_the_dialogues(policies) -> None:
    domain = load_domain(TAXI)
    result = ev.evaluate_policy(domain, policies["good"] / "policy.npz", dialogues=25, seed=4)
    learner, _ = make_learner(domain, "flexible", np.random.default_rng(4))
    load_policy(policies["good"] / "policy.npz", learner, domain)
    episodes = [learner.run_episode(0.0, learn=False) for _ in range(25)]
    assert result.rewards == [e.reward for e in episodes]
    assert result.lengths == [e.steps for e in episodes]
    assert result.flexible == [e.case1 + e.case2 for e in episodes]
    assert result.successes == sum(e.success for e in episodes)


@pytest.mark.parametrize("args", [("--min-success", 2), ("--min-success", -0.1),
                                  ("--dialogues", 0), ("--bootstrap", 1), ("--bootstrap", -3),
                                  ("--bootstrap", "abc"), ("--bootstrap", 1001),
                                  ("--bootstrap", 2),  # the policy's world is the declared one
                                  ("--bootstrap", 2, "--bootstrap-dialogues", 0)])
def test_evaluate_bad_options_are_one_line(policies, args) -> None:
    result = invoke("evaluate", TAXI, "--policy", policies["good"] / "policy.npz", *args)
    assert result.exit_code == 2, result.output
    assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output


# ------------------------------------------------------------------------------ plot


def test_plot_draws_runs_side_by_side_with_the_window(policies, tmp_path) -> None:
    out = tmp_path / "runs.png"
    result = invoke("plot", policies["good"], policies["strict"], "--out", out, "--window", 7)
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(out.with_name("runs-plotted.csv"), newline="") as handle:
        rows = list(csv.DictReader(handle))
    good = [r for r in rows if r["run"].startswith(policies["good"].name)]
    assert len(good) == 600 and "flexible" in good[0]["run"] and "declared" in good[0]["run"]
    rewards = np.array([float(r["reward"]) for r in good])
    assert np.allclose([float(r["reward_ma7"]) for r in good], moving_average(rewards, 7),
                       atol=1e-5)
    svg = invoke("plot", policies["strict"], "--out", tmp_path / "one.svg")
    assert svg.exit_code == 0 and (tmp_path / "one.svg").read_text().lstrip().startswith("<")


@pytest.mark.parametrize("case", ["missing", "bad-format", "bad-number", "nan"])
def test_plot_errors_are_one_line(tmp_path, policies, case) -> None:
    target, out = tmp_path / "nothing", tmp_path / "x.png"
    if case == "bad-format":
        target, out = policies["strict"], tmp_path / "x.gif"
    elif case == "bad-number":
        target = tmp_path / "run"
        target.mkdir()
        (target / "curve.csv").write_text("episode,reward,state_actions\n1,abc,3\n")
    elif case == "nan":
        target = tmp_path / "run"
        target.mkdir()
        (target / "curve.csv").write_text("episode,reward,state_actions\n1,2,3\n2,nan,3\n")
    result = invoke("plot", target, "--out", out)
    assert result.exit_code == 2, result.output
    assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output
    if case == "bad-number":
        assert "curve.csv:2" in result.output
    if case == "nan":
        assert "curve.csv:3 reward" in result.output and "finite" in result.output


def test_train_warns_when_the_greedy_policy_rarely_succeeds(tmp_path) -> None:
    weak = invoke("train", TAXI, "--episodes", 1, "--seed", 1, "--evaluate", 20, "-q",
                  "--world", "declared", "--out", tmp_path / "weak")
    assert weak.exit_code == 0, weak.output
    assert "warning: the greedy policy reaches the goal in only" in weak.output
    fine = invoke("train", TAXI, "--episodes", 600, "--seed", 1, "--evaluate", 20, "-q",
                  "--world", "declared", "--out", tmp_path / "fine")
    assert fine.exit_code == 0 and "warning" not in fine.output, fine.output


# ------------------------------------------------------------------------------ train --init


def test_init_with_no_learning_keeps_the_loaded_weights(policies, tmp_path) -> None:
    domain = load_domain(TAXI)
    source = policies["good"] / "policy.npz"
    report = train_and_save(domain, "flexible", tmp_path, episodes=5, seed=9, alpha=0.0,
                            evaluate=0, world="declared", init=source)
    loaded, _ = make_learner(domain, "flexible", np.random.default_rng(0))
    load_policy(source, loaded, domain)
    assert policy_bytes(report.result.learner) == policy_bytes(loaded)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["init_policy"]["path"] == str(source)
    assert summary["init_policy"]["episodes"] == 600 and summary["init_policy"]["seed"] == 1


def test_a_continued_run_starts_where_the_policy_was(policies, tmp_path) -> None:
    domain = load_domain(TAXI)
    runs = {}
    for name, init in (("continued", policies["good"] / "policy.npz"), ("fresh", None)):
        report = train_and_save(domain, "flexible", tmp_path / name, episodes=20, seed=2,
                                evaluate=0, world="declared", init=init)
        runs[name] = np.mean([row.success for row in report.result.curve])
    # ε starts again at 1, so the continued run still explores; it must do far better all the same
    assert runs["continued"] >= runs["fresh"] + 0.3 and runs["fresh"] <= 0.2, runs


def test_init_accepts_a_policy_learnt_with_other_learning_settings(policies, tmp_path) -> None:
    """Policy reuse continues with a new ε schedule (α, budget): learning.* is how a policy
    was learnt, not what it is, so the saved policy's weights are the starting point."""
    source = policies["good"] / "policy.npz"
    other = load_domain(TAXI, overrides=["learning.epsilon.start=0.2", "learning.epsilon.end=0.0",
                                         "learning.episodes=50"])
    assert other.spec_hash != load_domain(TAXI).spec_hash
    report = train_and_save(other, "flexible", tmp_path / "api", episodes=5, seed=9, alpha=0.0,
                            evaluate=0, world="declared", init=source)
    loaded, _ = make_learner(other, "flexible", np.random.default_rng(0))
    load_policy(source, loaded, other, reuse=True)
    assert policy_bytes(report.result.learner) == policy_bytes(loaded)
    with pytest.raises(PolicyFileError, match="another version"):  # not for simulate/evaluate
        load_policy(source, make_learner(other, "flexible", np.random.default_rng(0))[0], other)
    result = invoke("train", TAXI, "--episodes", 3, "--out", tmp_path / "cli", "-q", "--world",
                    "declared", "--init", source, "--set", "learning.epsilon.start=0.1")
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert summary["init_policy"]["path"] == str(source)


@pytest.mark.parametrize("case", ["control", "overrides", "domain", "not-a-policy"])
def test_init_refuses_another_control_or_domain_version(policies, tmp_path, case) -> None:
    args = ["train", TAXI, "--episodes", 3, "--out", tmp_path / "out", "-q",
            "--world", "declared"]
    if case == "control":
        args += ["--init", policies["strict"] / "policy.npz"]
    elif case == "overrides":  # outside learning.*: another world, so another domain version
        args += ["--init", policies["good"] / "policy.npz", "--set", "events.0.probability=0.3"]
    elif case == "domain":
        quiz = load_domain(TAXI.parent / "quiz.yaml")
        train_and_save(quiz, "flexible", tmp_path / "quiz", episodes=1, evaluate=0,
                       world="declared")
        args += ["--init", tmp_path / "quiz" / "policy.npz"]
    else:
        (tmp_path / "x.npz").write_bytes(b"not a zip")
        args += ["--init", tmp_path / "x.npz"]
    result = invoke(*args)
    assert result.exit_code == 2, result.output
    assert len(result.output.strip().splitlines()) == 1 and "Traceback" not in result.output
    assert "--init" in result.output or case == "not-a-policy"
    assert not (tmp_path / "out").exists(), "refused before anything ran"
