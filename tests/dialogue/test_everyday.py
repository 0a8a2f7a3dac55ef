"""The everyday-replies yardstick (issue 21): a probe file's right / None / WRONG counts, its
fixed dev/test halves, bad probe files as one line with exit status 2, and `--probe` itself."""

from __future__ import annotations

import pytest

from flexhrl_cli.dialogue.everyday import check_probes, load_probes, report_lines, score
from flexhrl_cli.errors import SpecError

from .scripted import QUIZ, ROOT, TAXI, piped

TINY = """\
- at: ask
  subtask: root
  replies:
    - ["here you go", Pay]          # dev: right
    - ["no", [Deny, None]]          # test: right (None is allowed)
    - ["five pounds", None]         # dev: WRONG (Pay)
    - ["what?", Repeat]             # test: None (a miss)
- at: greet
  subtask: root
  choices: [red]
  replies:
    - ["hi", Greet]                 # dev: right
    - ["take me to red", [Go, None]]  # test: WRONG (Greet)
"""


class Canned:
    """A recogniser that answers from a table (what `score` asks of one, and nothing more)."""

    acts = ("Pay", "Deny", "Repeat", "Greet", "Go", "None")
    system_acts = ("ask", "greet")
    subtasks = ("root",)

    def __init__(self) -> None:
        self.asked: list[tuple] = []

    def recognise(self, text, last_system_act=None, subtask=None, *, names=(), choices=()):
        self.asked.append((text, last_system_act, subtask, tuple(choices)))
        return {"here you go": "Pay", "no": "None", "five pounds": "Pay", "what?": "None",
                "hi": "Greet", "take me to red": "Greet"}[text], 0.75


def test_the_counts_of_a_tiny_file_are_right(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY, encoding="utf-8")
    probes = load_probes(path)
    assert [p.half for p in probes] == ["dev", "test", "dev", "test", "dev", "test"]
    assert probes[1].expected == ("Deny", "None") and probes[0].expected == ("Pay",)
    recogniser = Canned()
    check_probes(probes, recogniser, path)
    report = score(recogniser, probes, choices=("blue",))
    assert report.counts == {"dev": {"right": 2, "none": 0, "wrong": 1},
                             "test": {"right": 1, "none": 1, "wrong": 1}}
    assert report.points == {"ask": {"right": 2, "none": 1, "wrong": 1},
                             "greet": {"right": 1, "none": 0, "wrong": 1}}
    assert [(p.text, act) for p, act, _ in report.wrong] == [("five pounds", "Pay"),
                                                            ("take me to red", "Greet")]
    # the point's own choices where it names them, the default elsewhere
    assert recogniser.asked[0] == ("here you go", "ask", "root", ("blue",))
    assert recogniser.asked[4] == ("hi", "greet", "root", ("red",))
    lines = report_lines(report, path)
    assert lines[1].split() == ["dev", "2", "right", "0", "None", "1", "WRONG"]
    assert lines[2].split() == ["test", "1", "right", "1", "None", "1", "WRONG"]
    assert any("five pounds -> Pay 0.75 (expected None)" in line for line in lines)


@pytest.mark.parametrize("text, where", [
    ("{}", "tiny.yaml"),
    ("- at: ask\n  subtask: root\n", "[0]"),
    ("- at: ask\n  subtask: root\n  replies: [[no]]\n", "replies[0]"),
    ("- at: ask\n  subtask: root\n  replies: [[\"no\", 3]]\n", "replies[0]"),
    ("- at: ask\n  subtask: root\n  replies: [[\"no\", []]]\n", "replies[0]"),
    ("- at: ask\n  subtask: root\n  choices: red\n  replies: [[\"no\", None]]\n", "choices"),
    ("- at: ask\n  subtask: root\n  extra: 1\n  replies: [[\"no\", None]]\n", "[0]"),
])
def test_a_bad_probe_file_is_one_error_naming_where(tmp_path, text, where):
    path = tmp_path / "tiny.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SpecError) as caught:
        load_probes(path)
    assert where in caught.value.line() and "\n" not in caught.value.line()


def test_unknown_names_are_errors_not_wrong_labels(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY.replace("Repeat", "Repaet"), encoding="utf-8")
    with pytest.raises(SpecError, match="unknown act 'Repaet'"):
        check_probes(load_probes(path), Canned(), path)
    path.write_text(TINY.replace("at: greet", "at: greeet"), encoding="utf-8")
    with pytest.raises(SpecError, match="unknown system act 'greeet'"):
        check_probes(load_probes(path), Canned(), path)


def test_yes_and_no_are_text_not_booleans(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text("- at: ask\n  subtask: root\n  replies:\n    - [no, None]\n    - [yes, Pay]\n",
                    encoding="utf-8")
    assert [p.text for p in load_probes(path)] == ["no", "yes"]


pytest.importorskip("pgmpy")


@pytest.mark.parametrize("domain", [QUIZ, TAXI])
def test_the_bundled_everyday_files_are_scored_by_play(domain):
    everyday = ROOT / "domains" / domain.stem / "everyday.yaml"
    code, output = piped(["play", str(domain), "--recogniser-report", "--probe",
                          str(everyday)], [])
    assert code == 0, output
    assert "right on" in output  # the held-out table first
    dev = next(line for line in output.splitlines() if line.strip().startswith("dev "))
    test = next(line for line in output.splitlines() if line.strip().startswith("test "))
    total = len(load_probes(everyday))
    counts = [int(w) for line in (dev, test) for w in line.split() if w.isdigit()]
    assert sum(counts) == total


def test_a_bad_probe_file_through_play_is_one_line_and_exit_2(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("- at: hello\n  subtask: root\n  replies: [[\"hi\", Salutation(Gret)]]\n",
                    encoding="utf-8")
    code, output = piped(["play", str(TAXI), "--recogniser-report", "--probe", str(path)], [])
    assert code == 2
    lines = [line for line in output.splitlines() if line.strip()]
    # refused before the held-out report is shown: the error is all there is
    assert len(lines) == 1 and "Salutation(Gret)" in lines[0] and "bad.yaml" in lines[0], output
    missing = tmp_path / "none.yaml"
    code, output = piped(["play", str(TAXI), "--recogniser-report", "--probe", str(missing)], [])
    assert code == 2 and "none.yaml" in output and len(output.strip().splitlines()) == 1
    code, output = piped(["play", str(TAXI), "--probe", str(path)], [])
    assert code == 2 and "--probe" in output
