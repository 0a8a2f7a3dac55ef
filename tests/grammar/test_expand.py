"""Expansion: hand-counted state spaces, Appendix A, limits and every expansion-time error."""

from __future__ import annotations


import pytest

from flexhrl_cli.errors import GrammarError
from flexhrl_cli.grammar import count_symbol, expand_symbol, parse_grammar

SCORES = ("0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0")

# Table IV of the paper (quiz domain): the known state variables and their values.
TABLE_IV = {
    "Quiz": ("root", "UserAsks", "RobotAsks"),
    "Salutation": ("null", "none", "greeting", "withName", "regreeting", "closing"),
    "UserName": ("null", "unknown", "filled", "known"),
    "ConfScore": ("null", *SCORES),
    "Confirmed": ("null", "no", "yes"),
    "PlayGame": ("null", "unknown", "no", "yes", "ready"),
    "Instructions": ("null", "unprovided", "provided"),
    "Asker": ("null", "unknown", "robot", "user"),
    "QuizGame": ("null", "unplayed", "playing", "semiplayed", "played", "interrupted",
                 "keepPlaying", "stopPlaying"),
    "GameFun": ("null", "unknown", "no", "yes"),
    "GameOver": ("null", "no", "yes"),
    "GameInstructions": ("null", "unprovided", "provided"),
    "QuestionState": ("null", "unknown", "unasked", "confirmed", "askedWithoutAnswers",
                      "askedWithAnswers", "reaskedWithoutAnswers", "reaskedWithAnswers",
                      "reaskedWithoutAcknowledgement", "askedButHeardBefore",
                      "askedButUnheardBefore", "askedWithUnknownQuestion"),
    "AnswerState": ("null", "unanswered", "unclassified", "correct", "incorrect", "unknown",
                    "revealed"),
    "MaxQuestions": ("null", "no", "yes"),
    "GameScore": ("null", "unknown", "good", "bad"),
    "GlobalGameScore": ("null", "unprovided", "semi-provided", "provided"),
    "ExpressedScore": ("null", "no", "yes"),
}

VALUE_RULES = """
<$score> ::= <0.1> | <0.2> | <0.3> | <0.4> | <0.5> | <0.6> | <0.7> | <0.8> | <0.9> | <1.0>
<$yesno> ::= <yes> | <no>
<$knownunknown> ::= <known> | <unknown>
"""

# 1 + 2 + 10 + 20 = 33 states.
THIRTY_THREE = """
<$root> ::= <Salutation(none)>
<$root> ::= <Salutation(greeting)> ∧ <UserName($knownunknown)>
<$root> ::= <Salutation(greeting)> ∧ <UserName(filled,ConfScore($score))>
<$root> ::= <Salutation(greeting)> ∧ <UserName(filled,ConfScore($score))> ∧ <Confirmed($yesno)>
""" + VALUE_RULES

# A fragment of Appendix A, cleaned of OCR damage. Hand counts per rule are in the comments.
APPENDIX_FRAGMENT = """
<L> ::= <(Quiz(root)) ∧ <$root>> ∨ <(Quiz(RobotAsks)) ∧ <$subgame>>
      ∨ <(Quiz(UserAsks)) ∧ <$subgame>>
<$root> ::= <Salutation($noneclosing)>                                            # 2
<$root> ::= <Salutation(greeting)> ∧ <UserName($knownunknown)>                    # 2
<$root> ::= <Salutation(greeting)> ∧ <UserName(filled,ConfScore($score))>         # 10
<$root> ::= <Salutation(greeting)> ∧ <UserName(filled,ConfScore($score))>
            ∧ <Confirmed($yesno)>                                                 # 20
<$root> ::= <Salutation(withName)> ∧ <UserName(known)>                            # 1
<$root> ::= <$userKnownAndGreeted> ∧ <PlayGame(no,ConfScore($score))>             # 10
<$root> ::= <$userKnownAndGreeted> ∧ <PlayGame(ready)> ∧ <GameOver(yes)>          # 1
<$root> ::= <$userKnownAndGreeted> ∧ <PlayGame(ready)> ∧ <Instructions(unprovided)> # 1
<$root> ::= <$userKnownAndGreeted> ∧ <PlayGame(unknown)>                          # 1
<$root> ::= <$userKnownAndGreeted> ∧ <PlayGame(yes,ConfScore($score))>            # 10
<$root> ::= <$userKnownAndGreeted> ∧ <$userReadyAndInstructed> ∧
            <Asker($robotuser,ConfScore($score))>                                 # 20
<$root> ::= <$userKnownAndGreeted> ∧ <$userReadyAndInstructed> ∧
            <Asker($robotuser)> ∧ <QuizGame($gamestatus)>                         # 10
<$subgame> ::= <GameInstructions(provided)> ∧ <PlayGame($yesno,ConfScore($score))> # 20
<$subgame> ::= <GameInstructions(provided)> ∧ <PlayGame(unknown)>                 # 1
<$subgame> ::= <GameInstructions(unprovided)>                                     # 1
<$subgame> ::= <$userReadyToPlay> ∧ <GameOver(yes)>                               # 1
<$subgame> ::= <$userReadyToPlay> ∧ <QuestionState($question)>                    # 8
<$subgame> ::= <$userReadyToPlay> ∧ <QuestionState(askedWithAnswers)> ∧
               (AnswerState(unclassified,ConfScore($score)))                      # 10
<$subgame> ::= <$userReadyToPlay> ∧ <QuestionState(askedWithAnswers)> ∧
               ⟨AnswerState($correctincorrect)⟩                                   # 2
<$subgame> ::= <$userReadyToPlay> ∧ <QuestionState(askedWithAnswers)> ∧
               ⟨AnswerState($unknownunanswered)⟩                                  # 2
<$userKnownAndGreeted> ::= <Salutation(regreeting)> ∧ <UserName(known)>
<$userReadyAndInstructed> ::= <PlayGame(ready)> ∧ <Instructions(provided)>
<$userReadyToPlay> ::= <GameInstructions(provided)> ∧ <PlayGame(ready)>
<$correctincorrect> ::= <correct> | <incorrect>
<$gamestatus> ::= <unplayed> | <playing> | <semiplayed> | <played> | <interrupted>
<$noneclosing> ::= <none> | <closing>
<$question> ::= <$questionasked> | <$questionheard> | <$questionstatus>
<$questionasked> ::= <askedWithUnknownQuestion> | <reaskedWithoutAcknowledgement>
<$questionheard> ::= <askedButHeardBefore> | <askedButUnheardBefore>
<$questionstatus> ::= <unknown> | <unasked> | <askedWithoutAnswers> | <reaskedWithoutAnswers>
<$robotuser> ::= <robot> | <user>
<$unknownunanswered> ::= <unknown> | <unanswered>
""" + VALUE_RULES


def expand(text: str, symbol: str = "root", variables=None, limit: int = 100_000):
    return expand_symbol(parse_grammar(text, source="g.cfg"), symbol, variables=variables,
                         limit=limit)


def error_of(text: str, symbol: str = "root", variables=None, limit: int = 100_000):
    with pytest.raises(GrammarError) as caught:
        expand(text, symbol, variables, limit)
    return caught.value


# -------------------------------------------------------------------------- hand-counted sizes

def test_thirty_three_states_in_written_order() -> None:
    states = expand(THIRTY_THREE, variables=TABLE_IV)
    assert len(states) == 33 == count_symbol(parse_grammar(THIRTY_THREE), "$root")
    assert states[0] == {"Salutation": "none"}
    assert states[1] == {"Salutation": "greeting", "UserName": "known"}
    assert states[3] == {"Salutation": "greeting", "UserName": "filled", "ConfScore": "0.1"}
    assert states[13] == {"Salutation": "greeting", "UserName": "filled", "ConfScore": "0.1",
                          "Confirmed": "yes"}
    assert states[-1] == {"Salutation": "greeting", "UserName": "filled", "ConfScore": "1.0",
                          "Confirmed": "no"}


def test_nested_term_is_an_extra_conjunct_per_value() -> None:
    states = expand("<$root> ::= <UserName(filled,ConfScore($score))>" + VALUE_RULES)
    assert states == [{"UserName": "filled", "ConfScore": s} for s in SCORES]


def test_grid_values_are_joined_with_commas() -> None:
    states = expand("<$root> ::= <taxiLoc(0,4)> ∧ <passenger(\"4,0\")>",
                    variables={"taxiLoc": ["0,4"], "passenger": ["4,0"]})
    assert states == [{"taxiLoc": "0,4", "passenger": "4,0"}]


def test_grid_of_value_non_terminals_is_their_cross_product() -> None:
    states = expand("<$root> ::= <taxiLoc($row,$col)>\n<$row> ::= <0> | <1>\n"
                    "<$col> ::= <0> | <1> | <2>")
    assert [s["taxiLoc"] for s in states] == ["0,0", "0,1", "0,2", "1,0", "1,1", "1,2"]


def test_unicode_and_ascii_spellings_expand_identically() -> None:
    unicode = "⟨$root⟩ ::= ⟨A(x)⟩ ∧ ⟨B($v)⟩ ∨ ⟨C(z)⟩\n⟨$v⟩ ::= ⟨p⟩ ∨ ⟨q⟩"
    ascii_ = "<$root> ::= <A(x)> & <B($v)> | <C(z)>\n<$v> ::= <p> | <q>"
    words = "<$root> := A(x) and B($v) or C(z)\n<$v> ::= p or q"
    assert expand(unicode) == expand(ascii_) == expand(words)
    assert len(expand(unicode)) == 3


def test_multiline_rules_and_comments_expand() -> None:
    text = ("# initial states\n<$root> ::= <A(x)>   # first\n   ∧ <B($v)>\n"
            "<$v> ::= <p>\n   | <q>  # second value\n")
    assert expand(text) == [{"A": "x", "B": "p"}, {"A": "x", "B": "q"}]


def test_duplicates_are_removed_keeping_the_first() -> None:
    text = "<$root> ::= <A(x)> ∧ <B(y)>\n<$root> ::= <B(y)> ∧ <A(x)> | <A(z)>\n<$root> ::= <A(x)>"
    assert expand(text) == [{"A": "x", "B": "y"}, {"A": "z"}, {"A": "x"}]
    assert count_symbol(parse_grammar(text), "root") == 4  # an upper bound


def test_repeating_the_same_assignment_is_not_a_contradiction() -> None:
    assert expand("<$root> ::= <A(x)> ∧ <$a>\n<$a> ::= <A(x)> ∧ <B(y)>") == [{"A": "x", "B": "y"}]


def test_start_symbol_without_dollar_and_symbol_spellings() -> None:
    text = "<L> ::= <Quiz(root) ∧ $root> ∨ <Quiz(RobotAsks) ∧ $root>\n<$root> ::= <A(x)>"
    grammar = parse_grammar(text)
    for name in ("L", "<L>", "$L"):
        assert expand_symbol(grammar, name) == [{"Quiz": "root", "A": "x"},
                                                {"Quiz": "RobotAsks", "A": "x"}]
    assert expand_symbol(grammar, "$root") == expand_symbol(grammar, "<$root>") == [{"A": "x"}]


def test_appendix_fragment_matches_the_hand_count() -> None:
    grammar = parse_grammar(APPENDIX_FRAGMENT, source="appendix.cfg")
    root = expand_symbol(grammar, "root", variables=TABLE_IV)
    subgame = expand_symbol(grammar, "subgame", variables=TABLE_IV)
    assert len(root) == 2 + 2 + 10 + 20 + 1 + 10 + 1 + 1 + 1 + 10 + 20 + 10 == 88
    assert len(subgame) == 20 + 1 + 1 + 1 + 8 + 10 + 2 + 2 == 45
    top = expand_symbol(grammar, "L", variables=TABLE_IV)
    assert len(top) == 88 + 45 + 45
    assert {"Quiz": "UserAsks", "GameInstructions": "provided", "PlayGame": "ready",
            "QuestionState": "askedWithAnswers", "AnswerState": "unanswered"} in top


def test_expansion_is_deterministic_and_returns_fresh_dicts() -> None:
    grammar = parse_grammar(APPENDIX_FRAGMENT)
    first = expand_symbol(grammar, "L", variables=TABLE_IV)
    first[0]["Quiz"] = "tampered"
    assert expand_symbol(grammar, "L", variables=TABLE_IV)[0]["Quiz"] == "root"


def test_without_variables_nothing_is_checked() -> None:
    assert expand("<$root> ::= <Anything(goes)>") == [{"Anything": "goes"}]


# ----------------------------------------------------------------------------- expansion errors

def test_unknown_variable_is_reported_at_the_term() -> None:
    error = error_of("<$root> ::= <Salutation(greeting)>\n<$root> ::= <Salutaton(none)>",
                     variables=TABLE_IV)
    assert error.where == "g.cfg:2:14" and "did you mean 'Salutation'" in error.message


def test_unknown_value_lists_the_allowed_values() -> None:
    error = error_of("<$root> ::= <A(x)> ∧\n  <Salutation(hello)>", variables={
        "A": ["x"], "Salutation": TABLE_IV["Salutation"]})
    assert error.where == "g.cfg:2:15" and error.found == "hello"
    assert error.expected == "one of null, none, greeting, withName, regreeting, closing"


def test_unknown_value_from_a_value_non_terminal_names_it() -> None:
    error = error_of("<$root> ::= <ConfScore($score)>" + VALUE_RULES,
                     variables={"ConfScore": SCORES[:5]})
    assert error.where == "g.cfg:1:24" and error.found == "0.6" and "$score" in error.message


def test_numbers_match_values_exactly_as_written() -> None:
    error = error_of("<$root> ::= <ConfScore(1)>", variables={"ConfScore": SCORES})
    assert error.found == "1"


def test_many_allowed_values_are_abbreviated() -> None:
    error = error_of("<$root> ::= <Cell(99)>", variables={"Cell": [str(i) for i in range(40)]})
    assert error.expected.endswith(", ... (28 more)")


def test_contradictory_conjunction_names_the_rule_line() -> None:
    text = "<$root> ::= <A(x)>\n<$root> ::= <Salutation(greeting)> ∧ <$named>\n" \
           "<$named> ::= <Salutation(withName)> ∧ <UserName(known)>"
    error = error_of(text)
    assert error.where == "g.cfg:2:39" and "line 2" in error.message
    assert "Salutation" in error.message


def test_contradiction_inside_a_nested_term() -> None:
    assert error_of("<$root> ::= <A(x, A(y))>").where == "g.cfg:1:19"


def test_unknown_symbol_lists_the_defined_ones() -> None:
    error = error_of("<$root> ::= <A(x)>", symbol="rot")
    assert error.where == "g.cfg:1" and "did you mean 'root'" in error.message


def test_value_symbol_cannot_be_expanded_into_states() -> None:
    error = error_of("<$root> ::= <A($v)>\n<$v> ::= <x>", symbol="v")
    assert error.where == "g.cfg:2:1"


def test_limit_is_checked_by_counting_before_expanding() -> None:
    conjuncts = " ∧ ".join(f"<A{i}($d)>" for i in range(12))
    text = f"<$root> ::= {conjuncts}\n<$d> ::= " + " | ".join(f"<{i}>" for i in range(10))
    error = error_of(text)  # 10**12 states: this returns at all only because it counts first
    assert error.found == 10 ** 12 and error.where == "g.cfg:1:1"
    assert "1,000,000,000,000" in error.message


def test_limit_is_inclusive() -> None:
    assert len(expand(THIRTY_THREE, limit=33)) == 33
    assert error_of(THIRTY_THREE, limit=32).found == 33


def test_shared_sub_symbols_are_counted_without_blowing_up() -> None:
    # 60 levels of `$sK ::= $s(K-1) ∧ ... | ...` share sub-symbols: memoised counting is instant.
    lines = ["<$s0> ::= <A0(x)> | <A0(y)>"]
    lines += [f"<$s{k}> ::= <$s{k - 1}> ∧ <A{k}(x)> | <$s{k - 1}> ∧ <A{k}(y)>"
              for k in range(1, 60)]
    grammar = parse_grammar("\n".join(lines))
    assert count_symbol(grammar, "s59") == 2 ** 60
    with pytest.raises(GrammarError):
        expand_symbol(grammar, "s59")
