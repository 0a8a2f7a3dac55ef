"""The user model that sees the state (world/stateuser.py): BIC's choice, the Witten-Bell
mixture by hand, drawing after bind, and its file."""

from __future__ import annotations

import math

import pytest

from flexhrl_cli.engine.randomness import RandomStream
from flexhrl_cli.world.stateuser import StateUser, choose_variables, load_user_model

SYSTEMS = ["Ask", "Greet"]
EVENTS = ["None", "yes", "no", "hi"]


def quads():
    # after "Ask" the user says yes in round 1 and no in round 2, whatever the mood;
    # after "Greet" they say hi, whatever the round or the mood
    out = []
    for k in range(12):
        out.append(("Ask", "None", "yes", {"round": "1", "mood": str(k % 2)}))
        out.append(("Ask", "None", "no", {"round": "2", "mood": str(k % 2)}))
        out.append(("Greet", "None", "hi", {"round": str(1 + k % 2), "mood": str(k % 2)}))
    out.append(("Ask", "hi", "no", {"round": "1", "mood": "0"}))
    # one "yes" after Greet in a good mood: too little to make the mood worth a parameter
    out.append(("Greet", "None", "yes", {"round": "1", "mood": "1"}))
    return out


def test_bic_picks_the_variable_the_reply_depends_on_and_none_where_it_depends_on_none():
    assert choose_variables(quads(), ["mood", "round"]) == {"Ask": "round"}


def test_the_mixture_by_hand_the_context_model_and_the_bigram_for_an_unseen_value():
    model = StateUser.fit(quads(), SYSTEMS, EVENTS, {"Ask": "round"})
    bigram = model.bigram
    ask, yes = SYSTEMS.index("Ask"), EVENTS.index("yes")
    # round 1 after Ask: yes 12 times, no once; T = 2 distinct acts
    p = model.probabilities(ask, 0, {"round": "1", "mood": "0"})
    assert p[yes] == pytest.approx((12 + 2 * bigram._table[ask][yes]) / (13 + 2))
    assert sum(p) == pytest.approx(1.0)
    # a round never seen after Ask: the bigram
    assert model.probabilities(ask, 0, {"round": "7"}) == bigram._table[ask]
    # Greet has no variable: the context model (memory "None")
    greet = SYSTEMS.index("Greet")
    assert model.probabilities(greet, 0, {"round": "1"}) == model.context.probabilities(greet, 0)


def test_draws_after_bind_follow_the_state_in_the_kb():
    model = StateUser.fit(quads(), SYSTEMS, EVENTS, {"Ask": "round"})
    model.bind({"round": 1, "mood": 0}, [("0", "1"), ("1", "2")])
    u = RandomStream(__import__("numpy").random.default_rng(3))
    ask = SYSTEMS.index("Ask")
    for kb, value in (([0, 0], "1"), ([0, 1], "2")):
        p = model.probabilities(ask, 0, {"round": value})
        draws = [model.draw(ask, 0, u, kb) for _ in range(4000)]
        for w in range(len(EVENTS)):
            assert draws.count(w) / 4000 == pytest.approx(p[w], abs=0.03)


def test_the_file_round_trips_and_refuses_what_it_cannot_hold():
    model = StateUser.fit(quads(), SYSTEMS, EVENTS, {"Ask": "round"})
    data = model.to_dict()
    back = load_user_model(data)
    assert isinstance(back, StateUser) and back.to_dict() == data
    bad = dict(data, counts={"Ask": {"1": {"yes": -1}}})
    with pytest.raises(ValueError, match="bad count"):
        StateUser.from_dict(bad)
    with pytest.raises(ValueError, match="no variable"):
        StateUser.from_dict(dict(data, counts={"Greet": {"1": {"hi": 1}}}))
    with pytest.raises(ValueError, match="unknown name"):
        StateUser.from_dict(dict(data, variables={"Shout": "round"}))
    with pytest.raises(ValueError, match="unsupported version"):
        StateUser.from_dict(dict(data, version=2))


def test_bind_refuses_a_variable_the_domain_does_not_have():
    model = StateUser.fit(quads(), SYSTEMS, EVENTS, {"Ask": "round"})
    with pytest.raises(ValueError, match="not in the domain"):
        model.bind({"mood": 0}, [("0", "1")])


def test_held_out_likelihood_of_the_state_model_beats_the_context_model_where_the_state_decides():
    from flexhrl_cli.models.heldout import user_figures
    model = StateUser.fit(quads(), SYSTEMS, EVENTS, {"Ask": "round"})
    test = [("Ask", "None", "no", {"round": "2"}), ("Ask", "None", "yes", {"round": "1"})]
    triples = [(SYSTEMS.index(a), EVENTS.index(m), EVENTS.index(w)) for a, m, w, _ in test]
    with_state = user_figures(model, model.bigram, triples, [s for *_, s in test])
    without = user_figures(model.context, model.bigram, triples)
    assert with_state["log_likelihood"] > without["log_likelihood"] > math.log(0.3)
