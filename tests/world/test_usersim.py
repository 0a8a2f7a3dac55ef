"""The simulated user's building blocks (paper section 5.1): Witten-Bell bigram, recognition
noise and Beta confidence scores, checked against hand and independent computations."""

from __future__ import annotations

import json
import math
from collections import Counter
from fractions import Fraction as F

import numpy as np
import pytest

from flexhrl_cli.engine.randomness import RandomStream
from flexhrl_cli.world.usersim import (
    BetaConfidence,
    RecognitionTable,
    WittenBellBigram,
    confidence_bins,
    confidence_value_indices,
    recognise,
)

CONTEXTS = ("greet", "ask", "bye")  # "bye" is never seen in the corpus
EVENTS = ("hello", "yes", "no", "silence")  # "silence" is never seen in the corpus
CORPUS = [("greet", "hello")] * 3 + [("greet", "yes")] + [("ask", "yes")] * 2 + [("ask", "no")] * 2

# Hand computation on CORPUS.
# Unigram: c(hello)=3, c(yes)=3, c(no)=2, c(silence)=0; N=8 tokens, T=3 types seen, V=4.
#   P_uni(w) = (c(w) + T/V) / (N + T) = (c(w) + 3/4) / 11
#   P_uni(hello) = 3.75/11 = 15/44, P_uni(yes) = 15/44, P_uni(no) = 2.75/11 = 11/44,
#   P_uni(silence) = 0.75/11 = 3/44                             (sum 44/44)
# greet: c(greet)=4 (hello 3, yes 1), T(greet)=2.
#   P(w|greet) = (c(greet,w) + 2·P_uni(w)) / (4 + 2)
#   P(hello|greet)   = (3 + 30/44)/6 = 162/264 = 27/44
#   P(yes|greet)     = (1 + 30/44)/6 =  74/264 = 37/132
#   P(no|greet)      = (0 + 22/44)/6 =  22/264 = 1/12
#   P(silence|greet) = (0 +  6/44)/6 =   6/264 = 1/44 > 0        (sum 264/264)
# ask: c(ask)=4 (yes 2, no 2), T(ask)=2.
#   P(hello|ask) = (0 + 30/44)/6 = 30/264 = 5/44, P(yes|ask) = (2 + 30/44)/6 = 118/264 = 59/132,
#   P(no|ask) = (2 + 22/44)/6 = 110/264 = 5/12, P(silence|ask) = 6/264 = 1/44
# bye: never seen → P(w|bye) = P_uni(w).
P_UNI = {"hello": F(15, 44), "yes": F(15, 44), "no": F(11, 44), "silence": F(3, 44)}
EXPECTED = {
    "greet": {"hello": F(27, 44), "yes": F(37, 132), "no": F(1, 12), "silence": F(1, 44)},
    "ask": {"hello": F(5, 44), "yes": F(59, 132), "no": F(5, 12), "silence": F(1, 44)},
    "bye": P_UNI,
}


@pytest.fixture(scope="module")
def model() -> WittenBellBigram:
    return WittenBellBigram.fit(CORPUS, CONTEXTS, EVENTS)


def stream(seed: int = 0) -> RandomStream:
    return RandomStream(np.random.default_rng(seed))


# -- Witten-Bell ---------------------------------------------------------------------------


def test_hand_computation_sums_to_one():
    for row in EXPECTED.values():
        assert sum(row.values()) == 1
    assert sum(P_UNI.values()) == 1


def test_witten_bell_matches_hand_computation(model):
    assert model.probability("yes", "greet") == pytest.approx(37 / 132, abs=1e-12)
    for context, row in EXPECTED.items():
        for event, p in row.items():
            assert model.probability(event, context) == pytest.approx(float(p), abs=1e-12)


def test_unseen_event_positive_and_unseen_context_backs_off(model):
    assert model.probability("silence", "greet") > 0
    assert model.probability("silence", "bye") > 0
    for event in EVENTS:
        assert model.probability(event, "bye") == model.unigram_probability(event)
        assert model.unigram_probability(event) == pytest.approx(float(P_UNI[event]), abs=1e-12)


def test_table_rows_sum_to_one_and_strictly_positive(model):
    table = model.table()
    assert table.shape == (len(CONTEXTS), len(EVENTS))
    np.testing.assert_allclose(table.sum(axis=1), 1.0, atol=1e-12)
    assert (table > 0).all()
    for i, row in enumerate(model.cumulative):
        assert len(row) == len(EVENTS)
        assert row[-1] == 1.0
        np.testing.assert_allclose(np.diff((0.0, *row)), table[i], atol=1e-12)


def test_no_data_is_uniform():
    empty = WittenBellBigram.fit([], CONTEXTS, EVENTS)
    np.testing.assert_allclose(empty.table(), 0.25)


def test_unknown_names_raise():
    with pytest.raises(ValueError, match="wave"):
        WittenBellBigram.fit([("greet", "wave")], CONTEXTS, EVENTS)
    with pytest.raises(ValueError, match="farewell"):
        WittenBellBigram.fit([("farewell", "yes")], CONTEXTS, EVENTS)
    with pytest.raises(ValueError, match="duplicate"):
        WittenBellBigram.fit([], CONTEXTS, ("yes", "yes"))


def test_unknown_names_raise_on_query(model):
    with pytest.raises(ValueError, match="wave"):
        model.probability("wave", "greet")
    with pytest.raises(ValueError, match="farewell"):
        model.probability("yes", "farewell")


def test_sampling_frequencies_match_table(model):
    u = stream(0)
    draws = 50_000
    table = model.table()
    for i in range(len(CONTEXTS)):
        counts = Counter(model.sample(i, u) for _ in range(draws))
        assert set(counts) <= set(range(len(EVENTS)))
        freq = np.array([counts[j] for j in range(len(EVENTS))]) / draws
        np.testing.assert_allclose(freq, table[i], atol=0.01)


def test_sample_guards_last_bound(model):
    assert model.sample(0, lambda: 0.9999999999999999) == len(EVENTS) - 1
    assert model.sample(0, lambda: 0.0) == 0


def test_round_trip(model):
    data = json.loads(json.dumps(model.to_dict()))
    assert data["version"] == 1
    assert data["counts"]["greet"] == {"hello": 3, "yes": 1}
    assert "bye" not in data["counts"]
    again = WittenBellBigram.from_dict(data)
    assert again.contexts == model.contexts and again.events == model.events
    assert again.counts == model.counts
    np.testing.assert_array_equal(again.table(), model.table())
    assert again.cumulative == model.cumulative
    with pytest.raises(ValueError, match="version"):
        WittenBellBigram.from_dict({**data, "version": 99})
    with pytest.raises(ValueError, match="wave"):
        WittenBellBigram.from_dict({**data, "counts": {"greet": {"wave": 1}}})


# -- recognition noise ---------------------------------------------------------------------


def check_errors(outputs: list[int], correct: int, others: list[int], rate: float) -> None:
    draws = len(outputs)
    counts = Counter(outputs)
    assert set(counts) <= {correct, *others}
    assert 1 - counts[correct] / draws == pytest.approx(rate, abs=0.01)
    for value in others:
        assert counts[value] / draws == pytest.approx(rate / len(others), abs=0.01)


def test_recognise_error_rate_and_uniform_errors():
    u = stream(1)
    n, correct = 5, 2
    outputs = [recognise(correct, n, 0.2, u) for _ in range(50_000)]
    check_errors(outputs, correct, [0, 1, 3, 4], 0.2)


def test_recognise_edges():
    assert recognise(0, 1, 0.2, lambda: 0.0) == 0
    assert recognise(3, 4, 0.0, lambda: 0.0) == 3
    assert recognise(0, 4, 1.0, lambda: 0.9999999999999999) == 3
    with pytest.raises(ValueError):
        recognise(4, 4, 0.2, lambda: 0.5)
    with pytest.raises(ValueError):
        recognise(0, 4, 1.5, lambda: 0.5)


def test_recognition_table_error_rate_and_uniform_errors():
    u = stream(2)
    table = RecognitionTable(4, 0.2)
    outputs = [table.sample(0, u) for _ in range(50_000)]
    check_errors(outputs, 0, [1, 2, 3], 0.2)


def test_recognition_table_allowed():
    u = stream(3)
    allowed = list(range(1, 11))  # ConfScore-like: skip index 0 ("null")
    table = RecognitionTable(11, 0.2, allowed=allowed)
    outputs = [table.sample(5, u) for _ in range(50_000)]
    check_errors(outputs, 5, [a for a in allowed if a != 5], 0.2)
    with pytest.raises(ValueError, match="not allowed"):
        table.sample(0, u)
    assert RecognitionTable(3, 0.2, allowed=[1]).sample(1, lambda: 0.0) == 1
    assert RecognitionTable(3, 1.0).sample(0, lambda: 0.9999999999999999) == 2


# -- confidence scores ---------------------------------------------------------------------


def trapezoid_bins(a: int, b: int, points: int = 100_001) -> np.ndarray:
    """Bin masses of Beta(a, b) over (0, .1], …, (.9, 1] by the trapezoid rule."""
    x = np.linspace(0.0, 1.0, points)
    norm = math.gamma(a) * math.gamma(b) / math.gamma(a + b)
    pdf = x ** (a - 1) * (1 - x) ** (b - 1) / norm
    step = (points - 1) // 10
    return np.array([np.trapezoid(pdf[k * step:(k + 1) * step + 1], x[k * step:(k + 1) * step + 1])
                     for k in range(10)])


@pytest.mark.parametrize("a,b", [(6, 2), (2, 6), (1, 1), (3, 4)])
def test_beta_bins_match_numeric_integration(a, b):
    conf = BetaConfidence(a, b)
    assert len(conf.probabilities) == 10
    assert sum(conf.probabilities) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(conf.probabilities, trapezoid_bins(a, b), atol=1e-8)
    assert conf.mean == pytest.approx(a / (a + b))


def test_beta_closed_form_last_bin():
    # P(X > 0.9) for Beta(6, 2) = 1 - I_0.9(6, 2) = 1 - (7·0.9^6·0.1 + 0.9^7)
    assert BetaConfidence(6, 2).probabilities[-1] == pytest.approx(
        1 - (7 * 0.9 ** 6 * 0.1 + 0.9 ** 7), abs=1e-12)


@pytest.mark.parametrize("a,b,target", [(6, 2, 0.75), (2, 6, 0.25)])
def test_beta_sample_mean(a, b, target):
    conf = BetaConfidence(a, b)
    u = stream(4)
    draws = 50_000
    values = [conf.edges[conf.sample(u)] - 0.05 for _ in range(draws)]
    assert sum(values) / draws == pytest.approx(target, abs=0.005)


def test_beta_rejects_non_integer_parameters():
    with pytest.raises(ValueError):
        BetaConfidence(2.5, 6)
    with pytest.raises(ValueError):
        BetaConfidence(0, 6)
    assert BetaConfidence(6.0, 2.0).probabilities == BetaConfidence(6, 2).probabilities


def test_confidence_bins_from_table_iv_values():
    values = ("null", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0")
    edges = confidence_bins(values)
    assert edges == pytest.approx(tuple(k / 10 for k in range(1, 11)))
    assert confidence_value_indices(values) == tuple(range(1, 11))
    conf = BetaConfidence(6, 2, bins=edges)
    assert conf.probabilities == pytest.approx(BetaConfidence(6, 2).probabilities, abs=1e-15)
    with pytest.raises(ValueError):
        confidence_bins(("null", "high"))
    with pytest.raises(ValueError):
        confidence_bins(("0.5", "0.9"))  # does not end at 1.0


# -- recognition within act families, and the user with memory ----------------------------

from flexhrl_cli.world.usersim import ContextUser, Recognition  # noqa: E402

ACTS = ("None", "Yes", "No", "Name", "Okay", "A", "B", "C")
CONF = ("null", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0")


def test_values_are_distorted_within_their_family_at_the_declared_rates():
    rec = Recognition(ACTS, CONF, [(("Yes", "No"), 0.2), (("Name",), 0.3),
                                   (("A", "B", "C"), 0.1)])
    u = stream(11)
    n = 30_000
    heard = {a: Counter() for a in ("Yes", "Name", "Okay", "A")}
    low = {a: 0 for a in heard}
    for a in heard:
        for _ in range(n):
            h, c = rec.hear(ACTS.index(a), u)
            heard[a][ACTS[h]] += 1
            low[a] += float(CONF[c]) <= 0.5
    # a yes heard as no, never as anything else
    assert set(heard["Yes"]) == {"Yes", "No"}
    assert heard["Yes"]["No"] / n == pytest.approx(0.2, abs=0.01)
    # a name is heard as a name (a wrong one): the act is kept, the confidence is bad
    assert set(heard["Name"]) == {"Name"}
    # a three-act family: the wrong act is uniform over the other two
    assert heard["A"]["B"] / n == pytest.approx(0.05, abs=0.006)
    assert heard["A"]["C"] / n == pytest.approx(0.05, abs=0.006)
    # an act in no family carries no value: never distorted, always good confidence
    assert heard["Okay"] == Counter({"Okay": n})
    # Beta(2,6) mass at or below 0.5 is ~0.94, Beta(6,2)'s ~0.06: the low-confidence share is
    # about rate·0.94 + (1 − rate)·0.06
    for a, rate in (("Name", 0.3), ("Yes", 0.2), ("Okay", 0.0)):
        bad = BetaConfidence(2, 6, bins=confidence_bins(CONF))
        good = BetaConfidence(6, 2, bins=confidence_bins(CONF))
        expect = rate * sum(bad.probabilities[:5]) + (1 - rate) * sum(good.probabilities[:5])
        assert low[a] / n == pytest.approx(expect, abs=0.012), a
    assert rec.hear(0, u) == (0, -1)
    with pytest.raises(ValueError, match="unknown user act"):
        Recognition(ACTS, CONF, [(("Yes", "Maybe"), 0.2)])


# Hand computation of the context model's backoff.  Triples (system act, memory, user act):
#   (ask, None, yes) ×2, (ask, None, no) ×1, (ask, no, no) ×1, (greet, None, hello) ×1
# Bigram contexts: ask → {yes 2, no 2}, greet → {hello 1}.
TRIPLES = [("ask", "None", "yes")] * 2 + [("ask", "None", "no"), ("ask", "no", "no"),
                                          ("greet", "None", "hello")]
U_EVENTS = ("None", "hello", "yes", "no")


def test_context_user_backs_off_to_the_bigram_by_hand():
    model = ContextUser.fit(TRIPLES, ("greet", "ask"), U_EVENTS)
    bigram = model.bigram
    ask, none, no = 1, 0, 3
    base = bigram.probabilities(ask)
    # (ask, None): c = 3 (yes 2, no 1), T = 2:  P(w) = (c(w) + 2·P_bigram(w | ask)) / 5
    row = model.probabilities(ask, none)
    assert row[2] == pytest.approx((2 + 2 * base[2]) / 5)
    assert row[3] == pytest.approx((1 + 2 * base[3]) / 5)
    assert row[1] == pytest.approx(2 * base[1] / 5)
    # (ask, no): c = 1, T = 1:  P(w) = (c(w) + P_bigram(w | ask)) / 2
    row = model.probabilities(ask, no)
    assert row[3] == pytest.approx((1 + base[3]) / 2) and row[2] == pytest.approx(base[2] / 2)
    # an unseen memory: the bigram itself
    assert model.probabilities(ask, 2) == base
    assert sum(model.probabilities(ask, none)) == pytest.approx(1.0)
    # sampling follows the row; the saved form reads back the same model
    u = stream(4)
    draws = Counter(model.draw(ask, no, u) for _ in range(20_000))
    assert draws[3] / 20_000 == pytest.approx((1 + base[3]) / 2, abs=0.012)
    back = ContextUser.from_dict(json.loads(json.dumps(model.to_dict())))
    assert back.probabilities(ask, no) == model.probabilities(ask, no)
    assert back.counts == model.counts


def test_the_context_users_repeats_round_trip_and_a_bad_list_is_refused():
    user = ContextUser.fit([("ask", "None", "Yes"), ("ask", "Yes", "Okay")], ["ask"], ACTS,
                           repeats=["Okay"])
    assert user.repeats == {ACTS.index("Okay")}
    data = user.to_dict()
    assert data["repeats"] == ["Okay"]
    assert ContextUser.from_dict(data).repeats == user.repeats
    old = {k: v for k, v in data.items() if k != "repeats"}  # written before repeats existed
    assert ContextUser.from_dict(old).repeats == frozenset()
    for bad, words in ((["Shout"], "unknown user act"), ("Okay", "a list")):
        with pytest.raises(ValueError, match=words):
            ContextUser.from_dict(dict(data, repeats=bad))
