"""experiment/comparison.py: plan() turns the command line into the comparison to run, and
refuses a --resume that the options given contradict (what the compare command used to do)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flexhrl_cli.errors import UsageError
from flexhrl_cli.experiment.comparison import CONFIG_FILE, CompareRequest, make_config, plan

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"


@pytest.fixture(scope="module")
def saved(tmp_path_factory) -> tuple[Path, object]:
    folder = tmp_path_factory.mktemp("resume")
    config = make_config(TAXI, controls=("strict", "flexible"), runs=2, episodes=7, seed=3,
                         world="declared", overrides=("episode.max_steps=40",))
    (folder / CONFIG_FILE).write_text(json.dumps(config.as_dict()))
    return folder, config


def test_a_new_comparison_fills_in_the_defaults(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config, folder = plan(CompareRequest(domain=TAXI, controls=(" strict", "flat ")))
    assert config.controls == ("strict", "flat") and config.runs == 10 and config.seed == 0
    assert folder == Path("runs") / "taxi-compare" and config.domain == str(TAXI.resolve())
    _, out = plan(CompareRequest(domain=TAXI, out=tmp_path / "x"))
    assert out == tmp_path / "x"
    with pytest.raises(UsageError, match="missing DOMAIN"):
        plan(CompareRequest())


def test_resume_takes_the_saved_parameters_and_accepts_the_same_ones(saved):
    folder, config = saved
    assert plan(CompareRequest(resume=folder)) == (config, folder)
    same = CompareRequest(domain=TAXI, controls=("strict", " flexible"), runs=2, episodes=7,
                          seed=3, world="declared", overrides=("episode.max_steps=40",),
                          out=folder, resume=folder)
    assert plan(same) == (config, folder)


@pytest.mark.parametrize("option, changed", [
    ("DOMAIN", dict(domain=TAXI.with_name("quiz.yaml"))), ("--controls", dict(controls=("strict",))),
    ("--runs", dict(runs=3)), ("--episodes", dict(episodes=8)), ("--seed", dict(seed=4)),
    ("--world", dict(world="learnt")), ("--set", dict(overrides=("episode.max_steps=41",)))])
def test_resume_refuses_an_option_that_differs_and_names_it(saved, option, changed):
    folder, _ = saved
    with pytest.raises(UsageError, match="differs from the comparison being resumed") as info:
        plan(CompareRequest(resume=folder, **changed))
    assert info.value.where == option


def test_resume_refuses_another_out_folder_and_a_folder_without_a_comparison(saved, tmp_path):
    folder, _ = saved
    with pytest.raises(UsageError, match="different folders"):
        plan(CompareRequest(resume=folder, out=tmp_path))
    with pytest.raises(UsageError, match="no comparison to resume"):
        plan(CompareRequest(resume=tmp_path))
