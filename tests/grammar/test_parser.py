"""Parsing of the Appendix A notation: spellings, tree shape, and every static error path."""

from __future__ import annotations

import dataclasses
import re

import pytest

from flexhrl_cli.errors import GrammarError
from flexhrl_cli.grammar import (
    ASSIGNMENT, VALUE, Conjunction, Disjunction, Literal, Reference, Term, load_grammar,
    parse_grammar,
)

WHERE = re.compile(r"^.+:\d+(:\d+)?$")


def error_of(text: str, source: str = "g.cfg") -> GrammarError:
    with pytest.raises(GrammarError) as caught:
        parse_grammar(text, source=source)
    assert WHERE.match(caught.value.where), caught.value.where
    return caught.value


# ------------------------------------------------------------------------------------ the tree

def test_rule_heads_with_and_without_dollar_become_symbols_in_order() -> None:
    grammar = parse_grammar("<L> ::= <$root>\n<$root> ::= <A(x)>\n<$root> ::= <A(y)>")
    assert grammar.symbols == ("L", "root")
    assert grammar.display("root") == "$root" and grammar.display("L") == "L"
    assert len(grammar.rules_for("root")) == 2


def test_term_keeps_values_and_nested_terms_apart() -> None:
    grammar = parse_grammar("<$root> ::= <UserName(filled, ConfScore($score))>\n"
                            "<$score> ::= <0.1> | <0.2>")
    term = grammar.rules_for("root")[0].body
    assert isinstance(term, Term) and term.variable == "UserName"
    assert [value.text for value in term.values if isinstance(value, Literal)] == ["filled"]
    nested = term.nested[0]
    assert nested.variable == "ConfScore"
    assert isinstance(nested.values[0], Reference) and nested.values[0].name == "score"


def test_conjunction_binds_tighter_than_disjunction() -> None:
    body = parse_grammar("<$r> ::= <A(x)> ∧ <B(y)> | <C(z)>").rules[0].body
    assert isinstance(body, Disjunction)
    assert isinstance(body.alternatives[0], Conjunction)
    assert isinstance(body.alternatives[1], Term)


def test_numbers_and_strings_are_kept_as_written() -> None:
    body = parse_grammar('<$s> ::= <0.10> | <1.0> | <"0,4"> | <"say \\"hi\\"">').rules[0].body
    assert [alt.text for alt in body.alternatives] == ["0.10", "1.0", "0,4", 'say "hi"']


def test_kinds_are_inferred_through_value_non_terminals() -> None:
    grammar = parse_grammar("<$root> ::= <A($answer)>\n<$answer> ::= <no> | <$yn>\n"
                            "<$yn> ::= <yes> | <maybe>")
    assert grammar.kind_of("root") == ASSIGNMENT
    assert grammar.kind_of("answer") == VALUE and grammar.kind_of("yn") == VALUE


def test_bare_name_is_a_reference_only_to_a_dollarless_head() -> None:
    grammar = parse_grammar("<Top> ::= <A(x)>\n<$root> ::= <Top> ∧ <B(y)>\n"
                            "<$quiz> ::= <root> | <other>")
    conjuncts = grammar.rules_for("root")[0].body.conjuncts
    assert isinstance(conjuncts[0], Reference) and conjuncts[0].name == "Top"
    # `root` is a value here even though `$root` is defined: only `<Root> ::=` heads are bare.
    assert grammar.kind_of("quiz") == VALUE


def test_parsed_tree_is_immutable() -> None:
    grammar = parse_grammar("<$r> ::= <A(x)>")
    with pytest.raises(dataclasses.FrozenInstanceError):
        grammar.rules[0].head = "other"  # type: ignore[misc]


def test_ascii_and_unicode_spellings_give_the_same_tree() -> None:
    unicode = parse_grammar("⟨$r⟩ ::= ⟨A(x)⟩ ∧ ⟨B(y)⟩ ∨ ⟨C(z)⟩")
    for ascii_text in ("<$r> ::= <A(x)> & <B(y)> | <C(z)>",
                       "<$r> ::= <A(x)> /\\ <B(y)> \\/ <C(z)>",
                       "<$r> := <A(x)> and <B(y)> or <C(z)>",
                       "<$r> ::= A(x) ∧ B(y) | C(z)"):
        assert _shape(parse_grammar(ascii_text).rules[0].body) == \
            _shape(unicode.rules[0].body), ascii_text


def _shape(expression: object) -> object:
    """The tree without positions, so differently spaced texts compare equal."""
    if isinstance(expression, Term):
        return (expression.variable, tuple(_shape(v) for v in expression.values),
                tuple(_shape(n) for n in expression.nested))
    if isinstance(expression, (Conjunction, Disjunction)):
        items = getattr(expression, "conjuncts", None) or expression.alternatives
        return (type(expression).__name__, tuple(_shape(item) for item in items))
    if isinstance(expression, Literal):
        return expression.text
    return expression.name


def test_and_or_are_keywords_only_as_whole_words() -> None:
    body = parse_grammar("<$v> ::= <android> | <oracle>").rules[0].body
    assert [alt.text for alt in body.alternatives] == ["android", "oracle"]


def test_multiline_rules_comments_and_nested_groups() -> None:
    grammar = parse_grammar("""
        # the top level, as Appendix A writes it
        <L> ::= <(Quiz(root)) ∧ <$root>>    # grouped twice
              ∨ <(Quiz(RobotAsks)) ∧
                 <$root>>
        <$root> ::= <Salutation(greeting)>
                    ∧ <UserName(known)>   # a rule may continue on the next line
    """)
    assert grammar.symbols == ("L", "root")
    assert isinstance(grammar.rules_for("L")[0].body, Disjunction)
    assert grammar.rules_for("root")[0].position.line == 6


def test_identifiers_may_contain_hyphens_and_unicode() -> None:
    body = parse_grammar("<$g> ::= <semi-provided> | <año>").rules[0].body
    assert [alt.text for alt in body.alternatives] == ["semi-provided", "año"]


def test_load_grammar_reads_utf8_with_bom(tmp_path) -> None:
    path = tmp_path / "quiz.cfg"
    path.write_bytes("\ufeff⟨$root⟩ ::= ⟨A(x)⟩\n".encode("utf-8"))
    grammar = load_grammar(path)
    assert grammar.symbols == ("root",) and grammar.source == str(path)


# ------------------------------------------------------------------------------ syntax errors

def test_syntax_error_has_line_column_found_expected_and_caret() -> None:
    error = error_of("<$a> ::= <A(x)>\n\n<$b> ::= <B(y)> ∧ ∧ <C(z)>\n")
    assert error.where == "g.cfg:3:19"
    assert error.found == "∧"
    assert "an identifier" in error.expected and "'<'" in error.expected
    assert error.context == "<$b> ::= <B(y)> ∧ ∧ <C(z)>\n                  ^"


def test_missing_operator_between_lines_gets_a_hint() -> None:
    error = error_of("<$a> ::= <A(x)>\n          <B(y)>\n")
    assert error.where == "g.cfg:2:13"
    assert "operator" in error.message and error.expected == "'>'"


def test_unexpected_end_of_file_points_at_the_end() -> None:
    error = error_of("<$a> ::= <A(x)> ∧\n")
    assert error.where == "g.cfg:2:1" and error.found == "end of file"


def test_unexpected_character_is_reported() -> None:
    error = error_of("<$a> ::= <A(x)> ; <B(y)>")
    assert error.where == "g.cfg:1:17" and error.found == ";"


def test_unbalanced_brackets_as_in_the_ocr_are_rejected() -> None:
    error = error_of("<L> ::= <(Quiz(root)) ∧ <$root)>\n<$root> ::= <A(x)>")
    assert error.where.startswith("g.cfg:1:")


@pytest.mark.parametrize("text", [
    "<$a>", "<$a> ::=", "::= <A(x)>", "<$a> ::= <A()>", "<$a> ::= <A(x,)>", "<$a> ::= $",
    "<$a> ::= <A(x)>>", "<0.1> ::= <A(x)>", '<$a> ::= <A("x)>', "<$a> ::= <A(x)> | | <B(y)>",
    "<$a> ::= (((", "<$a> ::= <A(x)> and", "\x00",
])
def test_garbage_always_gives_a_grammar_error_with_location(text: str) -> None:
    error_of(text)


def test_empty_grammar_is_an_error() -> None:
    assert error_of("# only a comment\n").where == "g.cfg:1"


# ------------------------------------------------------------------------------ static errors

def test_undefined_non_terminal_is_reported_at_its_use_site() -> None:
    error = error_of("<$root> ::= <A(x)>\n<$root> ::= <A(y)> ∧ <$missing>\n")
    assert error.where == "g.cfg:2:23" and error.found == "$missing"


def test_undefined_value_non_terminal_suggests_a_close_name() -> None:
    error = error_of("<$root> ::= <A($scor)>\n<$score> ::= <0.1>")
    assert error.where == "g.cfg:1:16" and "did you mean 'score'" in error.message


def test_direct_recursion_is_named() -> None:
    error = error_of("<$a> ::= <A(x)>\n<$a> ::= <B(y)> ∧ <$a>")
    assert "$a -> $a" in error.message and error.where == "g.cfg:2:20"


def test_indirect_recursion_names_the_cycle() -> None:
    error = error_of("<$a> ::= <$b>\n<$b> ::= <X($c)>\n<$c> ::= <v> | <$a>\n")
    assert "$a -> $b -> $c -> $a" in error.message and error.where == "g.cfg:3:17"


def test_value_non_terminal_as_conjunct_is_a_mismatch_at_the_use_site() -> None:
    error = error_of("<$root> ::= <A(x)> ∧\n   <$yesno>\n<$yesno> ::= <yes> | <no>")
    assert error.where == "g.cfg:2:5" and "values" in error.message


def test_assignment_non_terminal_as_value_is_a_mismatch_at_the_use_site() -> None:
    error = error_of("<$root> ::= <A($pair)>\n<$pair> ::= <B(x)> ∧ <C(y)>")
    assert error.where == "g.cfg:1:16" and "assignments" in error.message


def test_bare_value_as_conjunct_is_a_mismatch() -> None:
    error = error_of("<$root> ::= <A(x)> ∧ <hello>")
    assert error.where == "g.cfg:1:23" and error.expected == "a term such as Var(hello)"


def test_alternatives_mixing_values_and_assignments_are_rejected() -> None:
    error = error_of("<$v> ::= <yes> | <A(no)>")
    assert error.where == "g.cfg:1:19"


def test_rules_mixing_values_and_assignments_are_rejected() -> None:
    error = error_of("<$v> ::= <yes>\n<$v> ::= <A(no)>")
    assert error.where == "g.cfg:2:1"


def test_term_without_a_value_of_its_own_is_rejected() -> None:
    error = error_of("<$root> ::= <UserName(ConfScore(0.1))>")
    assert error.where == "g.cfg:1:14"


def test_missing_file_is_a_grammar_error(tmp_path) -> None:
    with pytest.raises(GrammarError) as caught:
        load_grammar(tmp_path / "absent.cfg")
    assert caught.value.where == f"{tmp_path / 'absent.cfg'}:1"


def test_directory_is_a_grammar_error(tmp_path) -> None:
    with pytest.raises(GrammarError):
        load_grammar(tmp_path)


def test_invalid_utf8_names_the_line(tmp_path) -> None:
    path = tmp_path / "bad.cfg"
    path.write_bytes(b"<$a> ::= <A(x)>\n<$b> ::= <B(\xff)>\n")
    with pytest.raises(GrammarError) as caught:
        load_grammar(path)
    assert caught.value.where == f"{path}:2"


def test_error_location_uses_the_file_path(tmp_path) -> None:
    path = tmp_path / "quiz.cfg"
    path.write_text("<$a> ::= <A(x)>\n<$a> ::= <$nope>\n", encoding="utf-8")
    with pytest.raises(GrammarError) as caught:
        load_grammar(path)
    assert caught.value.where == f"{path}:2:11"
    assert str(caught.value).startswith(f"{path}:2:11: undefined non-terminal $nope")


def test_absurdly_deep_nesting_is_a_grammar_error_not_a_crash() -> None:
    chain = "\n".join(f"<$s{k}> ::= <$s{k + 1}>" for k in range(1500)) + "\n<$s1500> ::= <A(x)>"
    assert error_of(chain).where == "g.cfg:1"
    assert error_of("<$a> ::= " + "(" * 1000 + "A(x)" + ")" * 1000).where == "g.cfg:1"


def test_control_characters_are_shown_as_code_points() -> None:
    assert error_of("<$a> ::= <A(x)>\x00").found == "U+0000"


def test_windows_line_endings_are_whitespace() -> None:
    grammar = parse_grammar("<$a> ::= <A(x)>\r\n  ∧ <B(y)>\r\n<$b> ::= <C(z)>\r\n")
    assert grammar.symbols == ("a", "b") and grammar.rules[1].position.line == 3
