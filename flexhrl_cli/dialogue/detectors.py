"""Footnote 11's detectors over typed text: the fourteen binary features, and the person's name.

Cuayáhuitl et al. (2014) compute the binary features from speech-recognition N-best lists; here
keyword and regular-expression detectors read typed text (``detect_features``), and
``extract_name`` finds the name a person gives. The recogniser that classifies these features
into a dialogue act is ``nlu.py``.

What fires each feature (case, accents and punctuation are ignored: ``normalise``):

- ``hasName``: a word of ``names`` (known names); a word after "my name is", "call me",
  "name's", "they call me"; after "I am"/"I'm" at the end of a short utterance; and, when
  ``expecting_name`` (the robot asked for a name), after "it's"/"it is"/"this is" or a lone
  uncommon word ("Maria", "hi, sofia").
- ``hasYes``: yes, yeah, yep, yup, sure, ok(ay), alright, of course, definitely, why not,
  sounds good, let's go, I do/did, fine ...
- ``hasNo``: no, nope, nah, not, never, don't want, no way, rather not, didn't, meh, wrong
  (not in "don't know", "no idea", "not sure" ..., which are ``hasIDontKnow``, nor in "no
  problem", "no worries", "didn't catch/hear/get").
- ``hasCorrect``: correct, right, exactly, spot on, well done, you got it, that's it ...,
  unless negated ("not right" is ``hasIncorrect``).
- ``hasIncorrect``: wrong, incorrect, not (quite) right/correct, that's not it ...
- ``hasRepeat``: repeat, again, pardon, come again, didn't catch/hear, what was the ...,
  a lone "what?"/"sorry?"/"huh?", and the person repeating themselves: I said, already,
  told you, as I said.
- ``hasStop``: stop, quit, enough, end, finish, (I'm) done, no more, have to go (not "need
  to go to the yellow stand"), exit,
  tired, don't want to play/continue.
- ``hasContinue``: continue, keep going/playing, go on, carry on, one more, another, more,
  play again, don't stop.
- ``hasAskMe`` (the robot should ask): ask me, you ask, quiz me, test me, I'll answer, your
  turn, you go first, a lone "you".
- ``hasAskYou`` (the person wants to ask): let me ask, I('ll) ask, ask you, my turn, I
  have a question, can I ask, me first, a lone "me".
- ``hasAnswer``: numbers and ordinals (2, two, number two, the second one, last),
  option/choice X, a lone letter a-d, "it's X", "I think/guess/choose", "I'd say", "go
  with", "maybe", or one of ``choices`` (the current question's choices) in the text.
- ``hasAnswers``: a list of choices: "choices"/"options", two or more enumerators
  ("1 ... 2 ...", "a) ... b) ..."), or "X, Y or Z".
- ``hasIDontKnow``: don't know, dunno, idk, no idea/clue, not sure, pass, skip, don't
  mind, doesn't matter, you choose, can't remember, give up, so-so.
- ``hasQuestion``: a wh-word (what, which, who, where, when, how ...) in an utterance of three
  words or more, "the question is", "here is one", "my question", or a yes/no question
  ("is/does/did ... ?") of four words or more.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Iterable, Sequence
from pathlib import Path

from ..readers import read_text

BINARY_FEATURES = ("hasName", "hasYes", "hasNo", "hasCorrect", "hasIncorrect", "hasRepeat",
                   "hasStop", "hasContinue", "hasAskMe", "hasAskYou", "hasAnswer", "hasAnswers",
                   "hasIDontKnow", "hasQuestion")
#: Longer input is cut to this many characters before anything else.
MAX_CHARS = 1000


_APOSTROPHES = str.maketrans({"\u2019": "'", "\u2018": "'", "`": "'", "\u00b4": "'"})


def _fold(text: str) -> str:
    """Accents off (é -> e), curly apostrophes straightened."""
    text = unicodedata.normalize("NFKD", text.translate(_APOSTROPHES))
    return "".join(c for c in text if not unicodedata.combining(c))


def normalise(text: str) -> str:
    """Lower case, ASCII-folded, punctuation (but apostrophes) as blanks, blanks collapsed.

    Common contractions typed without the apostrophe (``dont``, ``im``, ``its``, ``thats``, ...)
    get it back, and ``all right`` becomes ``alright``.
    """
    text = _fold(str(text)[:MAX_CHARS]).lower()
    text = re.sub(r"[^a-z0-9']+", " ", text)
    text = re.sub(r"(?<![a-z])'|'(?![a-z])", " ", text)
    text = " ".join(text.split())
    text = _CONTRACTIONS.sub(lambda m: _CONTRACTION_MAP[m.group(0)], text)
    return text.replace("all right", "alright")


_CONTRACTION_MAP = {"dont": "don't", "didnt": "didn't", "doesnt": "doesn't", "cant": "can't",
                    "im": "i'm", "ive": "i've", "ill": "i'll", "id": "i'd", "its": "it's",
                    "thats": "that's", "whats": "what's", "isnt": "isn't", "wasnt": "wasn't",
                    "lets": "let's", "youre": "you're", "wanna": "want to", "u": "you",
                    "pls": "please", "plz": "please"}
_CONTRACTIONS = re.compile(r"\b(" + "|".join(_CONTRACTION_MAP) + r")\b")

# --------------------------------------------------------------------------------------------
# detectors (each a regular expression over the normalised text)


def _word_list(name: str) -> frozenset[str]:
    """A word list beside this module: one word a line, ``#`` comments (bounded reader)."""
    text = read_text(Path(__file__).with_name(name), what="word list", max_bytes=2**20)
    return frozenset(w for line in text.splitlines()
                     if (w := line.strip()) and not w.startswith("#"))


def _rx(*alternatives: str) -> re.Pattern[str]:
    return re.compile(r"\b(?:" + "|".join(alternatives) + r")\b")


_IDK = _rx(r"(?:i )?(?:don't|do not|dont) know", "dunno", "idk", r"no (?:idea|clue)",
           r"not a clue", r"(?:haven't|have not) (?:got )?a clue", "beats me", r"not sure",
           "unsure", "pass", "skip", r"(?:don't|do not) mind", r"(?:doesn't|does not) matter",
           r"you (?:choose|decide|pick)", r"whatever you (?:want|prefer|like|say)",
           r"(?:can't|cannot) remember", r"give up", r"so so", "no preference", "either way",
           r"i have no (?:idea|clue)")
_YES = _rx("yes+", "yeah", "yea", "ya", "yep", "yup", "sure", "ok+", "okay", "k", "alright",
           "of course", "definitely", "absolutely", "certainly", "affirmative", "uh huh",
           "why not", "sounds good", "let's go", r"let's (?:do it|play)", "i do", "i did",
           "i'd love to", "fine", "go ahead", "as you wish", "mhm", "i see", "got it",
           "gotcha", "understood", "makes sense", "cool", "noted", "great")
_NO = _rx("no+", "nope", "nah", "naw", "not", "never", "negative", r"(?:don't|do not) want",
          "no way", "rather not", "didn't", "did not", "meh", "not really", "wrong")
_CORRECT = _rx("correct", "right", "exactly", "spot on", "well done", "good job", "you got it",
               "that's it", "that's the one", "bingo", "you're right")
_INCORRECT = _rx("wrong", "incorrect", r"not (?:quite )?(?:right|correct|it)",
                 r"(?:isn't|is not|that's not) (?:right|correct|it)", "not the right")
_REPEAT = _rx("repeat", "again", "pardon", "come again", r"what did you say",
              r"(?:didn't|did not|couldn't) (?:catch|hear|get|understand)", "one more time",
              r"what (?:was|were) (?:that|the)", "i said", "already", r"told you", "as i said",
              r"like i said", r"you heard me", "huh", r"^(?:what|sorry|eh|hm what)$")
#: Says "no" but is no refusal: "no problem, here you go", "sorry, I didn't catch that" (that is
#: ``hasRepeat``).
_NOT_NO = _rx(r"(?:no|not a) (?:problem|worries)", r"(?:didn't|did not) (?:catch|hear|get)")
_STOP = _rx("stop", "quit", "enough", r"end(?: the game)?", "finish", r"(?<!well )done",
            "no more", r"(?:have|got|need) to go(?! (?:to|back|via|by|there)\b)", "gotta go",
            "exit", "tired", "that's all",
            r"(?:don't|do not) want to (?:play|continue|go on)")
_CONTINUE = _rx("continue", r"keep (?:going|playing|on)", "go on", "carry on", "one more",
                "another", r"(?<!no )more", r"play again", "next round", r"(?:don't|not) stop",
                r"^again$", "still playing")
_ASK_ME = _rx("ask me", r"you (?:\w+ )?ask(?:ing)?", "quiz me", "test me",
              r"i(?:'ll| will)? answer",
              r"i (?:want|would like) to answer", r"i'd like to answer",
              r"your turn", r"you (?:go|start)(?: first)?", r"^you(?: first)?$",
              r"out of questions")
_ASK_YOU = _rx("let me ask", r"i(?:'ll| will| want to| would like to|'d like to|'d)? ask",
               "ask you", "my turn", "quiz you", r"i have (?:a|some|one|another) questions?",
               "can i ask", "me first", "quizmaster", r"one asking", r"^me\b", r"i go first",
               r"i'll go first")
# "one" is a number only where a choice is named ("number one", "maybe one", a lone "one"):
# "ask me one", "one more", "the one asking" are not answers.
_NUMBER = (r"two|three|four|five|six|too|[1-9]|first|second|third|fourth|fifth|last|"
           r"1st|2nd|3rd|4th|^one\b(?! more)|(?:is|was|say|maybe|with|for|guess) one\b")
_NOT_AN_ANSWER = (r"my|your|not|ok|okay|fine|fun|great|boring|nice|time|alright|over|enough|"
                  r"done|me|you|a|that|this|true|wrong|correct|right|incorrect")
_ANSWER = _rx(r"number (?:\w+)", r"option (?:\w+)", r"answer (?:is |was )?(?:\w+)",
              r"choice (?:\w+)", _NUMBER, rf"it(?:'s| is| was) (?!(?:{_NOT_AN_ANSWER})\b)\w+",
              r"i (?:think|guess|choose|pick)",
              r"i'd (?:say|go|pick|choose)", r"go (?:with|for)", r"let's say", "maybe",
              r"^[a-d]$")
_ENUMERATOR = re.compile(r"(?:^|\s)(?:[1-9]|[a-d])(?:\s|$)|\b(?:one|two|three|four)\b(?! more)")
_ANSWERS = _rx("choices", "options", "alternatives", r"choices? (?:are|is)")
# "X, Y or Z" (on text that keeps its commas), "either X or Y"
_LIST = re.compile(r"\w[\w ]*,[\w ]+\bor\b ?\w|\beither\b .+\bor\b")
_WH = re.compile(r"\b(?:what|which|who|whom|whose|where|when|why|how)\b")
_QUESTION_CUE = _rx(r"(?:the|next|my|a|first) question is", r"here (?:is|'s) one", "my question",
                    r"next one", "question for you")
_YESNO_START = re.compile(r"^(?:is|are|does|do|did|was|were|has|have)\b")

# A word in this set is not taken for a name (nor, lone, for an answer).
COMMON_WORDS = _word_list("common_words.txt")
_KEYBOARD = ("qwertyuiop", "asdfghjkl", "zxcvbnm", "1234567890")


def looks_like_gibberish(word: str) -> bool:
    """A word no one would type meaning something: no vowel, a keyboard run, a letter x3..."""
    if word.isdigit():
        return False
    return (not re.search(r"[aeiouy]", word) or re.search(r"(.)\1\1", word) is not None
            or re.search(r"[bcdfghjklmnpqrstvwxz]{5}", word) is not None
            or (len(word) >= 4 and any(word in row for row in _KEYBOARD))
            or re.fullmatch(r"(..?)\1{2,}.?", word) is not None)
_NAME_CUE = re.compile(r"\b(?:i am|i'm|my name is|my names|my name's|name's|name is|the name is|"
                       r"call me|they call me|it's|it is|this is|mi name is|i said)"
                       r"\s+([a-z][a-z\-]*)")
_STRONG_NAME_CUE = re.compile(r"\b(?:my name is|my names|my name's|name's|name is|call me|"
                              r"they call me|mi name is)\s+([a-z][a-z\-]*)")
_GREETING = frozenset({"hi", "hello", "hey", "heya", "hiya", "hallo", "yo", "oh", "well", "no",
                       "nope", "nah", "not", "quite", "wrong", "sorry"})


def _name_candidate(norm: str, expecting_name: bool, names: Iterable[str]) -> str | None:
    """The word of ``norm`` that names the speaker, or ``None``."""
    known = {normalise(n) for n in names if str(n).strip()}
    words = norm.split()
    for w in words:
        if w in known:
            return w
    cue = (_NAME_CUE if expecting_name else _STRONG_NAME_CUE).search(norm)
    if cue is not None and cue.group(1) not in COMMON_WORDS:
        return cue.group(1)
    if not expecting_name:
        # "I am X" / "I'm X" outside a name request: only an uncommon word after it
        cue = re.search(r"\b(?:i am|i'm)\s+([a-z][a-z\-]*)$", norm)
        if cue is not None and cue.group(1) not in COMMON_WORDS and len(words) <= 4:
            return cue.group(1)
        return None
    rest = [w for w in words if w not in _GREETING]
    if (rest and len(rest) <= 4 and rest[0] not in COMMON_WORDS and rest[0].isalpha()
            and not looks_like_gibberish(rest[0])):
        return rest[0]
    return None


def extract_name(text: str, names: Sequence[str] = (), *, expecting_name: bool = True
                 ) -> str | None:
    """The person's name in ``text`` ("I'm maria" -> "Maria"), or ``None``.

    Looks for ``names`` first (known names, as whole words), then for a word after "my name
    is", "call me", "I am", "it's" ..., then (when ``expecting_name``, i.e. the robot just
    asked for a name) for a lone word that is not a common English word.  The name is returned
    as typed if it was capitalised, else capitalised; accents are kept.
    """
    try:
        norm = normalise(text)
        word = _name_candidate(norm, expecting_name, names)
        if word is None:
            return None
        for token in re.findall(r"[^\W\d_][\w\-']*", str(text)[:MAX_CHARS]):
            if normalise(token) == word:
                return token if token[:1].isupper() else token[:1].upper() + token[1:]
        return word[:1].upper() + word[1:]
    except Exception:  # noqa: BLE001 - never raise on odd input
        return None


def detect_features(text: str, names: Sequence[str] = (), *, expecting_name: bool = False,
                    choices: Sequence[str] = ()) -> dict[str, int]:
    """The fourteen binary features of footnote 11 (``BINARY_FEATURES``) for typed ``text``.

    Case, accents and punctuation are ignored (``normalise``); the module docstring lists
    what fires each feature.

    Never raises: anything that is not text counts as empty text (every feature 0).
    """
    out = dict.fromkeys(BINARY_FEATURES, 0)
    try:
        raw = str(text)[:MAX_CHARS]
        s = normalise(raw)
    except Exception:  # noqa: BLE001
        return out
    if not s:
        return out
    words = s.split()
    idk = bool(_IDK.search(s))
    rest = _IDK.sub(" ", s) if idk else s
    out["hasIDontKnow"] = int(idk)
    out["hasName"] = int(_name_candidate(s, expecting_name, names) is not None)
    incorrect = bool(_INCORRECT.search(s))
    out["hasIncorrect"] = int(incorrect)
    correct = _CORRECT.sub(" ", _INCORRECT.sub(" ", s)) != _INCORRECT.sub(" ", s)
    out["hasCorrect"] = int(correct)
    stop_less = re.sub(r"\b(?:don't|do not|not) stop\b", " ", rest)
    out["hasStop"] = int(bool(_STOP.search(stop_less)))
    out["hasContinue"] = int(bool(_CONTINUE.search(rest)))
    no_text = re.sub(r"\bno more\b", " ", rest)
    no_text = _NOT_NO.sub(" ", no_text)
    out["hasNo"] = int(bool(_NO.search(no_text)))
    out["hasYes"] = int(bool(_YES.search(rest)))
    out["hasRepeat"] = int(bool(_REPEAT.search(s)))
    out["hasAskMe"] = int(bool(_ASK_ME.search(s)))
    out["hasAskYou"] = int(bool(_ASK_YOU.search(s)))
    answer = bool(_ANSWER.search(rest))
    if not answer and choices:
        for choice in choices:
            c = normalise(choice)
            if c and re.search(r"\b" + re.escape(c) + r"\b", s):
                answer = True
                break
    out["hasAnswer"] = int(answer)
    enumerators = len(_ENUMERATOR.findall(s))
    commas = " ".join(re.sub(r"[^a-z0-9',]+", " ", _fold(raw).lower()).split())
    out["hasAnswers"] = int(bool(_ANSWERS.search(s)) or enumerators >= 2
                            or (bool(_LIST.search(commas)) and len(words) >= 4))
    question = ((bool(_WH.search(s)) and len(words) >= 3 and not _REPEAT.search(s))
                or bool(_QUESTION_CUE.search(s))
                or (bool(_YESNO_START.search(s)) and len(words) >= 4))
    out["hasQuestion"] = int(question)
    return out


def words_of(text: str) -> list[str]:
    return normalise(text).split()
