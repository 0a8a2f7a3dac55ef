"""The world a corpus was made in (experiment/population.py) and fidelity's run in it."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from flexhrl_cli.cli.main import app
from flexhrl_cli.domain import load_domain
from flexhrl_cli.errors import SpecError
from flexhrl_cli.experiment.fidelity import _run_population
from flexhrl_cli.experiment.population import read_population

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"
BUNDLED = ROOT / "domains" / "quiz" / "population.yaml"


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "population.yaml"
    path.write_text("format: flexhrl-population\nversion: 1\n" + text, encoding="utf-8")
    return path


def test_the_bundled_population_is_the_corpus_generators_schedule():
    population = read_population(BUNDLED)
    assert [name for name, _ in population.people] == ["follower", "average", "switcher",
                                                       "quitter"]
    assert population.follow == 0.5 and population.strict_every == 3
    # dialogue n: person n mod 4, strict when n mod 3 == 2 (make_corpus.py's d003, d006, ...)
    assert [population.schedule(n) for n in range(6)] == [
        ("follower", "flexible"), ("average", "flexible"), ("switcher", "strict"),
        ("quitter", "flexible"), ("follower", "flexible"), ("average", "strict")]
    domain = load_domain(QUIZ)
    overrides = population.overrides("switcher", domain)
    assert overrides[:2] == ["events.0.probability=0.15", "events.1.probability=0.15"]
    assert overrides[2:] == [f"transitions.{i}.probability=0.5"
                             for i in range(len(domain.transitions))]


def test_a_strict_wizard_makes_no_flexible_transition_and_a_following_one_does(tmp_path):
    domain = load_domain(QUIZ)
    people = 'people: {switcher: ["events.0.probability=0.3", "events.1.probability=0.3"]}\n'
    strict = read_population(write(tmp_path, people + "wizard: {follow: 1.0, strict_every: 1}\n"))
    summary, acts = _run_population(domain, strict, 3, 20, None, 0.3)
    assert summary.dialogues == 20 and summary.flexible_transitions == 0 and sum(acts.values())
    following = read_population(write(tmp_path, people + "wizard: {follow: 1.0, strict_every: 0}\n"))
    assert _run_population(domain, following, 3, 20, None, 0.3)[0].flexible_transitions > 0


def test_a_strict_policy_stays_strict_whatever_the_corpus_s_wizards_did(tmp_path):
    """The schedule's wizards stand in for a flexible robot's G; a strict robot never meets a
    request, so its dialogues make no flexible transition even where the wizard followed."""
    domain = load_domain(QUIZ)
    people = 'people: {switcher: ["events.0.probability=0.3", "events.1.probability=0.3"]}\n'
    following = read_population(write(tmp_path,
                                      people + "wizard: {follow: 1.0, strict_every: 0}\n"))
    strict = _run_population(domain, following, 3, 20, None, 0.3, control="strict")[0]
    assert strict.dialogues == 20 and strict.flexible_transitions == 0
    assert _run_population(domain, following, 3, 20, None, 0.3,
                           control="flexible")[0].flexible_transitions > 0


def test_the_people_s_overrides_are_applied(tmp_path):
    domain = load_domain(QUIZ)
    quiet = [f'"events.{i}.probability=0"' for i in range(len(domain.events))]
    none = read_population(write(tmp_path, f"people: {{mute: [{', '.join(quiet)}]}}\n"
                                           "wizard: {follow: 1.0, strict_every: 0}\n"))
    busy = read_population(write(tmp_path, 'people: {switcher: ["events.0.probability=0.3", '
                                           '"events.1.probability=0.3"]}\n'
                                           "wizard: {follow: 1.0, strict_every: 0}\n"))
    muted = _run_population(domain, none, 3, 20, None, 0.3)[0]
    switching = _run_population(domain, busy, 3, 20, None, 0.3)[0]
    assert muted.flexible_transitions < switching.flexible_transitions
    assert _run_population(domain, busy, 3, 20, None, 0.3) == \
        _run_population(domain, busy, 3, 20, None, 0.3)  # seeded: the same twice


@pytest.mark.parametrize("text, where", [
    ("people: []\nwizard: {follow: 0.5, strict_every: 3}\n", ":3 people"),
    ("people: {a: [x]}\nwizard: {follow: 0.5, strict_every: 3}\n", "people.a[0]"),
    ("people: {a: []}\nwizard: {follow: 1.5, strict_every: 3}\n", "wizard.follow"),
    ("people: {a: []}\nwizard: {follow: 0.5, strict_every: -1}\n", "wizard.strict_every"),
    ("people: {a: []}\nwizard: {follow: 0.5}\n", "wizard"),
    ("people: {a: []}\nwizard: {follow: 0.5, strict_every: 3}\nextra: 1\n", "extra"),
])
def test_a_malformed_population_file_is_one_line_with_its_place(tmp_path, text, where):
    path = write(tmp_path, text)
    with pytest.raises(SpecError) as caught:
        read_population(path)
    assert where in caught.value.line() and str(path) in caught.value.line()
    result = CliRunner().invoke(app, ["fidelity", str(QUIZ), "--wizard", "0.3",
                                      "--population", str(path)])
    assert result.exit_code == 2
    text = (result.stderr if result.stderr_bytes is not None else result.output).strip()
    assert len(text.splitlines()) == 1 and "Traceback" not in text and where in text
