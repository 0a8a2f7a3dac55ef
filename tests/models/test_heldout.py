"""Held-out fit figures (models/heldout.py) and fidelity's divergence, computed by hand."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from flexhrl_cli.experiment.fidelity import js_divergence
from flexhrl_cli.models.bayesnet import CompiledConditional
from flexhrl_cli.models.heldout import held_out_dialogues, t_figures, user_figures
from flexhrl_cli.world.change import ChangeModel
from flexhrl_cli.world.usersim import ContextUser


def test_every_fifth_dialogue_is_held_out():
    ids = [f"d{i}" for i in range(1, 12)]
    assert held_out_dialogues(ids) == {"d5", "d10"}


def tiny_network():
    """next_x0 = 1 with probability 0.8, next_x1 = 1 with 0.7; no parents."""
    return {"next_x0": CompiledConditional("next_x0", (), (), np.array([[0.2, 0.8]])),
            "next_x1": CompiledConditional("next_x1", (), (), np.array([[0.3, 0.7]]))}


def test_t_figures_on_a_tiny_corpus_by_hand():
    # training: twice, act 0 heard 0 turns (0, 0) into (1, 1); held out: the same turn, and a
    # turn of an act the training dialogues never show, which only the network can predict
    train = [(0, 0, (0, 0), (1, 1))] * 2
    test = [(0, 0, (0, 0), (1, 1)), (1, 0, (0, 0), (0, 1))]
    change = ChangeModel.fit(train, n_system=2, target_inputs=[0, 1])
    seen = {(0, 0), (1, 1)}
    figures = t_figures(change, tiny_network(), test, inputs=["x0", "x1"],
                        targets=["next_x0", "next_x1"],
                        network_inputs=["x0", "x1", "a_sys", "a_usr"], seen=seen)
    # turn 1: every one of the five levels has c = 2, T = 1, λ = 2/3, so the network keeps
    # L = (1/3)^5; the change is the actual next state; the network gives it 0.8·0.7 = 0.56,
    # and a state never seen ((0, 1) or (1, 0)) 1 − 0.56 − 0.2·0.3 = 0.38.  Turn 2: act 1 is
    # unknown: the network alone, which gives its actual (0, 1) 0.2·0.7 = 0.14.
    left = (1 / 3) ** 5
    accuracy = ((1 - left) + left * 0.56 + 0.14) / 2
    never = (left * 0.38 + 0.38) / 2
    assert figures["turns"] == 2
    assert figures["next_state_accuracy"] == pytest.approx(accuracy, abs=1e-4)
    assert figures["never_seen_rate"] == pytest.approx(never, abs=1e-4)
    assert figures["network_next_state_accuracy"] == pytest.approx(0.35)
    assert figures["network_never_seen_rate"] == pytest.approx(0.38)
    assert figures["data_never_seen_rate"] == pytest.approx(0.5)   # (0, 1) is new


def test_t_figures_without_a_held_out_turn_are_null_and_fit_says_so(quiz_on_first_dialogues):
    """A corpus of fewer than five dialogues holds none out: the figures are null (JSON can hold
    them; NaN made fit refuse to write its manifest) and fit's table says T was not judged."""
    from flexhrl_cli.models.fit import fit_models
    from flexhrl_cli.render.console import out
    from flexhrl_cli.render.models import fit_summary

    change = ChangeModel.fit([(0, 0, (0, 0), (1, 1))], n_system=2, target_inputs=[0, 1])
    figures = t_figures(change, tiny_network(), [], inputs=["x0", "x1"],
                        targets=["next_x0", "next_x1"],
                        network_inputs=["x0", "x1", "a_sys", "a_usr"], seen={(0, 0), (1, 1)})
    assert figures["turns"] == 0
    assert all(v is None for k, v in figures.items() if k != "turns")
    domain = quiz_on_first_dialogues(3, ["models.user=bigram", "models.fallback=declared",
                                         "models.subtask_fallback=declared"])
    manifest = fit_models(domain)
    assert manifest["fidelity"]["transitions"]["next_state_accuracy"] is None
    with out.capture() as captured:
        out.print(fit_summary(domain, manifest))
    assert "not judged: no held-out turn" in captured.get()
    assert "not judged: no held-out user turn" in captured.get()


def test_user_figures_by_hand():
    triples = [("ask", "None", "yes")] * 3 + [("ask", "yes", "no")]
    model = ContextUser.fit(triples, ("ask",), ("None", "yes", "no"))
    test = [(0, 1, 2)]            # after ask, having said yes, the user says no
    got = user_figures(model, model.bigram, test)
    base = model.bigram.probabilities(0)
    assert got["log_likelihood"] == pytest.approx(math.log((1 + base[2]) / 2), abs=1e-4)
    assert got["bigram_log_likelihood"] == pytest.approx(math.log(base[2]), abs=1e-4)
    assert got["log_likelihood"] > got["bigram_log_likelihood"]


def test_jensen_shannon_divergence_by_hand():
    assert js_divergence(Counter(a=3, b=1), Counter(a=6, b=2)) == pytest.approx(0.0)
    assert js_divergence(Counter(a=1), Counter(b=5)) == pytest.approx(1.0)
    # p = (1/2, 1/2), q = (1, 0), m = (3/4, 1/4)
    expect = 0.5 * (0.5 * math.log2(0.5 / 0.75) + 0.5 * math.log2(0.5 / 0.25)) \
        + 0.5 * (1.0 * math.log2(1 / 0.75))
    assert js_divergence(Counter(a=1, b=1), Counter(a=4)) == pytest.approx(expect)


def test_the_users_memory_survives_silent_turns_and_not_dialogues():
    from flexhrl_cli.models.corpus import Turn
    from flexhrl_cli.models.fit import user_triples

    def turn(dialogue, n, system, user):
        return Turn(dialogue, n, "root", system, "", user, "", user, None if user == "None"
                    else "0.9", (), (), "root")

    turns = [turn("d1", 1, "ask", "yes"), turn("d1", 2, "tell", "None"),
             turn("d1", 3, "ask", "no"), turn("d2", 1, "ask", "yes")]
    assert user_triples(turns) == [("ask", "None", "yes"), ("tell", "yes", "None"),
                                   ("ask", "yes", "no"), ("ask", "None", "yes")]


def test_an_act_that_changes_nothing_in_most_of_its_turns_is_a_repeat_the_memory_skips():
    from flexhrl_cli.models.corpus import Turn
    from flexhrl_cli.models.fit import repeat_acts, user_triples

    def turn(n, system, user, before, after, conf="0.9"):
        return Turn("d1", n, "root", system, "", user, "", user, conf,
                    (("x", before), ("c", "0.1")), (("x", after), ("c", conf)), "root")

    # "switch" changes x; "insist" changes nothing in 2 of 3 turns (the confidence does not
    # count); "yes" changes nothing in 1 of 2: not more than half
    turns = [turn(1, "ask", "switch", "a", "b"), turn(2, "ask", "insist", "b", "b"),
             turn(3, "ask", "insist", "b", "b"), turn(4, "ask", "insist", "b", "a"),
             turn(5, "ask", "yes", "a", "a"), turn(6, "ask", "yes", "a", "b"),
             turn(7, "ask", "None", "b", "b", conf=None)]
    assert repeat_acts(turns, "c") == ["insist"]
    assert repeat_acts(turns, None) == []  # counted as a change, c hides every repeat
    triples = user_triples(turns, ["insist"])
    # after "switch", insisting keeps "switch" in memory
    assert [m for _, m, _ in triples] == ["None", "switch", "switch", "switch", "switch", "yes",
                                          "yes"]


@pytest.mark.parametrize("args, words", [((), "nothing to run"),
                                         (("--policy", "/nonexistent/policy.npz"), "policy")])
def test_fidelity_refuses_bad_input_in_one_line(args, words):
    from pathlib import Path

    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app

    quiz = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"
    result = CliRunner().invoke(app, ["fidelity", str(quiz), *args])
    assert result.exit_code == 2
    text = (result.stderr if result.stderr_bytes is not None else result.output).strip()
    assert len(text.splitlines()) == 1 and words in text and "Traceback" not in text


def test_acts_the_corpus_never_shows_by_hand():
    from collections import Counter

    from flexhrl_cli.experiment.fidelity import not_in_corpus
    counts = Counter({"Greet": 4, "Apology(Asker)": 3, "Request(AnswersAgain)": 1})
    per_dialogue, share = not_in_corpus(counts, {"Greet", "Bye"}, dialogues=2)
    assert per_dialogue == {"Apology(Asker)": 1.5, "Request(AnswersAgain)": 0.5}
    assert share == pytest.approx(4 / 8)
    assert not_in_corpus(Counter(), {"Greet"}, 2) == ({}, 0.0)
