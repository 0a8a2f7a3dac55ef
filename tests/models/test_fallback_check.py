"""models.fallback_check: changes, against what truly happened: a corpus of the quiz's own
person made with every step's fired events logged; where the person asked for a switch and
gave it up at once, the check leaves no weight on "stopped and gave it up at once" wherever the
turn shows a change a stop cannot make and the system act could not either (the plain check
gives such turns some), and a turn's unexplained changes are the ones by hand."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexhrl_cli.domain import load_domain
from flexhrl_cli.experiment.grid_corpus import make_corpus
from flexhrl_cli.experiment.population import Population
from flexhrl_cli.models.corpus_format import Turn
from flexhrl_cli.models.fallback import Replay, _dialogues
from flexhrl_cli.models.fitted import inputs_hash
from flexhrl_cli.world.declared import DeclaredWorld, run_effects

QUIZ = Path(__file__).resolve().parents[2] / "domains" / "quiz.yaml"
REQUESTS = {"let me ask", "you ask me"}


@pytest.fixture(scope="module")
def corpus():
    """(turns, the events that truly fired after each turn's step), 200 dialogues."""
    log: list[list[str]] = []

    def react(self, task, kb, u, said):  # DeclaredWorld.react: the same draws, logged
        fired = []
        for event in self._events[task]:
            if (event.when is None or event.when(kb)) and u() < event.probability:
                fired.append(event.name)
                run_effects(event.effects, kb, u, said, self.names, self.index)
        log.append(fired)

    cache: dict = {}

    def load(extra):
        if tuple(extra) not in cache:
            cache[tuple(extra)] = load_domain(QUIZ, overrides=list(extra))
        return cache[tuple(extra)]

    original, DeclaredWorld.react = DeclaredWorld.react, react
    try:
        _, rows = make_corpus(load, Population("test", (("own", ()),), 0.5, 3), dialogues=200,
                              seed=5, error_rate=0.2, randomness=0.3, follow=0.5,
                              description="test", generator="test")
    finally:
        DeclaredWorld.react = original
    turns = [Turn(**{k: t[k] for k in Turn.__dataclass_fields__}) for t in rows]
    assert len(log) == len(turns)  # one step, one react, per turn
    return turns, log


def stop_weights(turns, check: str) -> list[float]:
    """Per turn, the expected firings of `stop` the replay gives it (at the declared rates)."""
    domain = load_domain(QUIZ, overrides=[f"models.fallback_check={check}"])
    replay = Replay(domain)
    stop = next(e.index for e in replay.events if e.name == "stop")
    rates = [e.declared for e in replay.events]
    fires, chances = [0.0] * len(rates), [0.0] * len(rates)
    out, last = [], [0.0]

    def visit(turn, state):
        out.append(fires[stop] - last[0])
        last[0] = fires[stop]

    for dialogue in _dialogues(turns):
        replay.dialogue(dialogue, rates, fires, chances, visit=visit)
    return out


def test_a_request_given_up_at_once_is_no_stop_under_the_check(corpus) -> None:
    turns, log = corpus
    at_once = [i for i, fired in enumerate(log)
               if "give up" in fired and REQUESTS & set(fired) and "stop" not in fired]
    assert len(at_once) >= 10  # the corpus has such turns
    plain, checked = stop_weights(turns, "sets"), stop_weights(turns, "changes")
    assert sum(plain[i] for i in at_once) > 5.0  # the plain check reads some of them as stops
    assert sum(checked[i] for i in at_once) < 0.2 * sum(plain[i] for i in at_once)
    # where a change the system act cannot make is one a stop does not make, no stop at all;
    # what is left are turns whose changes the system act could have made itself
    replay = Replay(load_domain(QUIZ, overrides=["models.fallback_check=changes"]))
    by_stop = set().union(*(e.touched for e in replay.events if e.name in ("stop", "give up")))
    for i in at_once:
        if replay._unexplained(turns[i], ignored=False) - by_stop:
            assert checked[i] < 1e-9, turns[i]
        else:
            assert checked[i] <= plain[i] + 1e-9
    true_stops = [i for i, fired in enumerate(log) if "stop" in fired]
    # the checked replay still finds the true stops: their weight barely moves
    assert sum(checked[i] for i in true_stops) >= 0.95 * sum(plain[i] for i in true_stops)


def test_the_unexplained_changes_by_hand(corpus) -> None:
    turns, _ = corpus
    replay = Replay(load_domain(QUIZ, overrides=["models.fallback_check=changes"]))
    index = {name: i for i, name in replay.corpus_vars}
    turn = next(t for t in turns if t.system_act == "Classify(Answer)"
                and dict(t.before)["QuestionState"] == dict(t.after)["QuestionState"])
    after = dict(turn.after)
    after["asked"] = "0" if after["asked"] != "0" else "1"  # a change Classify cannot make
    after["Quiz"] = "root" if after["Quiz"] != "root" else "RobotAsks"  # the focus: never
    changed = Turn(**{**{k: getattr(turn, k) for k in Turn.__dataclass_fields__},
                      "after": tuple(after.items())})
    own_changes = {i for i, n in replay.corpus_vars if dict(turn.before)[n] != dict(turn.after)[n]}
    assert replay.may_set["Classify(Answer)"] >= own_changes - {index["Quiz"]}
    assert replay._unexplained(changed, ignored=False) == {index["asked"]}
    # when the person ignored the act, every change but the focus needs an event
    assert replay._unexplained(changed, ignored=True) == \
        (own_changes | {index["asked"]}) - {index["Quiz"]}


def test_the_check_is_part_of_the_models_inputs() -> None:
    plain = load_domain(QUIZ)
    checked = load_domain(QUIZ, overrides=["models.fallback_check=changes"])
    same = load_domain(QUIZ, overrides=["models.fallback_check=sets"])
    assert inputs_hash(plain) == inputs_hash(same) != inputs_hash(checked)


def test_the_replay_knows_when_the_person_ignored_the_act(corpus, monkeypatch) -> None:
    """The check counts every change as the person's where the insisting rule held: the
    replay's own state must say so on the turns where the person insisted (said `Insist`),
    and on no turn but those and the ones where they gave up after insisting."""
    turns, _ = corpus
    replay = Replay(load_domain(QUIZ, overrides=["models.fallback_check=changes"]))
    flags: list[bool] = []
    original = replay._unexplained
    monkeypatch.setattr(replay, "_unexplained",
                        lambda turn, ignored: flags.append(ignored) or original(turn, ignored))
    rates = [e.declared for e in replay.events]
    for dialogue in _dialogues(turns):
        replay.dialogue(dialogue, rates, [0.0] * len(rates), [0.0] * len(rates))
    insisted = [t.user_act == "Insist" for t in turns]
    assert len(flags) == len(turns) and sum(insisted) > 50
    assert sum(f and i for f, i in zip(flags, insisted)) >= 0.99 * sum(insisted)
    # the other turns it calls ignored are the person insisting and giving up in one step
    others = {t.user_act for t, f, i in zip(turns, flags, insisted) if f and not i}
    assert others == {"Accept"}
