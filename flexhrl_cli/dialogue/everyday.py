"""The recogniser's yardsticks: held-out accuracy, and everyday replies scored right, not
understood, or WRONG (issue 21).

``split_held_out`` and ``evaluate`` give ``--recogniser-report``'s held-out accuracy and
confusion table (a seeded, stratified fifth of the domain's utterances).

A *probe file* (``domains/{quiz,taxi}/everyday.yaml``) lists, per reply point (the system act
a person answers and its subtask), everyday and off-topic replies with what a careful person
would take each to mean: one act, a list of acts any of which is right, or ``None`` ("not
understood": the robot asks again, which is safe)::

    - at: askPayment            # the system act answered
      subtask: pay
      choices: [red, blue]      # optional: the choices on offer there (default: the slots')
      replies:
        - ["here you go", Provide(Payment)]
        - ["no", [Confirm(no), None]]
        - ["I want to go home", None]

Each reply is scored against what ``ActRecogniser.recognise`` gives in its context: *right*
(an expected act, or "None" where None is expected), *none* (a miss: "None" where an act was
expected; the robot asks again) or *wrong* (any other act: a wrong label, the thing to avoid).
The halves are fixed by position, before anything is measured: within each point the 1st,
3rd, 5th ... reply is ``dev``, the 2nd, 4th ... ``test`` (docs/domain-spec.md, "Everyday
replies").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn

import numpy as np

from ..errors import SpecError
from ..readers import SpecLoader, read_yaml, shown

from .nlu import NO_ACT, ActRecogniser, Utterance
from .ways import MIN_CONFIDENCE

HALVES = ("dev", "test")
OUTCOMES = ("right", "none", "wrong")


@dataclass(frozen=True)
class Probe:
    """One everyday reply: what was typed, where, and the acts a person would take it for."""

    text: str
    last_system_act: str
    subtask: str
    expected: tuple[str, ...]
    half: str
    choices: tuple[str, ...] | None = None  # None: the default choices


def load_probes(path: str | Path) -> list[Probe]:
    """Read a probe file; the first problem raises ``SpecError`` naming file, line and key."""
    path = Path(path)
    data, source = read_yaml(path, what="probe file", loader=SpecLoader)

    def fail(message: str, at: tuple, found: object = None, expected: str = "") -> NoReturn:
        raise SpecError(message, where=source.where(at), found=found, expected=expected or None)

    if not isinstance(data, list) or not data:
        fail("a probe file is a non-empty list of reply points", (), found=type(data).__name__,
             expected="a list of {at, subtask, replies}")
    out: list[Probe] = []
    for i, point in enumerate(data):
        if not isinstance(point, dict) or not {"at", "subtask", "replies"} <= set(point) or \
                set(point) - {"at", "subtask", "replies", "choices"}:
            fail("a reply point has the keys at, subtask, replies (and choices)", (i,),
                 found=sorted(point) if isinstance(point, dict) else point,
                 expected="{at, subtask, replies[, choices]}")
        for key in ("at", "subtask"):
            if not isinstance(point[key], str) or not point[key]:
                fail(f"'{key}' must be a name", (i, key), found=point[key])
        choices = point.get("choices")
        if choices is not None and (not isinstance(choices, list) or
                                    not all(isinstance(c, str) for c in choices)):
            fail("'choices' must be a list of strings", (i, "choices"), found=choices)
        replies = point["replies"]
        if not isinstance(replies, list) or not replies:
            fail("'replies' must be a non-empty list", (i, "replies"), found=replies)
        for j, reply in enumerate(replies):
            at = (i, "replies", j)
            if not isinstance(reply, list) or len(reply) != 2 or not isinstance(reply[0], str):
                fail("a reply is [text, act]", at, found=reply, expected="[\"text\", ACT]")
            expected = reply[1] if isinstance(reply[1], list) else [reply[1]]
            if not expected or not all(isinstance(a, str) and a for a in expected):
                fail("the expected act must be an act name, None, or a list of them", at,
                     found=reply[1])
            out.append(Probe(reply[0], point["at"], point["subtask"], tuple(expected),
                             HALVES[j % 2], None if choices is None else tuple(choices)))
    return out


def check_probes(probes: Sequence[Probe], recogniser: ActRecogniser, path: str | Path) -> None:
    """Every act, system act and subtask named must be the recogniser's (a typo would score)."""
    for p in probes:
        for name, known, what in ((p.last_system_act, recogniser.system_acts, "system act"),
                                  (p.subtask, recogniser.subtasks, "subtask"),
                                  *((a, recogniser.acts, "act") for a in p.expected)):
            if name not in known:
                raise SpecError(f"unknown {what} {name!r} (at {p.last_system_act!r}, "
                                f"reply {p.text!r})", where=str(path),
                                expected=f"one of the domain's {what}s")


@dataclass
class ProbeReport:
    """Counts of right / none / wrong per half and per reply point, and the wrong labels."""

    counts: dict[str, dict[str, int]] = field(default_factory=dict)       # half -> outcome
    points: dict[str, dict[str, int]] = field(default_factory=dict)       # point -> outcome
    wrong: list[tuple[Probe, str, float]] = field(default_factory=list)

    def add(self, probe: Probe, act: str, p: float) -> str:
        if act in probe.expected:
            outcome = "right"
        elif act == NO_ACT:
            outcome = "none"
        else:
            outcome = "wrong"
            self.wrong.append((probe, act, p))
        for table, key in ((self.counts, probe.half), (self.points, probe.last_system_act)):
            row = table.setdefault(key, dict.fromkeys(OUTCOMES, 0))
            row[outcome] += 1
        return outcome


def score(recogniser: ActRecogniser, probes: Sequence[Probe],
          choices: Sequence[str] = (), anywhere: Sequence[str] = ()) -> ProbeReport:
    """Recognise every probe in its context (``choices`` where the point names none).

    Where the context gives no act, or one below ``MIN_CONFIDENCE``, an ``anywhere`` act the
    words alone say at ``MIN_CONFIDENCE`` or more is scored as play logs it: that act.

    An act that only lets the system go on (``acknowledge``) is scored as play logs it: what
    the words alone say (``words_say``), if they say an act, as at a go-on point.
    """
    report = ProbeReport()
    for half in HALVES:
        report.counts[half] = dict.fromkeys(OUTCOMES, 0)
    for probe in probes:
        said = choices if probe.choices is None else probe.choices
        act, p = recogniser.recognise(probe.text, probe.last_system_act, probe.subtask,
                                      choices=said)
        if act in getattr(recogniser, "acknowledge", ()):  # play reads the words alone there
            act, p = recogniser.words_say(probe.text, choices=said) or (act, p)
        if (act == NO_ACT or p < MIN_CONFIDENCE) and anywhere:  # said at any point (play)
            alone, p_alone = recogniser.recognise(probe.text, choices=said)
            if alone in anywhere and p_alone >= MIN_CONFIDENCE:
                act, p = alone, p_alone
        report.add(probe, act, p)
    return report


def report_lines(report: ProbeReport, path: str | Path) -> list[str]:
    """The report as plain lines: the halves, each point, then every wrong label."""
    def counts(row: dict[str, int]) -> str:
        return f"{row['right']:3d} right {row['none']:3d} None {row['wrong']:3d} WRONG"

    lines = [f"everyday replies ({shown(path)}): right / None (not understood) / WRONG label"]
    lines += [f"  {half:5s} {counts(report.counts[half])}" for half in HALVES]
    lines.append("  by reply point (both halves):")
    lines += [f"    {counts(row)}  {shown(point)}" for point, row in report.points.items()]
    if report.wrong:
        lines.append("  wrong labels:")
    for probe, act, p in report.wrong:
        lines.append(f"    [{probe.half}] at {shown(probe.last_system_act)}: "
                     f"{shown(probe.text, 60)!s} -> {shown(act)} {p:.2f} "
                     f"(expected {' or '.join(shown(a) for a in probe.expected)})")
    return lines


# --------------------------------------------------------------------------------------------
# held-out evaluation


@dataclass(frozen=True)
class RecogniserReport:
    """Accuracy and the per-act confusion table of a recogniser on a held-out split."""

    train: int
    test: int
    accuracy: float
    acts: tuple[str, ...]                       # the acts that occur in the test split
    confusion: dict[str, dict[str, int]]        # true act -> recognised act -> count

    def per_act(self) -> dict[str, float]:
        """Recall of each true act (share of its test utterances recognised as it)."""
        return {a: row.get(a, 0) / sum(row.values()) for a, row in self.confusion.items()}


def split_held_out(examples: Sequence[Utterance], rng: np.random.Generator,
                   fraction: float = 0.2) -> tuple[list[Utterance], list[Utterance]]:
    """A stratified split: about ``fraction`` of each act's utterances (acts with at least two
    utterances keep one or more in training) go to the test part; the order is ``rng``'s."""
    by_act: dict[str, list[int]] = {}
    for i, ex in enumerate(examples):
        by_act.setdefault(ex.act, []).append(i)
    test: set[int] = set()
    for act in sorted(by_act):
        rows = by_act[act]
        if len(rows) < 2:
            continue
        k = max(1, int(round(fraction * len(rows))))
        test.update(int(i) for i in rng.permutation(rows)[:k])
    return ([ex for i, ex in enumerate(examples) if i not in test],
            [ex for i, ex in enumerate(examples) if i in test])


def evaluate(recogniser: ActRecogniser, test: Sequence[Utterance], train_size: int = 0,
             names: Sequence[str] = (), choices: Sequence[str] = ()) -> RecogniserReport:
    """Recognise every test utterance in its context and tabulate what was recognised."""
    confusion: dict[str, dict[str, int]] = {}
    right = 0
    for ex in test:
        act, _ = recogniser.recognise(ex.text, ex.last_system_act, ex.subtask, names=names,
                                      choices=choices)
        row = confusion.setdefault(ex.act, {})
        row[act] = row.get(act, 0) + 1
        right += act == ex.act
    return RecogniserReport(train_size, len(test), right / len(test) if test else 0.0,
                            tuple(sorted(confusion)), confusion)


__all__ = ["HALVES", "OUTCOMES", "Probe", "ProbeReport", "RecogniserReport", "check_probes",
           "evaluate", "load_probes", "report_lines", "score", "split_held_out"]
