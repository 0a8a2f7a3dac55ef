"""Issue 21: how the quiz robot introduces its questions, through a pipe: the first question of
a session is not "Next one", and a question asked again (the person said "yes" to it, which is
no choice) is said as the same question again, not as a new one ("Try this one: ...")."""

from __future__ import annotations

import re

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.dialogue.nlg import Templates  # noqa: E402
from flexhrl_cli.dialogue.play import recogniser_for  # noqa: E402
from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.errors import SpecError  # noqa: E402
from flexhrl_cli.experiment.runs import train_and_save  # noqa: E402

from .scripted import ASKS, QUIZ, Person, conversation, quiz_answers, transcript  # noqa: E402

NEW = ("next", "here is a question", "try this one", "listen carefully")  # a new question's


@pytest.fixture(scope="module")
def quiz(tmp_path_factory):
    domain = load_domain(QUIZ)
    policy = train_and_save(domain, "flexible", tmp_path_factory.mktemp("quiz-policy"),
                            episodes=1500, seed=1, evaluate=0, world="declared").files[0]
    return domain, policy, recogniser_for(domain)


def session(quiz, tmp_path, person, seed):
    return conversation(quiz, QUIZ, tmp_path, person, seed)


def _questions(log):
    """(text, question) of every line of the robot that asks a bank question."""
    return [(t["text"], t["text"].split(":", 1)[-1].split("?")[0]) for t in log
            if t.get("act") == ASKS]


def test_the_first_question_is_not_next_one(quiz, tmp_path):
    for seed in range(8):
        log = session(quiz, tmp_path / str(seed), Person(quiz_answers(), stop_after=12), seed)
        asked = _questions(log)
        assert asked, transcript(log)
        assert "next" not in asked[0][0].casefold(), asked[0][0]


def test_a_question_asked_again_is_said_as_the_same_one(quiz, tmp_path):
    again = 0
    for seed in range(4):
        person = Person(quiz_answers(**{ASKS: ["yes", "yes", "number two"]}), stop_after=16)
        log = session(quiz, tmp_path / str(seed), person, seed)
        asked = _questions(log)
        for (_, q0), (text, q1) in zip(asked, asked[1:]):
            if q1 == q0:  # the same question again
                again += 1
                assert not any(w in text.casefold() for w in NEW), transcript(log)
                assert "again" in text.casefold() or "once more" in text.casefold(), text
    assert again > 0


def test_no_way_of_asking_for_or_asking_a_question_says_it_is_the_next_one(quiz):
    domain = quiz[0]
    templates = Templates.load(domain.play.templates, domain)  # any of them may be the first
    for act in (ASKS, "Request(Question)"):
        said = templates.variations[act]
        assert not [t for t in said if "next" in t.casefold()], said


YES_NO = ("do", "does", "want", "have", "would", "will", "shall", "can", "could", "is", "are")


def _yes_no(text: str) -> bool:
    """Whether the last sentence of ``text`` is a yes/no question ("Have another guess?")."""
    last = text.replace("!", ".").split(".")[-1].strip().casefold()
    return last.endswith("?") and last.split()[0] in YES_NO


def test_a_wrong_answer_asks_for_another_choice_not_yes_or_no(quiz, tmp_path):
    seen = 0
    for seed in range(6):  # "yes" and "no" name no choice: the robot asks which one
        person = Person(quiz_answers(**{ASKS: "number one"}), stop_after=10)
        log = session(quiz, tmp_path / str(seed), person, seed)
        for t in log:
            if t.get("act") == "Feedback(IncorrectAnswer)+Request(AnswerAgain)":
                seen += 1
                assert not _yes_no(t["text"]), t["text"]
    assert seen > 0


def test_a_clarification_at_a_question_says_it_as_the_same_one(quiz, tmp_path):
    seen = 0
    for seed in range(3):
        chatty = ["I love that film! my kids watch it all the time", "number two"]
        person = Person(quiz_answers(**{ASKS: chatty}), stop_after=10)
        log = session(quiz, tmp_path / str(seed), person, seed)
        for t in log:
            if t.get("act") == "Clarify" and "?" in t["text"].split(".", 1)[-1]:
                seen += 1
                said = t["text"].casefold()
                assert not any(w in said for w in NEW), t["text"]
                assert "again" in said or "once more" in said, t["text"]
    assert seen > 0


def _offered(text: str) -> list[str]:
    """The quoted ways on of a way-on line, but 'repeat', 'skip' and 'bye'."""
    quoted = re.findall(r"'(.+?)'(?=,| or|\.| to|$)", text)  # "'Yes, let's go on', ..."
    return [w for w in quoted if w not in ("repeat", "skip", "bye")]


def test_the_way_on_at_a_yes_no_question_offers_what_to_say_and_it_moves_on(quiz, tmp_path):
    def stuck(person):  # "2" (no choice here) until a way on is offered: then the first way
        said, text = person.heard[-1]
        ways = _offered(text if said == "WayOn" else "")
        return ways[0] if ways else "2"

    person = Person(quiz_answers(**{"Request(KeepPlaying)": stuck,
                                    "Request(PlayGameAgain)": stuck}), stop_after=40)
    log = session(quiz, tmp_path, person, 0)
    ways = [i for i, t in enumerate(log) if t.get("act") == "WayOn"]
    assert ways, transcript(log)
    for i in ways:
        assert _offered(log[i]["text"]), log[i]["text"]
        said = log[i + 1]
        if said["act"] == "End":  # the person's last line
            continue
        assert said["text"] == _offered(log[i]["text"])[0] and said["act"] != "None", said
        assert log[i + 2]["act"] not in ("Clarify", "WayOn"), transcript(log)[i - 2:i + 3]


def test_the_way_on_where_the_person_asks_says_how_to_ask_and_it_works(quiz, tmp_path):
    def stuck(person):  # "hmm" until a way on shows how to ask: then that question
        said, text = person.heard[-1]
        example = re.search(r"like '(.+?\?.+?)'", text) if said == "WayOn" else None
        return example.group(1) if example else "hmm"

    person = Person(quiz_answers(**{"Request(Asker)": "I'll ask you",
                                    "Request(AskerAgain)": "I'll ask you",
                                    "Request(Question)": stuck}), stop_after=14)
    log = session(quiz, tmp_path, person, 0)
    ways = [i for i, t in enumerate(log) if t.get("act") == "WayOn" and
            log[i - 1]["text"] == "hmm"]
    assert ways, transcript(log)
    i = ways[0]
    assert re.search(r"like '(.+?\?.+?)'", log[i]["text"]), log[i]["text"]
    asked = log[i + 1]
    assert asked["speaker"] == "user" and asked["act"] != "None", asked
    assert log[i + 2]["act"] not in ("Clarify", "WayOn"), transcript(log)[i - 2:i + 3]


@pytest.mark.parametrize("key, ok", [("way_on Request(Question)", True),
                                     ("way_on Request(Nonsense)", False),
                                     ("wayon Request(Question)", False)])
def test_a_line_after_one_action_names_a_line_and_an_action(quiz, tmp_path, key, ok):
    path = tmp_path / "nlg.yaml"
    path.write_text(f'format: 1\ntemplates: {{}}\nlines:\n  "{key}": ["Type a question."]\n',
                    encoding="utf-8")
    if ok:
        said = Templates.load(path, quiz[0]).line("way_on", {}, lambda: 0.0, "Request(Question)")
        assert said == "Type a question."
        return
    with pytest.raises(SpecError, match="unknown line") as info:
        Templates.load(path, quiz[0])
    assert (info.value.where or "").startswith(str(path)) and "\n" not in str(info.value)


def test_the_way_on_after_the_persons_question_was_settled_offers_no_old_choices(quiz,
                                                                                 tmp_path):
    their = "How many legs does a spider have? 6, 8 or 10"
    person = Person(quiz_answers(**{
        "Request(Asker)": "I'll ask you", "Request(AskerAgain)": "I'll ask you",
        "Request(Question)": [their, "hmm", "hmm", "hmm", "bye"],
        "Provide(Answer)": "no", "Provide(Answer,Guess)": "no",
        "Express(Failure)+Request(CorrectAnswer)": "it's 8"}), stop_after=20)
    log = session(quiz, tmp_path, person, 0)
    settled = next(i for i, t in enumerate(log) if t["text"] == "it's 8")
    ways = [t["text"] for t in log[settled:] if t.get("act") == "WayOn"]
    assert ways, transcript(log)
    assert not any("number of a choice" in w for w in ways), ways


def test_the_session_score_counts_a_question_given_up_on(quiz, tmp_path):
    said = []
    for seed in range(3):  # every question skipped, then the round ends and the person stops
        person = Person(quiz_answers(**{ASKS: "I don't know", "Request(AnswerAgain)": "skip",
                                        "Request(KeepPlaying)": "I want to stop"}),
                        stop_after=20)
        log = session(quiz, tmp_path / str(seed), person, seed)
        for i, t in enumerate(log):
            score = re.search(r"(\d+) out of (\d+)", t["text"])
            if score and "GlobalGameScore" in t.get("act", ""):
                said.append(t["text"])
                asked = {q for _, q in _questions(log[:i])}
                assert (int(score.group(1)), int(score.group(2))) == (0, len(asked)), t["text"]
    assert said  # "you got 0 out of 3 questions right", not no score at all


def test_the_way_on_at_the_name_question_says_to_type_a_name_and_it_works(quiz, tmp_path):
    person = Person(quiz_answers(**{"Salutation(Greet)": ["", "", "", "I am Zoe"]}),
                    stop_after=6)
    log = session(quiz, tmp_path, person, 0)
    way = next(t for t in log if t.get("act") == "WayOn")
    assert "your name" in way["text"], way["text"]
    named = next(i for i, t in enumerate(log) if t["text"] == "I am Zoe")
    assert log[named]["act"] == "Provide(Name)" and "Zoe" in log[named + 1]["text"]
