"""The one sanitiser: what came from outside is printed on one line, with no live escapes."""

from flexhrl_cli.readers import shown


def test_escape_sequences_and_newlines_are_shown_escaped():
    assert shown("a\x1b]0;pwned\x07b") == "a\\x1b]0;pwned\\x07b"
    assert shown("one\ntwo\rthree\tfour") == "one\\ntwo\\rthree\\tfour"
    assert shown("\x9b31m") == "\\x9b31m"
    assert shown("x\u202ey") == "x\\u202ey"


def test_plain_text_is_left_alone_and_can_be_cut():
    assert shown("Jupiter, £7.50 — ok") == "Jupiter, £7.50 — ok"
    assert shown(42) == "42"
    assert shown("abcdef", limit=4) == "abc…"
