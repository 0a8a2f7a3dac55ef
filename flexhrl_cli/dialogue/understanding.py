"""Reading what a person typed in play, beyond its dialogue act: the choices they read out, a
self-correction ("actually X", "no wait, X", "I meant X"), and which choice an answer names.

These are plain text functions (no domain, no state); :mod:`.conversation` uses them.
"""

from __future__ import annotations

import re

from .questions import Question, match_choice

#: A self-correction: what follows the last of these is what the person means.
_CORRECTION = re.compile(
    r"(?<![\w'])(?:actually|no,?\s+wait|oh,?\s+wait|wait|i\s+meant|sorry,?\s+i\s+mean|"
    r"i\s+mean|i(?:'ve|\s+have)?\s+changed\s+my\s+mind|scratch\s+that|make\s+that|"
    r"correction)\b[\s,.;:!\-–—]*", re.I)
_FILLERS = re.compile(r"^(?:(?:hmm+|um+|uh+|er+|well|so|ok(?:ay)?|i think|i guess|maybe|"
                      r"perhaps|it'?s|it is|is it|it was|"
                      r"(?:the )?(?:right |correct )?answer (?:is|was))"
                      r"[\s,.!?:]+)+", re.I)
_NUMBER_WORDS = {w: str(i) for i, w in enumerate(
    "zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen "
    "fifteen sixteen seventeen eighteen nineteen twenty".split())}


def corrected(text: str) -> str:
    """What the person means when they correct themselves: the text after the last correction
    cue ("oh wait, I changed my mind: Jupiter" -> "Jupiter"); ``text`` itself otherwise."""
    last = None
    for last in _CORRECTION.finditer(text):
        pass
    if last is None:
        return text
    rest = text[last.end():].strip(" \t,.;:!-–—")
    return rest or text


def match(question: Question, text: str) -> int | None:
    """``match_choice``, also after a self-correction, after fillers ("hmm, number two"), in
    any one phrase, and for a number said in words when the choices are numbers ("eight")."""
    text = corrected(text)
    for candidate in (text, _FILLERS.sub("", text.strip()),
                      *re.split(r"[,;.!?]|\bplease\b", text)):
        candidate = _FILLERS.sub("", candidate.strip()).strip()
        if not candidate:
            continue
        chosen = match_choice(question, candidate)
        if chosen is None and candidate.lower() in _NUMBER_WORDS:
            digits = _NUMBER_WORDS[candidate.lower()]
            hits = [i for i, c in enumerate(question.choices) if c.strip() == digits]
            chosen = hits[0] if len(hits) == 1 else None
        if chosen is not None:
            return chosen
    return None


def their_choice(choices: list[str], text: str) -> int | None:
    """Which of the choices a person read out their answer names ("8", "the second one")."""
    if not choices:
        return None
    return match(Question("", "", "", tuple(choices), 0), text)


def their_question(text: str) -> str:
    """The question of "What is ...? 1 Paris, 2 Rome or 3 Madrid": up to its question mark."""
    head, mark, _ = text.partition("?")
    return head + mark if mark else text


_NUMBERED = re.compile(r"(?:^|[\s,;:(])([1-9])[.)]?\s+(?=[^\d\s,;])")


def choices_of(text: str) -> list[str]:
    """Choices read out by a person: "1 condensation, 2 ice, 3 steam", "ice, steam or fog",
    "6, 8 or 10" (numbers are choices too), after the question when the text holds one.

    Leading numbers are taken for numbering only when they count 1, 2, 3 ... in order, each
    followed by words ("1 Paris, 2 Rome or 3 Madrid")."""
    if "?" in text.rstrip("? "):
        text = text.rsplit("?", 1)[1]
    marks = list(_NUMBERED.finditer(text))
    numbers = [int(m.group(1)) for m in marks]
    if len(marks) >= 2 and numbers == list(range(1, len(marks) + 1)):
        parts = [text[m.end():(marks[k + 1].start() if k + 1 < len(marks) else len(text))]
                 for k, m in enumerate(marks)]
        parts = [re.sub(r"(?:,|;|\bor\b|\band\b)\s*$", "", p.strip()).strip() for p in parts]
    else:
        parts = re.split(r"\s*(?:,|;|\bor\b)\s*", text)
    parts = [p.strip(" .?!:") for p in parts if p and p.strip(" .?!:")]
    if parts:  # "the choices are red, ..." -> "red"
        parts[0] = re.sub(r"^.*\b(?:choices?|options?)\b(?:\s+(?:are|is))?[\s:]*", "", parts[0],
                          flags=re.I)
    parts = [p for p in parts if p]
    return [p for p in parts if len(p) <= 80][:6] if len(parts) >= 2 else []
