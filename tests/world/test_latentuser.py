"""The latent user model (world/latentuser.py) and its EM (models/latent.py), by hand.

A tiny corpus with two obviously different kinds of person: after the robot's one act "Ask",
a yes-sayer says "yes" every time and a no-sayer "no".  Six yes-sayers and two no-sayers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexhrl_cli.engine.randomness import RandomStream
from flexhrl_cli.models.latent import (_responsibilities, fit_latent, mixture_log_likelihood,
                                      posterior, weighted_model)
from flexhrl_cli.models.heldout import user_figures
from flexhrl_cli.world.latentuser import LatentUser, load_any
from flexhrl_cli.world.stateuser import StateUser
from flexhrl_cli.world.usersim import ContextUser

SYSTEMS = ("Greet", "Ask")
ACTS = ("none", "yes", "no", "hi")
GREET, ASK = 0, 1
NONE, YES, NO, HI = 0, 1, 2, 3


def dialogue(answer: int, turns: int = 6) -> list[tuple]:
    """Greet (the user says hi), then Ask ``turns`` times, always answered ``answer``."""
    out, memory = [(GREET, NONE, HI, {"round": "0"})], HI
    for i in range(turns):
        out.append((ASK, memory, answer, {"round": str(min(i, 2))}))
        memory = answer
    return out


def corpus() -> list[list[tuple]]:
    return [dialogue(YES) for _ in range(6)] + [dialogue(NO) for _ in range(2)]


def fit(k: int, dialogues=None, base: str = "context", variables=None, seed: int = 0):
    return fit_latent(dialogues or corpus(), k, SYSTEMS, ACTS, variables or {}, [], base,
                      np.random.default_rng(seed))


def triples(dialogues):
    return [(a, m, w) for d in dialogues for a, m, w, _ in d]


def test_em_recovers_the_two_kinds_and_their_weights():
    model = fit(2)
    assert model.weights == pytest.approx((0.75, 0.25), abs=1e-12)  # 6 and 2 of 8, by hand
    yes_kind, no_kind = model.kinds
    # each kind is the context model of its own dialogues alone: counts 6 x (Ask -> yes) etc.
    alone = ContextUser.fit([(SYSTEMS[a], ACTS[m], ACTS[w]) for a, m, w in
                             triples(corpus()[:6])], SYSTEMS, ACTS)
    for a in range(len(SYSTEMS)):
        for m in range(len(ACTS)):
            assert yes_kind.probabilities(a, m) == pytest.approx(alone.probabilities(a, m),
                                                                 abs=1e-12)
    assert yes_kind.probabilities(ASK, YES)[YES] > 0.9
    assert no_kind.probabilities(ASK, NO)[NO] > 0.9
    # Witten-Bell by hand for the yes-sayers' (Ask, memory yes): 30 yes, one type seen, backing
    # off to their bigram (Ask: 36 yes, one type), itself to their unigram over 42 turns (6 hi,
    # 36 yes; 2 types of 4 declared)
    uni_yes = (36 + 2 / 4) / (42 + 2)
    bigram_yes = (36 + uni_yes) / 37
    assert yes_kind.probabilities(ASK, YES)[YES] == pytest.approx((30 + bigram_yes) / 31,
                                                                  rel=1e-12)
    assert model.em["dialogues"] == 8


def test_the_mixture_beats_one_kind_on_the_likelihood_of_its_own_corpus():
    # without the memory (each turn as if the first): one kind cannot tell the two apart
    flat = [[(a, NONE, w, s) for a, _, w, s in d] for d in corpus()]
    one, two = fit(1, flat), fit(2, flat)
    assert two.weights == pytest.approx((0.75, 0.25), abs=1e-12)
    assert mixture_log_likelihood(two, flat) > mixture_log_likelihood(one, flat) + 0.3


def test_a_dialogue_that_tells_no_kind_apart_is_shared_by_the_weights():
    # two dialogues of a greeting only: each kind says hi as the other does, so their
    # responsibilities are (nearly) the weights, and π = (6 + 2π) / 10 gives π = 3/4 again
    dialogues = corpus() + [dialogue(YES, 0), dialogue(YES, 0)]
    model = fit(2, dialogues)
    assert model.weights == pytest.approx((0.75, 0.25), abs=0.01)
    r = posterior(model, dialogues)
    assert r.sum(axis=1) == pytest.approx(np.ones(len(dialogues)), abs=1e-12)
    assert r[-1] == pytest.approx(model.weights, abs=0.02)
    assert r[:6, 0] == pytest.approx(np.ones(6)) and r[6:8, 1] == pytest.approx(np.ones(2))


def test_responsibilities_are_normalised_after_the_tiny_ones_go():
    r, ll = _responsibilities(np.log(np.array([[0.3, 0.1, 1e-9], [0.2, 0.2, 0.2]])))
    assert r[0].tolist() == pytest.approx([0.75, 0.25, 0.0], abs=1e-12) and r[0, 2] == 0.0
    assert r[1].tolist() == pytest.approx([1 / 3] * 3, abs=1e-12)
    assert ll == pytest.approx(math.log(0.4 + 1e-9) + math.log(0.6))
    # a long dialogue: every kind's likelihood far under the pruning threshold, yet the
    # posterior is its ratio (normalised before pruning)
    r, _ = _responsibilities(np.array([[-300.0, -301.0]]))
    assert r[0].tolist() == pytest.approx([1 / (1 + math.exp(-1)), 1 - 1 / (1 + math.exp(-1))])


def test_the_mixture_likelihood_by_hand():
    model = fit(2)
    d = [dialogue(YES)]
    by_kind = [sum(math.log(k.probabilities(a, m)[w]) for a, m, w, _ in d[0])
               for k in model.kinds]
    expected = math.log(sum(p * math.exp(x) for p, x in zip(model.weights, by_kind))) / 7
    assert mixture_log_likelihood(model, d) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("base", ["context", "state"])
def test_one_kind_is_the_base_model_exactly(base):
    dialogues = [dialogue(YES), dialogue(NO, 3), dialogue(YES, 2)]
    variables = {ASK: "round"} if base == "state" else {}
    model = fit(1, dialogues, base, variables)
    quads = [(SYSTEMS[a], ACTS[m], ACTS[w], s) for d in dialogues for a, m, w, s in d]
    if base == "state":
        plain = StateUser.fit(quads, SYSTEMS, ACTS, {"Ask": "round"})
    else:
        plain = ContextUser.fit([q[:3] for q in quads], SYSTEMS, ACTS)
    (kind,) = model.kinds
    for a in range(len(SYSTEMS)):
        for m in range(len(ACTS)):
            for r in ("0", "1", "2", "9"):
                args = (a, m, {"round": r}) if base == "state" else (a, m)
                assert kind.probabilities(*args) == plain.probabilities(*args)  # exactly
                assert model.pooled.probabilities(*args) == plain.probabilities(*args)
    assert model.weights == (1.0,)
    figures = user_figures(plain, plain.bigram, triples(dialogues),
                           [s for d in dialogues for *_, s in d] if base == "state" else None)
    assert mixture_log_likelihood(model, dialogues) == pytest.approx(
        figures["log_likelihood"], abs=5e-5)  # the manifest's figure is rounded to 4 places
    calls = []
    assert model.start(lambda: calls.append(1) or 0.5) == 0
    assert calls == []  # one kind: nothing drawn, so the world draws what the base model's does
    assert fit(2).start(lambda: calls.append(1) or 0.9) == 1 and calls == [1]


def test_the_kind_is_drawn_once_per_dialogue_and_kept():
    model = fit(2)
    u = RandomStream(np.random.default_rng(7))
    kinds, mixed, n = [], 0, 2000
    for _ in range(n):
        kind = model.start(u)
        said = {model.draw(ASK, NONE, u) for _ in range(8)}
        mixed += YES in said and NO in said  # a yes and a no: two people in one dialogue
        assert model.kind == kind
        kinds.append(kind)
    assert kinds.count(0) / n == pytest.approx(0.75, abs=0.03)  # drawn from the weights
    assert mixed / n < 0.02  # a kind redrawn every turn: about 1 - 0.75^8 - 0.25^8 = 0.9


def test_the_evidence_is_the_pooled_corpus_whatever_the_kind():
    model = fit(2)
    for kind in (0, 1):
        model.kind = kind
        assert model.evidence(ASK, YES) == 30  # the yes-sayers' (Ask, yes) turns
        assert model.evidence(ASK, NO) == 10  # the no-sayers'
        assert model.evidence(GREET, NONE) == 8


def test_fitting_is_deterministic_and_the_file_round_trips():
    a, b = fit(2), fit(2)
    assert a.to_dict() == b.to_dict()
    data = a.to_dict()
    back = load_any(data)
    assert isinstance(back, LatentUser) and back.to_dict() == data
    assert back.weights == a.weights


@pytest.mark.parametrize("change, match", [
    (lambda d: d.update(weights=[0.5, 0.6]), "sum to 1"),
    (lambda d: d.update(weights=[0.75]), "one weight per kind"),
    (lambda d: d.update(base="bigram"), "base"),
    (lambda d: d.update(version=2), "unsupported version"),
    (lambda d: d["kinds"][0]["bigram"]["counts"]["Ask"].update(yes=-1.5), "bad count"),
    (lambda d: d["pooled"]["bigram"]["counts"]["Ask"].update(yes=2.5), "bad count"),
])
def test_a_bad_file_is_refused(change, match):
    data = fit(2).to_dict()
    change(data)
    with pytest.raises(ValueError, match=match):
        LatentUser.from_dict(data)


def test_weighted_counts_are_the_responsibilities_times_the_counts():
    dialogues = [dialogue(YES, 2), dialogue(NO, 2)]
    model = weighted_model(dialogues, [0.25, 0.5], SYSTEMS, ACTS, {}, [], "context")
    assert model.bigram.counts[ASK][YES] == pytest.approx(0.5)
    assert model.bigram.counts[ASK][NO] == pytest.approx(1.0)
    assert model.bigram.counts[GREET][HI] == pytest.approx(0.75)
