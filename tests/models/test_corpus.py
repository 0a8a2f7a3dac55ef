"""The example-dialogue corpus format (flexhrl_cli.models.corpus): read, write, check, summarise.

``tiny_objects`` builds a small valid corpus as raw JSON objects (a header and two dialogues of
a toy world with the variables ``slot`` and ``conf``); the error tests break one field of one
line and check that the error names that line.  The domain checks use the bundled taxi.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any, Callable

import pytest

from flexhrl_cli.errors import SpecError
from flexhrl_cli.models.corpus import (
    Corpus,
    CorpusHeader,
    Turn,
    corpus_summary,
    load_corpus,
    parse_corpus,
    write_corpus,
)
from flexhrl_cli.domain import load_domain

ROOT = Path(__file__).resolve().parents[2]
TAXI = ROOT / "domains" / "taxi.yaml"


def header_obj(variables: list[str] | None = None, domain: str = "toy") -> dict[str, Any]:
    return {"format": "flexhrl-corpus", "version": 1, "domain": domain, "synthetic": True,
            "description": "A test corpus.", "generator": "tests/models/test_corpus.py",
            "seed": 7, "variables": variables or ["slot", "conf"]}


def turn_obj(dialogue: str, turn: int, system_act: str, user_act: str, before: dict[str, str],
             after: dict[str, str], *, confidence: str | None = "0.8", subtask: str = "root",
             next_subtask: str = "root", user_text: str = "hi") -> dict[str, Any]:
    silent = user_act == "None"
    return {"dialogue": dialogue, "turn": turn, "subtask": subtask, "system_act": system_act,
            "system_text": f"<{system_act}>", "user_act": user_act,
            "user_text": "" if silent else user_text,
            "recognised_act": "None" if silent else user_act,
            "confidence": None if silent else confidence,
            "before": dict(before), "after": dict(after), "next_subtask": next_subtask}


def tiny_objects() -> list[dict[str, Any]]:
    """Header + dialogue d1 (3 turns, one silent) + dialogue d2 (2 turns): file lines 1..6."""
    e, f = {"slot": "empty", "conf": "null"}, {"slot": "filled", "conf": "0.8"}
    return [
        header_obj(),
        turn_obj("d1", 1, "greet", "Greet", e, e),                             # line 2
        turn_obj("d1", 2, "ask", "Provide(Name)", e, f, user_text="Émile"),    # line 3
        turn_obj("d1", 3, "bye", "None", f, f),                                # line 4
        turn_obj("d2", 1, "ask", "Provide(Name)", e, f),                       # line 5
        turn_obj("d2", 2, "bye", "Greet", f, f, confidence="0.3"),             # line 6
    ]


def write_lines(path: Path, objects: list[Any], *, raw: dict[int, str] | None = None) -> Path:
    """One JSON object a line; ``raw`` replaces file line numbers with literal text."""
    lines = [json.dumps(o, ensure_ascii=False) for o in objects]
    for lineno, text in (raw or {}).items():
        lines[lineno - 1] = text
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    return write_lines(tmp_path / "tiny.jsonl", tiny_objects())


# --------------------------------------------------------------------------------------------
# reading, writing, summary


def test_load_tiny(tiny: Path) -> None:
    corpus = load_corpus(tiny)
    assert isinstance(corpus, Corpus)
    assert corpus.header == CorpusHeader(domain="toy", synthetic=True,
                                         description="A test corpus.",
                                         generator="tests/models/test_corpus.py", seed=7,
                                         variables=("slot", "conf"))
    assert len(corpus.turns) == 5
    assert corpus.dialogues == 2
    assert corpus.dialogue_ids == ("d1", "d2")
    assert len(corpus.user_turns) == 4
    assert corpus.user_acts == ("Greet", "None", "Provide(Name)")
    assert corpus.system_acts == ("ask", "bye", "greet")
    groups = corpus.by_dialogue()
    assert list(groups) == ["d1", "d2"]
    assert [t.turn for t in groups["d1"]] == [1, 2, 3]
    second = corpus.turns[1]
    assert second.before == (("slot", "empty"), ("conf", "null"))
    assert second.after_dict() == {"slot": "filled", "conf": "0.8"}
    assert second.before_dict() == {"slot": "empty", "conf": "null"}
    assert second.user_text == "Émile"
    assert corpus.turns[2].confidence is None and not corpus.turns[2].has_user_act
    hash(corpus)  # frozen all the way down


def test_round_trip(tiny: Path, tmp_path: Path) -> None:
    corpus = load_corpus(tiny)
    out = tmp_path / "sub" / "again.jsonl"
    written = write_corpus(out, corpus.header, corpus.turns)
    again = load_corpus(out)
    assert again.header == corpus.header and again.turns == corpus.turns
    assert written.turns == corpus.turns
    # same text as the hand-written file: one object a line, documented key order, UTF-8
    assert out.read_text(encoding="utf-8") == tiny.read_text(encoding="utf-8")
    first_turn = json.loads(out.read_text(encoding="utf-8").splitlines()[1])
    assert list(first_turn) == ["dialogue", "turn", "subtask", "system_act", "system_text",
                                "user_act", "user_text", "recognised_act", "confidence",
                                "before", "after", "next_subtask"]
    assert "Émile" in out.read_text(encoding="utf-8")


def test_write_accepts_plain_dicts_in_any_key_order(tiny: Path, tmp_path: Path) -> None:
    """A generator may pass JSON-like dicts; they are written in the documented key order."""
    objects = tiny_objects()
    header = dict(reversed(list(objects[0].items())))
    turns = [dict(reversed(list(o.items())), before=dict(reversed(list(o["before"].items()))))
             for o in objects[1:]]
    turns[0]["user_text"] = "line\u2028separator"  # not a line break in JSON Lines
    out = tmp_path / "dicts.jsonl"
    corpus = write_corpus(out, header, turns)
    assert corpus.turns[0].user_text == "line\u2028separator"
    assert load_corpus(out).turns == corpus.turns
    lines = out.read_text(encoding="utf-8").split("\n")
    assert lines[2:] == tiny.read_text(encoding="utf-8").split("\n")[2:]
    assert list(json.loads(lines[1])["before"]) == ["slot", "conf"]
    turns[1].pop("after")
    with pytest.raises(SpecError) as info:
        write_corpus(out, header, turns)
    assert info.value.where == f"{out}:3 after"


def test_turn_accepts_mappings() -> None:
    turn = Turn(dialogue="d", turn=1, subtask="root", system_act="ask", system_text="?",
                user_act="None", user_text="", recognised_act="None", confidence=None,
                before={"slot": "empty"}, after={"slot": "empty"}, next_subtask="root")
    assert turn.before == (("slot", "empty"),)
    hash(turn)


def test_write_refuses_what_load_would_reject(tmp_path: Path) -> None:
    header = CorpusHeader("toy", True, "", "", None, ("slot",))
    good = Turn("d", 1, "root", "ask", "", "None", "", "None", None, {"slot": "a"},
                {"slot": "b"}, "root")
    bad = Turn("d", 3, "root", "ask", "", "None", "", "None", None, {"slot": "a"},
               {"slot": "b"}, "root")
    out = tmp_path / "c.jsonl"
    with pytest.raises(SpecError) as info:
        write_corpus(out, header, [good, bad])
    assert info.value.where == f"{out}:3 turn"
    assert not out.exists()
    assert write_corpus(out, header, [good]).dialogues == 1


def test_summary(tiny: Path) -> None:
    summary = corpus_summary(load_corpus(tiny))
    assert summary["dialogues"] == 2
    assert summary["turns"] == 5
    assert summary["user_turns"] == 4
    assert summary["mean_turns_per_dialogue"] == pytest.approx(2.5)
    assert summary["min_turns_per_dialogue"] == 2
    assert summary["max_turns_per_dialogue"] == 3
    assert summary["system_acts"] == 3
    assert summary["user_acts"] == 3
    assert summary["top_user_acts"] == {"Greet": 2, "Provide(Name)": 2}
    assert list(summary["top_user_acts"]) == ["Greet", "Provide(Name)"]  # ties by name


def test_summary_top_ten_and_header_only(tmp_path: Path) -> None:
    e = {"slot": "x", "conf": "y"}
    objects = [header_obj()]
    for i in range(12):  # act a<i> occurs i+1 times
        for _ in range(i + 1):
            objects.append(turn_obj(f"d{len(objects)}", 1, "ask", f"a{i:02d}", e, e))
    summary = corpus_summary(load_corpus(write_lines(tmp_path / "c.jsonl", objects)))
    assert list(summary["top_user_acts"]) == [f"a{i:02d}" for i in range(11, 1, -1)]
    assert summary["top_user_acts"]["a11"] == 12
    assert summary["dialogues"] == 78

    empty = corpus_summary(load_corpus(write_lines(tmp_path / "h.jsonl", [header_obj()])))
    assert empty["dialogues"] == 0 and empty["mean_turns_per_dialogue"] == 0.0


def test_parse_corpus_from_strings() -> None:
    lines = [json.dumps(o) for o in tiny_objects()]
    assert parse_corpus(lines, "mem").dialogues == 2


# --------------------------------------------------------------------------------------------
# every error names its line (and field)


def err(path: Path, **kwargs: Any) -> SpecError:
    with pytest.raises(SpecError) as info:
        load_corpus(path, **kwargs)
    return info.value


def test_missing_file(tmp_path: Path) -> None:
    e = err(tmp_path / "nope.jsonl")
    assert e.where == str(tmp_path / "nope.jsonl") and "not found" in e.message


def test_unreadable_file(tmp_path: Path) -> None:
    e = err(tmp_path)  # a folder
    assert e.where == str(tmp_path) and "cannot read" in e.message


def test_empty_file(tmp_path: Path) -> None:
    path = tmp_path / "e.jsonl"
    path.write_text("", encoding="utf-8")
    e = err(path)
    assert e.where == f"{path}:1" and "empty" in e.message


def test_not_json_gives_line_and_column(tmp_path: Path) -> None:
    path = write_lines(tmp_path / "c.jsonl", tiny_objects(), raw={4: '{"dialogue": "d1",, }'})
    e = err(path)
    assert e.where == f"{path}:4:19"
    assert "not JSON" in e.message and "column 19" in e.message


def test_not_utf8(tmp_path: Path) -> None:
    path = write_lines(tmp_path / "c.jsonl", tiny_objects())
    data = path.read_bytes().split(b"\n")
    data[2] = data[2].replace(b"\xc3\x89", b"\xff")  # the É of line 3
    path.write_bytes(b"\n".join(data))
    e = err(path)
    assert e.where == f"{path}:3" and "UTF-8" in e.message


def test_blank_line(tmp_path: Path) -> None:
    path = write_lines(tmp_path / "c.jsonl", tiny_objects(), raw={3: ""})
    assert err(path).where == f"{path}:3"


def test_line_not_an_object(tmp_path: Path) -> None:
    path = write_lines(tmp_path / "c.jsonl", tiny_objects(), raw={5: "[1, 2]"})
    e = err(path)
    assert e.where == f"{path}:5" and e.found == "a list"


def test_duplicate_key(tmp_path: Path) -> None:
    text = json.dumps(tiny_objects()[1])[:-1] + ', "turn": 1}'
    path = write_lines(tmp_path / "c.jsonl", tiny_objects(), raw={2: text})
    assert err(path).where == f"{path}:2 turn"


def test_header_missing(tmp_path: Path) -> None:
    path = write_lines(tmp_path / "c.jsonl", tiny_objects()[1:])
    e = err(path)
    assert e.where == f"{path}:1 format" and "header" in e.message and e.found == "a turn"


def test_second_header(tmp_path: Path) -> None:
    objects = tiny_objects()
    objects.insert(3, header_obj())
    path = write_lines(tmp_path / "c.jsonl", objects)
    assert err(path).where == f"{path}:4 format"


@pytest.mark.parametrize("key,value,message", [
    ("format", "other-corpus", "not a flexhrl corpus"),
    ("version", 2, "version"),
    ("version", True, "version"),
])
def test_header_of_another_format(tmp_path: Path, key: str, value: Any, message: str) -> None:
    objects = tiny_objects()
    objects[0][key] = value
    e = err(write_lines(tmp_path / "c.jsonl", objects))
    assert e.where == f"{tmp_path / 'c.jsonl'}:1 {key}" and message in e.message


Mutation = Callable[[dict[str, Any]], None]


def _drop(key: str) -> Mutation:
    return lambda o: o.pop(key)


def _set(key: str, value: Any) -> Mutation:
    return lambda o: o.__setitem__(key, value)


@pytest.mark.parametrize("mutate,field", [
    (_drop("generator"), "generator"),
    (_drop("variables"), "variables"),
    (_set("colour", "blue"), "colour"),
    (_set("domain", 3), "domain"),
    (_set("domain", ""), "domain"),
    (_set("synthetic", "yes"), "synthetic"),
    (_set("seed", 1.5), "seed"),
    (_set("seed", False), "seed"),
    (_set("variables", "slot"), "variables"),
    (_set("variables", ["slot", 4]), "variables[1]"),
    (_set("variables", ["slot", "slot"]), "variables[1]"),
])
def test_bad_header_fields(tmp_path: Path, mutate: Mutation, field: str) -> None:
    objects = tiny_objects()
    mutate(objects[0])
    path = write_lines(tmp_path / "c.jsonl", objects)
    assert err(path).where == f"{path}:1 {field}"


def test_seed_may_be_null(tmp_path: Path) -> None:
    objects = tiny_objects()
    objects[0]["seed"] = None
    assert load_corpus(write_lines(tmp_path / "c.jsonl", objects)).header.seed is None


@pytest.mark.parametrize("mutate,field", [
    (_drop("user_text"), "user_text"),
    (_drop("next_subtask"), "next_subtask"),
    (_set("extra", 1), "extra"),
    (_set("turn", "2"), "turn"),
    (_set("turn", 2.0), "turn"),
    (_set("turn", True), "turn"),
    (_set("dialogue", 1), "dialogue"),
    (_set("subtask", ""), "subtask"),
    (_set("system_act", None), "system_act"),
    (_set("system_text", None), "system_text"),
    (_set("user_act", ["Greet"]), "user_act"),
    (_set("recognised_act", 0), "recognised_act"),
    (_set("confidence", 0.8), "confidence"),
    (_set("before", ["empty", "null"]), "before"),
    (_set("after", {"slot": "filled"}), "after.conf"),
    (_set("after", {"slot": "filled", "conf": "0.8", "mood": "ok"}), "after.mood"),
    (_set("before", {"slot": 1, "conf": "null"}), "before.slot"),
])
def test_bad_turn_fields(tmp_path: Path, mutate: Mutation, field: str) -> None:
    objects = tiny_objects()
    mutate(objects[2])  # file line 3
    path = write_lines(tmp_path / "c.jsonl", objects)
    assert err(path).where == f"{path}:3 {field}"


@pytest.mark.parametrize("index,number,message", [
    (2, 3, "not consecutive"),    # d1: 1, 3
    (3, 2, "not consecutive"),    # d1: 1, 2, 2
    (4, 2, "start at turn 1"),    # d2 starts at 2
    (1, 0, "start at turn 1"),
])
def test_turn_numbers(tmp_path: Path, index: int, number: int, message: str) -> None:
    objects = tiny_objects()
    objects[index]["turn"] = number
    e = err(write_lines(tmp_path / "c.jsonl", objects))
    assert e.where == f"{tmp_path / 'c.jsonl'}:{index + 1} turn" and message in e.message


def test_dialogue_reappears(tmp_path: Path) -> None:
    objects = tiny_objects()
    back = copy.deepcopy(objects[1])
    objects.append(back)  # d1 turn 1 again on line 7, after d2 began
    e = err(write_lines(tmp_path / "c.jsonl", objects))
    assert e.where == f"{tmp_path / 'c.jsonl'}:7 dialogue" and "reappears" in e.message


@pytest.mark.parametrize("index,key,value,field", [
    (1, "confidence", None, "confidence"),        # a user act without a confidence
    (3, "confidence", "0.5", "confidence"),       # silence with a confidence
    (3, "recognised_act", "Greet", "recognised_act"),  # silence heard as an act
])
def test_confidence_and_silence(tmp_path: Path, index: int, key: str, value: Any,
                                field: str) -> None:
    objects = tiny_objects()
    objects[index][key] = value
    e = err(write_lines(tmp_path / "c.jsonl", objects))
    assert e.where == f"{tmp_path / 'c.jsonl'}:{index + 1} {field}"


def test_first_problem_wins(tmp_path: Path) -> None:
    objects = tiny_objects()
    objects[4]["turn"] = 9
    objects[2].pop("after")
    path = write_lines(tmp_path / "c.jsonl", objects)
    assert err(path).where == f"{path}:3 after"


def test_error_line_is_one_readable_line(tmp_path: Path) -> None:
    objects = tiny_objects()
    objects[2]["turn"] = 5
    text = str(err(write_lines(tmp_path / "c.jsonl", objects)))
    assert "\n" not in text and ":3 turn:" in text and "found 5" in text and "expected 2" in text


# --------------------------------------------------------------------------------------------
# checks against a domain (the taxi)


@pytest.fixture(scope="module")
def taxi():
    """The taxi with its observed variables only (its bundled corpus logs the hidden ones too)."""
    return load_domain(str(TAXI), overrides=["models.logged=[]"])


TAXI_VARS = ["taxiLoc", "passengerLoc", "passengerDest", "destination", "payment", "salutation",
             "confScore"]


def taxi_state(**changes: str) -> dict[str, str]:
    state = {"taxiLoc": "0,4", "passengerLoc": "R", "passengerDest": "unknown",
             "destination": "unrequested", "payment": "unrequested", "salutation": "none",
             "confScore": "none"}
    state.update(changes)
    return state


def taxi_objects() -> list[dict[str, Any]]:
    s0 = taxi_state()
    s1 = taxi_state(salutation="greeted")
    s2 = taxi_state(salutation="greeted", passengerLoc="Taxi")
    s3 = taxi_state(salutation="greeted", passengerLoc="Taxi", destination="requested",
                    confScore="high")
    s4 = dict(s3, taxiLoc="0,3")
    return [
        header_obj(TAXI_VARS, domain="taxi"),
        turn_obj("t1", 1, "hello", "Greet", s0, s1, confidence="medium"),            # line 2
        turn_obj("t1", 2, "pickup", "None", s1, s2, subtask="get"),                  # line 3
        turn_obj("t1", 3, "askDestination", "Provide(Destination)", s2, s3,
                 confidence="high", subtask="where", next_subtask="nav(G)"),         # line 4
        turn_obj("t1", 4, "north", "None", s3, s4, subtask="nav(G)",
                 next_subtask="nav(G)"),                                             # line 5
    ]


def taxi_err(tmp_path: Path, objects: list[dict[str, Any]], domain: Any) -> SpecError:
    return err(write_lines(tmp_path / "t.jsonl", objects), domain=domain,
               confidence_variable="confScore")


def test_taxi_corpus_loads(tmp_path: Path, taxi: Any) -> None:
    corpus = load_corpus(write_lines(tmp_path / "t.jsonl", taxi_objects()), taxi,
                         confidence_variable="confScore")
    assert corpus.header.variables == tuple(v.name for v in taxi.observed_variables)
    assert corpus.dialogues == 1 and len(corpus.user_turns) == 2
    # written against the domain, it loads back against it
    out = tmp_path / "again.jsonl"
    write_corpus(out, corpus.header, corpus.turns, domain=taxi, confidence_variable="confScore")
    assert load_corpus(out, taxi, confidence_variable="confScore").turns == corpus.turns


def test_taxi_header_checks(tmp_path: Path, taxi: Any) -> None:
    objects = taxi_objects()
    objects[0]["domain"] = "quiz"
    e = taxi_err(tmp_path, objects, taxi)
    assert e.where.endswith("t.jsonl:1 domain") and e.found == "quiz"

    for variables, detail in [
        (TAXI_VARS[:-1], "missing variable 'confScore'"),
        (TAXI_VARS + ["wantedDest"], "unknown or hidden variable 'wantedDest'"),
        (TAXI_VARS[1:] + TAXI_VARS[:1], "another order"),
    ]:
        objects = taxi_objects()
        objects[0]["variables"] = variables
        e = taxi_err(tmp_path, objects, taxi)
        assert e.where.endswith("t.jsonl:1 variables") and detail in e.message


@pytest.mark.parametrize("index,key,value,field", [
    (2, "subtask", "drive", "subtask"),
    (3, "next_subtask", "nav(X)", "next_subtask"),
    (4, "system_act", "fly", "system_act"),
    (4, "system_act", "nav(R)", "system_act"),      # a subtask, not a primitive action
    (3, "confidence", "0.8", "confidence"),
])
def test_taxi_name_checks(tmp_path: Path, taxi: Any, index: int, key: str, value: str,
                          field: str) -> None:
    objects = taxi_objects()
    objects[index - 1][key] = value
    e = taxi_err(tmp_path, objects, taxi)
    assert e.where.endswith(f"t.jsonl:{index} {field}")


@pytest.mark.parametrize("which,variable,value", [
    ("before", "taxiLoc", "10,0"),
    ("after", "passengerLoc", "Z"),
    ("after", "confScore", "0.8"),
])
def test_taxi_value_checks(tmp_path: Path, taxi: Any, which: str, variable: str,
                           value: str) -> None:
    objects = taxi_objects()
    objects[2][which][variable] = value  # file line 3
    e = taxi_err(tmp_path, objects, taxi)
    assert e.where.endswith(f"t.jsonl:3 {which}.{variable}") and e.found == value


def test_confidence_variable_only_checked_when_the_domain_has_it(tmp_path: Path,
                                                                 taxi: Any) -> None:
    objects = taxi_objects()
    objects[3]["confidence"] = "0.8"
    path = write_lines(tmp_path / "t.jsonl", objects)
    assert load_corpus(path, taxi).dialogues == 1  # default "ConfScore": not a taxi variable
    assert err(path, domain=taxi, confidence_variable="confScore").where.endswith(
        "t.jsonl:4 confidence")


def test_structure_checked_without_domain(tmp_path: Path) -> None:
    """Without a domain, names and values are free (the taxi corpus with odd names loads)."""
    objects = taxi_objects()
    objects[1]["subtask"] = "anything"
    objects[1]["before"]["taxiLoc"] = "99,99"
    assert load_corpus(write_lines(tmp_path / "t.jsonl", objects)).dialogues == 1


def test_a_thousand_turns_load(tmp_path: Path) -> None:
    e = {"slot": "x", "conf": "y"}
    objects = [header_obj()] + [turn_obj(f"d{i // 40}", i % 40 + 1, "ask", "Greet", e, e)
                                for i in range(1000)]
    path = write_lines(tmp_path / "big.jsonl", objects)
    corpus = load_corpus(path)
    assert corpus.dialogues == 25 and corpus_summary(corpus)["mean_turns_per_dialogue"] == 40
