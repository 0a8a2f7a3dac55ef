"""`flexhrl play` as a library function: a frozen policy talking with a person.

Reading and writing go through callables, so the terminal, a pipe or a test can be the person.
Learning is off; the profile and the session log are saved however the conversation ends.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..engine import CONTINUE, FlexHSMQ
from ..errors import SpecError
from ..experiment.policy import load_policy
from ..experiment.recording import user_acts
from ..experiment.train import TrainConfig, train
from ..spec.model import Domain
from ..world.human import HumanWorld
from ..world.world import build, kb_radices
from .conversation import EndOfConversation, TerminalPerson
from .nlg import Templates
from .nlu import (ActRecogniser, RecogniserReport, Utterance, evaluate, load_utterances,
                  split_held_out)
from .profile import load_profile, save_profile
from .questionnaire import QUESTIONNAIRE, Session, parse_rating, save_session, sessions_dir
from .questions import load_questions

Read = Callable[[], "str | None"]
Write = Callable[[str, str, str], None]  # (speaker, text, dialogue act)


@dataclass
class PlayResult:
    session: Session
    ended: str            # "goodbye", "end of input", "interrupted" or "step limit"
    profile_file: Path
    session_file: Path
    policy: str


def check_playable(domain: Domain) -> None:
    play = domain.play
    if play is None or not (play.templates and play.utterances and play.questions):
        raise SpecError("the domain cannot be played", where=domain.source,
                        expected="a 'play:' section with templates, utterances and questions")


def recogniser_for(domain: Domain, examples: list[Utterance] | None = None) -> ActRecogniser:
    """The dialogue-act recogniser, trained on the domain's labelled utterances (or on
    ``examples``, a part of them)."""
    assert domain.play is not None and domain.play.utterances
    every = load_utterances(domain.play.utterances)
    acts = sorted({e.act for e in every} | set(user_acts(domain)))
    return ActRecogniser.fit(every if examples is None else examples,
                             [a.name for a in domain.actions],
                             [s.name for s in domain.subtasks], acts)


def recogniser_report(domain: Domain, seed: int) -> RecogniserReport:
    """Held-out accuracy and confusion table: trained on a seeded, stratified four fifths of
    the domain's utterances, tested on the other fifth."""
    check_playable(domain)
    assert domain.play is not None and domain.play.utterances
    train_part, test_part = split_held_out(load_utterances(domain.play.utterances),
                                           np.random.default_rng(seed))
    return evaluate(recogniser_for(domain, train_part), test_part, len(train_part))


def play(domain: Domain, *, policy: Path | None, control: str, user: str | None, seed: int,
         data_dir: Path | None, read: Read, write: Write,
         recogniser: ActRecogniser | None = None) -> PlayResult:
    """One conversation, then the questionnaire; returns what was saved where."""
    check_playable(domain)
    assert domain.play is not None
    templates = Templates.load(domain.play.templates, domain)
    questions = load_questions(domain.play.questions)
    recogniser = recogniser or recogniser_for(domain)
    profile = load_profile(user or "guest", data_dir)
    session = Session.new(profile.name, control, meta={"domain": domain.name,
                                                       "policy": str(policy or "trained now")})
    rng = np.random.default_rng(seed)
    learner, person = _learner(domain, policy, control, rng, templates, recogniser, questions,
                               profile, session, read, write)
    returning = profile.returning
    profile.start_session()
    ended = "step limit"
    try:
        learner.run_episode(0.0, learn=False)
        if learner.tasks[0].outcome(learner.kb) != CONTINUE:
            ended = "goodbye"
        _questionnaire(session, read, write)
    except EndOfConversation as stop:
        ended = "interrupted" if stop.interrupted else "end of input"
    except KeyboardInterrupt:
        ended = "interrupted"
    profile.record_score(person.right, person.answered)
    if person.name and not user:  # a guest who said their name is remembered by it
        profile.name = person.name
    session.meta["returning"] = returning
    session.meta["ended"] = ended
    profile_file = save_profile(profile, data_dir)
    session_file = save_session(session, sessions_dir(data_dir))
    return PlayResult(session, ended, profile_file, session_file, str(policy or "trained now"))


def _learner(domain, policy, control, rng, templates, recogniser, questions, profile, session,
             read, write) -> tuple[FlexHSMQ, TerminalPerson]:
    hierarchy, _, compiler = build(domain)
    person = TerminalPerson(domain, templates, recogniser, questions, profile, session, read,
                            write, lambda: float(rng.random()))
    start = dict(domain.play.returning_user) if profile.returning else {}
    world = HumanWorld(domain, compiler, {s.name: i for i, s in enumerate(domain.subtasks)},
                       person, start=start)
    learner = FlexHSMQ(hierarchy, world, flexible=control == "flexible",
                       alpha=domain.learning.alpha, rng=rng, max_steps=domain.max_steps,
                       kb_radices=kb_radices(domain))
    if policy is not None:
        load_policy(policy, learner, domain)
    else:  # a policy learnt now, in the declared world, with the domain's budget
        trained = train(domain, TrainConfig(control=control, world="declared", seed=0)).learner
        for mine, theirs in zip(learner.q, trained.q):
            mine.weights = theirs.weights
    return learner, person


def _questionnaire(session: Session, read: Read, write: Write) -> None:
    write("robot", "Before you go: please rate a few things from 1 (not at all) to 5 (very "
                   "much).", "Request(Questionnaire)")
    for item in QUESTIONNAIRE:
        for attempt in range(3):
            write("robot", f"({item.id}) {item.text} [1-5]", f"Request({item.id})")
            try:
                line = read()
            except KeyboardInterrupt:
                raise EndOfConversation(True) from None
            if line is None:
                raise EndOfConversation(False)
            rating = parse_rating(line.strip()[:50])
            if rating is not None:
                session.set_answer(item.id, rating)
                break
            if attempt < 2:
                write("robot", "Please answer with a number from 1 to 5.", "Request(Rating)")
