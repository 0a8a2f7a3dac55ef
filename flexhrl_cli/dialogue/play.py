"""`flexhrl play` as a library function: a frozen policy talking with a person.

Reading and writing go through callables, so the terminal, a pipe or a test can be the person.
Learning is off; the profile and the session log are saved however the conversation ends.
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..engine import CONTINUE, FlexHSMQ
from ..errors import FlexHRLError, SpecError, UsageError
from ..experiment.policy import load_policy
from ..models.recording import user_acts
from ..experiment.train import TrainConfig, train
from ..domain.model import Domain
from ..world.human import HumanWorld
from ..world.world import build, kb_radices
from .conversation import EndOfConversation, TerminalPerson, is_end
from .nlg import Templates
from .everyday import RecogniserReport, evaluate, split_held_out
from .nlu import ActRecogniser, Utterance, load_utterances, normalise
from .words import load_off_topic
from .profile import (ENV_VAR, PROFILES, Profile, load_profile, merge_profile, profile_path,
                      resolve_data_dir)
from .questionnaire import (SESSIONS, Session, parse_rating, questionnaire_of, save_session,
                            sessions_dir)
from .questions import load_questions

Read = Callable[[], "str | None"]
Write = Callable[[str, str, str], None]  # (speaker, text, dialogue act)


@dataclass
class PlayResult:
    session: Session
    ended: str  # "goodbye" (the robot's), "asked" (the person's), "end of input",
    #             "interrupted" (Ctrl-C) or "step limit"
    profile_file: Path | None  # None when the profile could not be read (``problem``)
    session_file: Path
    policy: str
    problem: str = ""  # why the profile was left alone


def check_playable(domain: Domain) -> None:
    play = domain.play
    if play is None or not (play.templates and play.utterances):
        raise SpecError("the domain cannot be played", where=domain.source,
                        expected="a 'play:' section with templates and utterances")


def check_writable(data_dir: str | Path | None = None) -> Path:
    """Make sure profiles and sessions can be written under the data folder, before anything
    is said; ``UsageError`` naming the folder otherwise."""
    import tempfile

    root = resolve_data_dir(data_dir)
    for folder in (root / PROFILES, root / SESSIONS):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-check-"):
                pass
        except OSError as exc:
            raise UsageError(f"cannot write in the data folder: {exc.strerror or exc}",
                             where=str(folder), expected="a writable folder (--data-dir or "
                             f"${ENV_VAR})") from None
    return root


def recogniser_for(domain: Domain, examples: list[Utterance] | None = None) -> ActRecogniser:
    """The dialogue-act recogniser, trained on the domain's labelled utterances (or on
    ``examples``, a part of them)."""
    assert domain.play is not None and domain.play.utterances
    every = load_utterances(domain.play.utterances)
    acts = sorted({e.act for e in every} | set(user_acts(domain)))
    return ActRecogniser.fit(every if examples is None else examples,
                             [a.name for a in domain.actions],
                             [s.name for s in domain.subtasks], acts,
                             name_requests=domain.play.role("name_request"),
                             choices=slot_words(domain),
                             words_acts=(*domain.play.role("later"), *domain.play.role("repeat")),
                             words_alone=domain.play.words_alone,
                             acknowledge=domain.play.role("acknowledge"),
                             off_topic=load_off_topic(domain.play.off_topic)
                             if domain.play.off_topic else (),
                             word_support=domain.play.word_support,
                             **({} if domain.play.text_support is None
                                else {"text_support": domain.play.text_support}))


def recogniser_report(domain: Domain, seed: int) -> RecogniserReport:
    """Held-out accuracy and confusion table: trained on a seeded, stratified four fifths of
    the domain's utterances, tested on the other fifth."""
    check_playable(domain)
    assert domain.play is not None and domain.play.utterances
    train_part, test_part = split_held_out(load_utterances(domain.play.utterances),
                                           np.random.default_rng(seed))
    return evaluate(recogniser_for(domain, train_part), test_part, len(train_part),
                    choices=slot_words(domain))


def slot_words(domain: Domain) -> tuple[str, ...]:
    """Every word of the `play:` slots (they count as naming a choice: ``hasAnswer``)."""
    assert domain.play is not None
    return tuple(w for s in domain.play.slots for _, words in s.words for w in words)


def play(domain: Domain, *, policy: Path | None, control: str, user: str | None, seed: int,
         data_dir: Path | None, read: Read, write: Write,
         recogniser: ActRecogniser | None = None, questionnaire: bool = True,
         meta: dict | None = None) -> PlayResult:
    """One conversation, then the questionnaire; returns what was saved where.

    Files are checked before anything is said.  The session and the profile are filed under
    ``user`` if given, else under the name the person gave (else "guest"); the profile update
    is merged into what is saved under a file lock.  However it ends (the robot's goodbye, the
    person's "bye", Ctrl-C, end of input), everything is saved.
    """
    check_playable(domain)
    assert domain.play is not None
    check_writable(data_dir)
    templates = Templates.load(domain.play.templates, domain)
    questions = load_questions(domain.play.questions) if domain.play.questions else ()
    recogniser = recogniser or recogniser_for(domain)
    profile = load_profile(user, data_dir) if user else Profile("guest")
    before = copy.deepcopy(profile)
    session = Session.new(profile.name, control, meta={"domain": domain.name,
                                                       "policy": str(policy or "trained now"),
                                                       **(meta or {})})
    session.questions = questionnaire_of(domain)
    rng = np.random.default_rng(seed)
    learner, person, world = _learner(domain, policy, control, rng, templates, recogniser,
                                      questions, profile, session, read, write)
    returning = profile.returning
    profile.start_session()
    if user is None:  # a name typed in the conversation: a known one is looked up
        person.lookup = lambda name: load_profile(name, data_dir)
        person.namesake = lambda name: _namesake(name, data_dir)
        person.guest_spread = _guests(data_dir)
    ended, still_open = "step limit", True
    try:
        learner.run_episode(0.0, learn=False)
        if learner.tasks[0].outcome(learner.kb) != CONTINUE:
            ended = "goodbye"
    except (EndOfConversation, KeyboardInterrupt) as stop:
        ended = stop.why if isinstance(stop, EndOfConversation) else "interrupted"
        still_open = ended not in ("end of input", "nothing understood")
        person.say(person.line("lost" if ended == "nothing understood" else "closing"),
                   "Closing", "")
    if questionnaire and still_open:
        try:
            _questionnaire(session, person, read, write)
        except EndOfConversation:
            pass
    if person.before is not None:  # the person turned out to be a returning one
        profile, before, returning = person.profile, person.before, True
    profile.record_score(person.right, person.answered)
    name = user or person.filed_as or person.name or "guest"
    session.user = name
    session.meta.update(returning=returning, ended=ended, steps=learner.steps)
    if person.profile_problem:
        session.meta["profile_problem"] = person.profile_problem
    session_file = save_session(session, sessions_dir(data_dir))  # first: nothing said is lost
    problem = person.profile_problem
    profile_file = None
    if not problem:
        try:
            profile_file = merge_profile(before, profile, name, data_dir)
        except FlexHRLError as exc:  # e.g. the profile went bad meanwhile: it is left alone
            problem = exc.line()
    return PlayResult(session, ended, profile_file, session_file, str(policy or "trained now"),
                      problem)


def _namesake(name: str, data_dir: Path | None) -> str:
    """A name for a second person called ``name``: "Martina 2" (the first one free)."""
    for k in range(2, 1000):
        candidate = f"{name} {k}"
        if not profile_path(candidate, data_dir).exists():
            return candidate
    return f"{name} {os.getpid()}"


def _guests(data_dir: Path | None, most: int = 100_000) -> int:
    """How many sessions the data folder holds (at most ``most``): a guest's start in the
    question bank."""
    try:
        with os.scandir(sessions_dir(data_dir)) as entries:
            return sum(1 for _, e in zip(range(most), entries) if e.name.endswith(".json"))
    except OSError:
        return 0


def play_rules(learner: FlexHSMQ, world: HumanWorld, person: TerminalPerson,
               domain: Domain) -> Callable:
    """The frozen policy's greedy choice under the `play:` section's limits: the reveal action
    once the person has had ``reveal.after`` wrong tries at a question, no system act more
    than ``repeat_limit`` times in a row (when something else is available), and an action the
    person asked for earlier (``TerminalPerson.pending``) as soon as it is available.  They
    change only which action is picked, never the world."""
    assert domain.play is not None
    limit, reveal = domain.play.repeat_limit, domain.play.reveal
    names = [a.name for a in domain.actions]

    def name_of(m: int, a: int) -> str:
        p = learner.tasks[m].primitives[a]
        return names[p] if p >= 0 else ""

    def choose(m: int, available: tuple[int, ...], kb, u) -> int:
        wanted = person.take_pending({name_of(m, a) for a in available} - {""}, choosing=True)
        if wanted:  # the person asked for it earlier: done at the first point it can be
            return next(a for a in available if name_of(m, a) == wanted.act)
        if reveal is not None and person.tries >= reveal[1]:
            for a in available:
                if name_of(m, a) == reveal[0]:
                    return a
        options = available
        if limit is not None and world.run >= limit:
            options = tuple(a for a in available if name_of(m, a) != world.last_action) \
                or available
        q = learner.q[m]
        offsets = q.offsets(kb)
        return max(options, key=lambda a: (sum(q.weights[o + a] for o in offsets), -a))

    return choose


def _learner(domain, policy, control, rng, templates, recogniser, questions, profile, session,
             read, write) -> tuple[FlexHSMQ, TerminalPerson, HumanWorld]:
    hierarchy, _, compiler = build(domain)
    person = TerminalPerson(domain, templates, recogniser, questions, profile, session, read,
                            write, lambda: float(rng.random()))
    start = dict(domain.play.returning_user) if profile.returning else {}
    world = HumanWorld(domain, compiler, {s.name: i for i, s in enumerate(domain.subtasks)},
                       person, start=start, ends=hierarchy.tasks[0].outcome,
                       flexible=control == "flexible")
    learner = FlexHSMQ(hierarchy, world, flexible=control == "flexible",
                       alpha=domain.learning.alpha, rng=rng, max_steps=domain.max_steps,
                       kb_radices=kb_radices(domain))
    if policy is not None:
        load_policy(policy, learner, domain)
    else:  # a policy learnt now, in the declared world, with the domain's budget
        trained = train(domain, TrainConfig(control=control, world="declared", seed=0),
                        reference=True).learner
        for mine, theirs in zip(learner.q, trained.q):
            mine.weights = theirs.weights
    learner.policy = play_rules(learner, world, person, domain)
    return learner, person, world


#: Lines that skip the rest of the questionnaire ("no" is not one: to "Was it easy to answer
#: questions?" it is an answer, and the robot asks for a number).
SKIP = frozenset({"skip", "no thanks", "later"})


def _questionnaire(session: Session, person: TerminalPerson, read: Read, write: Write) -> None:
    """The nine ratings; "skip" (or "bye") skips the rest, and every rating given is kept."""
    write("robot", "Before you go: please rate a few things from 1 (not at all) to 5 (very "
                   "much), or type 'skip'.", "Request(Questionnaire)")
    for item in session.questions:
        for attempt in range(3):
            write("robot", f"({item.id}) {item.text} [1-5]", f"Request({item.id})")
            try:
                line = read()
            except KeyboardInterrupt:
                return
            if line is None:
                return
            text = line.strip()[:50]
            if normalise(text) in SKIP or is_end(text):
                session.meta["questionnaire"] = "skipped"
                return
            rating = parse_rating(text)
            if rating is not None:
                session.set_answer(item.id, rating)
                break
            if attempt < 2:
                write("robot", "Please answer with a number from 1 to 5 (1: not at all, 5: very "
                      "much), or 'skip'.", "Request(Rating)")
