"""The bounded readers themselves: what they refuse, where they say it is, what they keep."""

from __future__ import annotations

import json

import numpy as np
import pytest

from flexhrl_cli.errors import PolicyFileError, SpecError
from flexhrl_cli.readers import parse_json, parse_yaml, read_npz, safe_name
from flexhrl_cli.readers.limits import MAX_DEPTH, MAX_NODES

from . import make


# ------------------------------------------------------------------------------------ YAML

def test_anchors_aliases_and_merge_keys_still_work():
    data, source = parse_yaml("base: &b {a: 1, b: [x, y]}\nuse: *b\nmore:\n  <<: *b\n  a: 2\n",
                              "f.yaml")
    assert data == {"base": {"a": 1, "b": ["x", "y"]}, "use": {"a": 1, "b": ["x", "y"]},
                    "more": {"a": 2, "b": ["x", "y"]}}
    assert source.where(("more", "a")) == "f.yaml:5 more.a"


def test_yes_and_no_stay_text():
    assert parse_yaml("v: [yes, no, on, off, true]", "f")[0] == {"v": ["yes", "no", "on", "off",
                                                                       True]}


@pytest.mark.parametrize("text, message", [
    (make.list_bomb(), "too many values"),
    (make.map_bomb(6, 20), "too many values"),
    ("a: &r [*r]", "refers to itself"),
    ("a: &r {b: {c: *r}}", "refers to itself"),
    ("a: " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), "nested too deeply"),
    ("a: &a " + "[" * 40 + "]" * 40 + "\nb: " + "[" * 30 + "*a" + "]" * 30, "nested too deeply"),
    ("a: .nan", "not finite"),
    ("a: -.inf", "not finite"),
    ("a: 1.0e+999", "not finite"),
    ("a: " + "1" * 41, "absurdly long"),
    ("a: !!python/name:os.system x", "python/name"),
    ("a: !!set {x}", "tag not allowed"),
    ("? [a]\n: 1", "plain value"),
])
def test_hostile_yaml_is_one_error_with_its_line(text, message):
    with pytest.raises(SpecError) as info:
        parse_yaml("ok: 1\n" + text + "\n", "f.yaml")
    line = info.value.line()
    assert line.startswith("f.yaml:") and "\n" not in line
    assert message in line, line


def test_a_bomb_just_under_the_bound_is_read():
    width = int(MAX_NODES ** 0.25)
    data, _ = parse_yaml(make.list_bomb(3, width), "f")
    assert len(data["x-bomb"]["l3"]) == width


# ------------------------------------------------------------------------------------ JSON

@pytest.mark.parametrize("text, place, message", [
    ('{"a": [1, NaN]}', "f.json:1 a[1]", "not finite"),
    ('{"a": {"b": Infinity}}', "f.json:1 a.b", "not finite"),
    ('{"a": -Infinity}', "f.json:1 a", "not finite"),
    ('{"a":\n 1e400}', "f.json:2 a", "not finite"),
    ('{"a": ' + "7" * 50 + "}", "f.json:1 a", "absurdly long"),
    ('\n\n' + make.deep_json(100_000), "f.json:3", "nested too deeply"),
    ('{"s": "[[[[' + "[" * 1000 + '", "t": 1,}', "f.json:1:", "not JSON"),
])
def test_hostile_json_is_one_error_with_its_place(text, place, message):
    with pytest.raises(SpecError) as info:
        parse_json(text, "f.json")
    line = info.value.line()
    assert line.startswith(place) and message in line and "\n" not in line, line


def test_brackets_inside_strings_do_not_count_as_depth():
    text = json.dumps({"s": "[" * 10_000, "t": ['"]' * 5]})
    assert parse_json(text, "f")["s"] == "[" * 10_000


def test_json_keeps_ordinary_numbers():
    assert parse_json('{"a": 1.5, "b": -3, "c": 1e300}', "f") == {"a": 1.5, "b": -3, "c": 1e300}


# ------------------------------------------------------------------------------------- .npz

def test_npz_round_trip(tmp_path):
    path = tmp_path / "a.npz"
    np.savez_compressed(path, x=np.arange(5.0), y=np.eye(2, dtype=np.int64))
    arrays = read_npz(path)
    assert arrays["x"].tolist() == [0, 1, 2, 3, 4] and arrays["y"].shape == (2, 2)


@pytest.mark.parametrize("members, message", [
    ({"x": make.npy_header((10**10,))}, "too large"),
    ({"x": make.npy_header((10,)) + bytes(16)}, "does not match its header"),
    ({"x": make.npy(np.array([1, None], dtype=object))}, "object array"),
    ({"x": make.npy(np.array([1.0, np.inf]))}, "not finite"),
    ({"x": b"not an array"}, "is damaged"),
])
def test_hostile_npz_is_one_error(tmp_path, members, message):
    path = make.npz(tmp_path / "a.npz", members)
    with pytest.raises(PolicyFileError) as info:
        read_npz(path, what="policy file")
    assert message in info.value.line() and str(path) in info.value.line()


# ------------------------------------------------------------------------------------ names

@pytest.mark.parametrize("name", ["../x", "..", ".hidden", "a/b", "/abs", "a\\b", "", "x" * 101,
                                  "nul\0"])
def test_names_that_would_leave_their_folder(name):
    with pytest.raises(SpecError):
        safe_name(name, "where")


@pytest.mark.parametrize("name", ["taxi", "quiz-2", "my_domain.v2"])
def test_plain_names_are_kept(name):
    assert safe_name(name, "where") == name
