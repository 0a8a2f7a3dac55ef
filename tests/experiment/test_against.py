"""flexhrl evaluate --against: which of two saved policies is ahead, and by how much.

The lead is checked by hand (Welch's interval against scipy's own, the verdict's interval from
its two standard errors), from the CLI in the declared world (the second policy's dialogues
drawn right after the first's from the one generator), and with --bootstrap in a quick learnt
world (both policies in the same refitted worlds, each from that world's one seed).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment import evaluate as ev
from flexhrl_cli.experiment.bootstrap import Z, CorpusInterval, lead_interval
from flexhrl_cli.experiment.policy import load_policy, read_policy_info
from flexhrl_cli.experiment.runs import train_and_save
from flexhrl_cli.experiment.train import make_learner

from .test_bootstrap import QUICK

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"


def invoke(*args) -> dict:
    result = CliRunner().invoke(app, [str(a) for a in args], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


@pytest.fixture(scope="module")
def taxi_policies(tmp_path_factory) -> dict[str, Path]:
    """A flexible and a strict taxi policy, each trained for 60 dialogues: their greedy
    rewards still vary from dialogue to dialogue (better trained, each is one number)."""
    domain, out = load_domain(TAXI), {}
    for control, episodes in (("flexible", 60), ("strict", 60)):
        folder = tmp_path_factory.mktemp(control)
        train_and_save(domain, control, folder, episodes=episodes, seed=1, evaluate=0,
                       world="declared")
        out[control] = folder / "policy.npz"
    return out


def evaluation(rewards: list[float], other: list[float], corpus=None) -> ev.Evaluation:
    """An Evaluation of ``rewards`` against one of ``other`` (lead's corpus interval: corpus)."""
    def make(values):
        return ev.Evaluation("d", "p.npz", "flexible", "learnt", 0, len(values), len(values),
                             list(values), [1] * len(values), [0] * len(values))
    first = make(rewards)
    first.against, first.lead_corpus = make(other), corpus
    return first


# ------------------------------------------------------------------------------ by hand


def test_welch_interval_is_scipys() -> None:
    from scipy import stats

    a, b = [3.0, 5.0, 9.0, 1.0, 7.0], [1.0, 2.0, 0.5, 2.5, 1.0, 3.0, 0.0]
    diff, low, high = ev.welch_interval(a, b)
    ci = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert diff == pytest.approx(np.mean(a) - np.mean(b))
    assert (low, high) == pytest.approx((ci.low, ci.high), abs=1e-9)
    assert ev.welch_se(a, b) == pytest.approx(math.sqrt(np.var(a, ddof=1) / 5
                                                        + np.var(b, ddof=1) / 7))
    assert ev.welch_interval([2.0], [1.0, 3.0]) == (0.0, 0.0, 0.0)  # one value: the point
    assert ev.welch_interval([2.0, 2.0], [1.0, 1.0]) == (1.0, 1.0, 1.0)  # neither varies


def test_the_lead_is_judged_by_both_chances() -> None:
    rewards, other = [4.0, 17.0, 8.0, 13.0], [1.0, -1.0, 0.5, -0.5]  # Welch: above 0
    plain = evaluation(rewards, other).lead_dict()
    assert plain["mean"] == pytest.approx(10.5) and plain["low"] > 0
    assert plain["judged"] == {"by": "the dialogues", "low": plain["low"],
                               "high": plain["high"]}
    assert plain["verdict"] == "policy"
    assert evaluation(other, rewards).lead_dict()["verdict"] == "against"
    # a corpus that moves the lead by sd 5: its interval alone is above 0, but
    # 10.5 ± 1.96 √(25 + se²) holds 0
    corpus = lead_interval(CorpusInterval(10.5, (16.5, 6.0, 11.0), 0.0),
                           CorpusInterval(0.0, (1.0, 0.5, 0.5), 0.0))
    assert corpus.reward == pytest.approx(10.5) and corpus.replicates == (15.5, 5.5, 10.5)
    assert corpus.sd == pytest.approx(5.0)
    lead = evaluation(rewards, other, corpus).lead_dict()
    half = Z * math.sqrt(25.0 + ev.welch_se(rewards, other) ** 2)
    assert lead["judged"]["by"] == "the dialogues and the corpus"
    assert (lead["judged"]["low"], lead["judged"]["high"]) == pytest.approx(
        (10.5 - half, 10.5 + half), abs=1e-6)
    assert lead["judged"]["low"] < 0 < lead["corpus_interval"]["low"]
    assert lead["verdict"] == "unsettled"
    assert (lead["low"], lead["high"]) == (plain["low"], plain["high"])  # Welch's, as before


def test_a_lead_needs_the_same_refitted_worlds() -> None:
    with pytest.raises(ValueError):
        lead_interval(CorpusInterval(1.0, (1.0, 2.0), 0.7), CorpusInterval(0.0, (0.0,) * 3, 0.0))


# ------------------------------------------------------------------------------ the CLI


def test_against_runs_the_other_policy_after_the_first(taxi_policies) -> None:
    flexible, strict = taxi_policies["flexible"], taxi_policies["strict"]
    common = ("--json", "--dialogues", "25", "--seed", "4")
    alone = invoke("evaluate", TAXI, "--policy", flexible, *common)
    both = invoke("evaluate", TAXI, "--policy", flexible, "--against", strict, *common)
    against, lead = both.pop("against"), both.pop("lead")
    assert both == alone  # the first policy's figures do not move
    domain = load_domain(TAXI)
    rng, runs = np.random.default_rng(4), []
    for policy in (flexible, strict):  # one generator: the first's dialogues, then the other's
        learner, _ = make_learner(domain, read_policy_info(policy).control, rng,
                                  world="declared")
        load_policy(policy, learner, domain)
        runs.append([learner.run_episode(0.0, learn=False).reward for _ in range(25)])
    assert np.std(runs[0]) > 0 and np.std(runs[1]) > 0  # else the check below proves little
    assert against["control"] == "strict" and against["policy"] == str(strict)
    assert against["reward"]["mean"] == pytest.approx(np.mean(runs[1]), abs=1e-6)
    assert alone["reward"]["mean"] == pytest.approx(np.mean(runs[0]), abs=1e-6)
    diff, low, high = ev.welch_interval(*runs)
    assert (lead["mean"], lead["low"], lead["high"]) == pytest.approx((diff, low, high),
                                                                      abs=1e-6)
    assert lead["verdict"] == ("policy" if low > 0 else "against" if high < 0 else "unsettled")
    assert "corpus_interval" not in lead and lead["judged"]["by"] == "the dialogues"


def test_against_prints_the_lead_and_who_is_ahead(taxi_policies) -> None:
    result = CliRunner().invoke(app, ["evaluate", str(TAXI), "--policy",
                                      str(taxi_policies["flexible"]), "--against",
                                      str(taxi_policies["strict"]), "--dialogues", "25"],
                                env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "the lead of flexible over strict" in result.output
    assert "Welch t over the dialogues" in result.output
    assert "beyond the chance of the dialogues" in result.output


def test_against_a_file_that_is_no_policy_is_one_line(taxi_policies, tmp_path: Path) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a policy")
    result = CliRunner().invoke(app, ["evaluate", str(TAXI), "--policy",
                                      str(taxi_policies["flexible"]), "--against", str(bad)])
    assert result.exit_code == 2 and str(bad) in result.output
    assert "Traceback" not in result.output and len(result.output.strip().splitlines()) <= 2


def test_against_with_bootstrap_pairs_the_refitted_worlds(tmp_path: Path,
                                                          quiz_on_first_dialogues) -> None:
    from flexhrl_cli.experiment.bootstrap import paired_intervals

    domain = quiz_on_first_dialogues(5, QUICK)
    for control in ("flexible", "strict"):
        train_and_save(domain, control, tmp_path / control, episodes=20, seed=1, evaluate=0,
                       world="learnt")
    flexible, strict = tmp_path / "flexible" / "policy.npz", tmp_path / "strict" / "policy.npz"
    result = ev.evaluate_policy(domain, flexible, dialogues=6, seed=2, bootstrap=2,
                                bootstrap_dialogues=4, against=strict, overrides=QUICK)
    data = result.as_dict()
    first, second = data["corpus_interval"], data["against"]["corpus_interval"]
    lead = data["lead"]["corpus_interval"]
    assert lead["replicates"] == pytest.approx(
        [a - b for a, b in zip(first["replicates"], second["replicates"])], abs=1e-5)
    # the same policy twice, in the same refitted worlds from the same seeds: no lead at all
    same = paired_intervals(domain, [(strict, "strict", 0.0), (strict, "strict", 0.0)], 2, 4,
                            np.random.default_rng(3), overrides=QUICK)
    assert same[0].replicates == same[1].replicates
    assert lead_interval(*same).sd == 0.0
    itself = ev.evaluate_policy(domain, strict, dialogues=6, seed=2, bootstrap=2,
                                bootstrap_dialogues=4, against=strict, overrides=QUICK)
    assert itself.as_dict()["lead"]["corpus_interval"]["sd"] == 0.0
    # the refitted worlds in two spawned processes: the same figures to the digit
    pooled = ev.evaluate_policy(domain, flexible, dialogues=6, seed=2, bootstrap=2,
                                bootstrap_dialogues=4, against=strict, overrides=QUICK, jobs=2)
    assert pooled.as_dict() == data


# ------------------------------------------------------------------------------ the bench table


def test_the_bench_table_reads_the_lead_and_the_source_by_hand(tmp_path: Path) -> None:
    import importlib.util
    import sys

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("against_table",
                                                  root / "bench" / "against_table.py")
    table = importlib.util.module_from_spec(spec)
    path = list(sys.path)
    spec.loader.exec_module(table)
    sys.path[:] = path  # as for every bench script a test loads (test_grid_rule.py)
    folder = tmp_path / "c1"
    folder.mkdir()
    flexible, strict = folder / "flexible" / "policy.npz", folder / "strict" / "policy.npz"
    (folder / "against.json").write_text(json.dumps({
        "policy": str(flexible), "against": {"policy": str(strict)},
        "lead": {"mean": 50.0, "corpus_interval": {"sd": 12.0},
                 "judged": {"by": "the dialogues and the corpus", "low": 20.0, "high": 80.0},
                 "verdict": "policy"}}), encoding="utf-8")

    def world(reward):
        return {"corpus's world": {"average_reward": reward}}
    (folder / "fidelity.json").write_text(json.dumps({"rows": [
        {"policy": str(strict), "worlds": world(-70.0)},
        {"policy": str(flexible), "worlds": world(15.0)}]}), encoding="utf-8")
    row = table.row(folder)
    assert row["source"] == pytest.approx(85.0) and row["fitted"] == 50.0
    assert row["holds"] is False and row["agrees"] is True and row["corpus_sd"] == 12.0
