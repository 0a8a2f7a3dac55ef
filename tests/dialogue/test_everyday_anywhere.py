"""The everyday probe scores an `anywhere` act as play reads it (issue 21): where the context
gives no act, words that alone say such an act are that act; elsewhere nothing changes."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.everyday import Probe, score  # noqa: E402
from flexhrl_cli.dialogue.play import recogniser_for  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402

from .scripted import QUIZ  # noqa: E402

STOP = "I want to stop playing"


@pytest.fixture(scope="module")
def quiz():
    domain = load_domain(QUIZ)
    return domain, recogniser_for(domain)


def test_a_stop_at_who_asks_first_is_scored_as_play_reads_it(quiz):
    domain, recogniser = quiz
    probes = [Probe(STOP, "Request(Asker)", "root", ("Stop(Game)",), "dev"),
              Probe("yes", "Request(Asker)", "root", ("None",), "dev")]
    bare = score(recogniser, probes)
    assert bare.counts["dev"] == {"right": 0, "none": 1, "wrong": 1}  # the context alone
    read = score(recogniser, probes, anywhere=domain.play.role("anywhere"))
    assert domain.play.role("anywhere") == ("Stop(Game)",)
    assert read.counts["dev"] == {"right": 1, "none": 0, "wrong": 1}  # "yes": no anywhere act
    assert [(p.text, act) for p, act, _ in read.wrong] == [("yes", "Confirm(PlayGame=yes)")]
