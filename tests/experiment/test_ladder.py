"""Fidelity judged by ranking (issue 19): the ladder's figures, on hand-made ladders."""

from __future__ import annotations

import math

import pytest

from flexhrl_cli.experiment.ladder import LADDER, spearman, summarise_ladder


def _row(label: str, fitted: float, source: float) -> dict:
    def world(mean):
        return {"reward": {"mean": mean, "low": mean - 1, "high": mean + 1},
                "success": {"rate": 1.0, "low": 0.9, "high": 1.0}, "length": 10.0}
    return {"policy": label, "control": "strict" if "strict" in label else "flexible",
            "worlds": {"fitted": world(fitted), "source": world(source)},
            "reward_gap": fitted - source, "support": {"steps": 1, "off_support": 0,
                                                       "share": 0.0}}


def test_spearman_of_a_hand_made_ladder():
    """Six policies, two neighbouring pairs swapped in the source world: Σd² = 4, so
    ρ = 1 − 6·4 / (6·35) = 0.8857..."""
    fitted = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    source = [-10.0, 0.0, 20.0, 10.0, 40.0, 30.0]
    assert spearman(fitted, source) == pytest.approx(1 - 6 * 4 / (6 * 35))
    assert spearman(fitted, fitted) == pytest.approx(1.0)
    assert spearman(fitted, [-v for v in fitted]) == pytest.approx(-1.0)


def test_spearman_gives_ties_their_average_rank():
    """Ranks (1.5, 1.5, 3) against (1, 2, 3): 1.5 / √(1.5 · 2) = √3 / 2."""
    assert spearman([1.0, 1.0, 2.0], [1.0, 2.0, 3.0]) == pytest.approx(math.sqrt(3) / 2)
    assert spearman([1.0, 1.0], [1.0, 2.0]) is None  # one side constant: undefined
    assert spearman([1.0], [2.0]) is None
    with pytest.raises(ValueError):
        spearman([1.0, 2.0], [1.0])


def test_a_ladder_that_ranks_strict_backwards():
    """The always-following corpus's failure: the fitted world pays the strict robot most."""
    labels = [label for label, _, _ in LADDER]
    rows = [_row(label, f, s) for label, f, s in zip(
        labels, [47.0, 61.7, 94.4, 71.6, 142.9, 90.6], [48.9, 55.0, -101.7, 54.4, -95.9, 77.0])]
    out = summarise_ladder(rows)
    assert out["spearman"] == pytest.approx(-0.428571, abs=1e-6)
    assert out["best"] == {"fitted": "strict-full", "source": "flexible-full", "agree": False}
    assert out["verdict"]["fitted"]["winner"] == "strict"
    assert out["verdict"]["source"]["winner"] == "flexible"
    assert out["verdict"]["fitted"]["flexible_minus_strict"] == pytest.approx(90.6 - 142.9)
    assert out["verdict"]["agree"] is False
    assert out["largest_gap"] == pytest.approx(142.9 + 95.9) and not out["gaps_within"]


def test_a_ladder_that_agrees():
    labels = [label for label, _, _ in LADDER]
    rows = [_row(label, f, s) for label, f, s in zip(
        labels, [0.0, 5.0, -20.0, 10.0, 20.0, 40.0], [-5.0, 0.0, -30.0, 5.0, 15.0, 30.0])]
    out = summarise_ladder(rows, {"dialogues": 3})
    assert out["spearman"] == pytest.approx(1.0)
    assert out["best"]["agree"] and out["verdict"]["agree"]
    assert out["verdict"]["source"]["winner"] == "flexible"
    assert out["gaps_within"] and out["largest_gap"] == pytest.approx(10.0)
    assert out["settings"] == {"dialogues": 3}


def test_the_ladder_needs_the_source_world_one_line():
    from pathlib import Path

    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app

    quiz = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"
    result = CliRunner().invoke(app, ["fidelity", str(quiz), "--ladder"])
    assert result.exit_code == 2
    text = (result.stderr if result.stderr_bytes is not None else result.output).strip()
    assert len(text.splitlines()) == 1 and "--population" in text and "Traceback" not in text


def test_the_ladder_runs_end_to_end_and_is_reproducible(tmp_path):
    """A tiny corpus, a budget of 3 dialogues: every rung in both worlds, as plain data, the
    same twice; the CLI writes the same figures to --json."""
    import importlib.util
    import json
    from pathlib import Path

    pytest.importorskip("pgmpy")
    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app
    from flexhrl_cli.domain import load_domain
    from flexhrl_cli.experiment.fidelity import run_ladder
    from flexhrl_cli.experiment.population import read_population
    from flexhrl_cli.models.corpus import write_corpus
    from flexhrl_cli.models.fit import fit_models

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("mc", root / "domains/quiz/make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    header, turns = module.generate(6, 4, 0.2, 0.3)
    sets = [f"models.corpus={tmp_path / 'corpus.jsonl'}", f"models.output={tmp_path / 'm'}",
            "models.structure.max_indegree=2"]
    domain = load_domain(root / "domains/quiz.yaml", overrides=sets)
    write_corpus(tmp_path / "corpus.jsonl", header, turns, domain=domain)
    fit_models(domain)
    population = read_population(root / "domains/quiz/population.yaml")
    first = run_ladder(domain, population, dialogues=4, budget=3, overrides=sets)
    again = run_ladder(domain, population, dialogues=4, budget=3, overrides=sets)
    assert first == again
    assert [r["policy"] for r in first["policies"]] == [label for label, _, _ in LADDER]
    assert [r["trained_dialogues"] for r in first["policies"]] == [None, None, 5, 5, 3, 3]
    for row in first["policies"]:
        assert row["worlds"]["fitted"]["dialogues"] == row["worlds"]["source"]["dialogues"] == 4
        assert 0.0 <= row["support"]["share"] <= 1.0 and row["support"]["steps"] > 0
    rho = first["spearman"]
    assert rho is None or -1.0 <= rho <= 1.0
    out = tmp_path / "ladder.json"
    args = ["fidelity", str(root / "domains/quiz.yaml"), "--ladder", "--population",
            str(root / "domains/quiz/population.yaml"), "--dialogues", "4", "--budget", "3",
            "--json", str(out), "--plot", str(tmp_path / "ladder.svg")]
    for s in sets:
        args += ["--set", s]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "Spearman" in result.output
    figure = (tmp_path / "ladder.svg").read_text()
    assert figure.startswith("<?xml") and "strict-full" in figure and "flexible-5" in figure
    assert json.loads(out.read_text())["ladder"]["spearman"] == pytest.approx(rho) \
        if rho is not None else True


def test_the_pairs_the_source_world_cannot_tell_apart():
    """Intervals of ±1 around each mean: 0 and 1.5 overlap ([−1, 1] and [0.5, 2.5]), 1.5 and
    3.5 touch ([2.5, 4.5]: a shared end counts as overlapping), 10 overlaps nothing."""
    rows = [_row(label, 0.0, s) for label, s in
            (("a", 0.0), ("b", 1.5), ("c", 3.5), ("d", 10.0))]
    out = summarise_ladder(rows)
    assert out["source_unresolved"] == [["a", "b"], ["b", "c"]]
    assert summarise_ladder([_row("a", 0.0, 0.0), _row("b", 0.0, 2.5)])["source_unresolved"] \
        == []
    from flexhrl_cli.render.models import ladder_lines
    lines = ladder_lines({**out, "settings": {"dialogues": 300}}, 30, 0.9)
    assert any("cannot tell apart at 300 dialogues" in line and "a and b; b and c" in line
               for line in lines)
    assert not any("cannot tell apart" in line for line in
                   ladder_lines(summarise_ladder([_row("a", 0.0, 0.0)]), 30, 0.9))


@pytest.mark.parametrize("given,expected", [([], 3000), (["--dialogues", "40"], 40)])
def test_the_ladder_runs_3000_dialogues_unless_told(monkeypatch, given, expected):
    """At 300 the source world cannot rank the bundled ladder's request-meeting policies
    (docs/user-model-selection.md): the ladder's default is 3,000, fidelity's own stays 300."""
    from pathlib import Path

    from typer.testing import CliRunner

    from flexhrl_cli.cli import fidelity as command
    from flexhrl_cli.cli.main import app

    seen = []
    monkeypatch.setattr(command, "_ladder", lambda spec, domain, population, dialogues, *rest:
                        seen.append(dialogues))
    quiz = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"
    result = CliRunner().invoke(app, ["fidelity", str(quiz), "--ladder", *given])
    assert result.exit_code == 0, result.output
    assert seen == [expected] and command.DIALOGUES == 300


@pytest.mark.parametrize("given,says", [(["--plot", "a.png"], "--ladder with it"),
                                        (["--ladder", "--plot", "a.gif"], ".png, .svg or .pdf")])
def test_plot_needs_the_ladder_and_a_figure_format(given, says):
    from pathlib import Path

    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app

    quiz = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"
    result = CliRunner().invoke(app, ["fidelity", str(quiz), *given])
    assert result.exit_code == 2
    text = (result.stderr if result.stderr_bytes is not None else result.output).strip()
    assert len(text.splitlines()) == 1 and says in text and "Traceback" not in text
