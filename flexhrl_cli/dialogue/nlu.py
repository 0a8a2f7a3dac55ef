"""The quiz robot's dialogue-act recogniser: keyword detectors and a Bayes-net classifier.

Cuayáhuitl et al. (2014), section 6.1 and footnote 11: the person's utterance is classified as
``a_usr = argmax P(a_usr | evidence)`` by a Bayesian network over the context features
``lastSystemDialogueAct`` and ``subtask`` and fourteen binary features (``hasName``, ``hasYes``,
... ``hasQuestion``; ``FEATURES``).  Here the binary features come from keyword and regular
expression detectors over typed text (``detect_features``) instead of speech-recognition N-best
lists, and the network is trained on ``domains/quiz/utterances.yaml``.

The network is naive-Bayes shaped: the act (``userDialogueAct``) is the only root and the parent
of every feature, so P(act | evidence) ∝ P(act) · Π_f P(f = v_f | act); a feature without
evidence (an unknown system act, say) is summed out, which in this structure just drops its
factor.  Its parameters are BDeu-smoothed (pgmpy's
``DiscreteBayesianEstimator(prior_type="BDeu")``); it is kept as a
``flexhrl_cli.models.bayesnet.FittedNetwork`` (the features are its leaves) and *compiled*: the log prior and one
log-table per feature go into numpy arrays, so ``ActRecogniser.recognise`` costs a few tens of
microseconds and never touches pgmpy.  ``ActRecogniser.query_pgmpy`` asks pgmpy's
VariableElimination the same question, for checking.

Input that has no letters or digits, or in which no detector fires and every word is unknown
(in neither the training texts nor a list of common words) and looks like gibberish (no vowel,
a keyboard run such as "asdf", a letter three times ...), is ``"None"`` (``NO_ACT``) with
probability 1 without consulting the network; anything else gets the network's best guess
(which is often "None" too: the training utterances include unintelligible ones).
Text is cut to ``MAX_CHARS`` characters first, so very long input costs no more than short.

pgmpy is imported lazily (inside ``fit``, ``save``, ``load`` and ``query_pgmpy``).
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SpecError
from ..readers import SafeLoader, read_json, read_yaml

__all__ = ["ACT", "BINARY_FEATURES", "CONTEXT_FEATURES", "FEATURES", "NO_ACT",
           "ActRecogniser", "Utterance", "detect_features", "extract_name", "load_utterances"]

NO_ACT = "None"
ACT = "userDialogueAct"
CONTEXT_FEATURES = ("lastSystemDialogueAct", "subtask")
BINARY_FEATURES = ("hasName", "hasYes", "hasNo", "hasCorrect", "hasIncorrect", "hasRepeat",
                   "hasStop", "hasContinue", "hasAskMe", "hasAskYou", "hasAnswer", "hasAnswers",
                   "hasIDontKnow", "hasQuestion")
FEATURES = CONTEXT_FEATURES + BINARY_FEATURES
#: Longer input is cut to this many characters before anything else.
MAX_CHARS = 1000
#: BDeu equivalent sample size of the context features' tables (see ``ActRecogniser.fit``).
CONTEXT_SAMPLE_SIZE = 5.0
SIDECAR_FORMAT = "flexhrl-nlu"
SIDECAR_VERSION = 1

# --------------------------------------------------------------------------------------------
# normalisation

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
_STOP = _rx("stop", "quit", "enough", r"end(?: the game)?", "finish", r"(?<!well )done",
            "no more", r"(?:have|got|need) to go", "gotta go", "exit", "tired", "that's all",
            r"(?:don't|do not) want to (?:play|continue|go on)")
_CONTINUE = _rx("continue", r"keep (?:going|playing|on)", "go on", "carry on", "one more",
                "another", r"(?<!no )more", r"play again", "next round", r"(?:don't|not) stop",
                r"^again$", "still playing")
_ASK_ME = _rx("ask me", r"you (?:\w+ )?ask(?:ing)?", "quiz me", "test me", r"i(?:'ll| will)? answer",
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
_COMMON = frozenset(["a", "about", "actually", "again", "ah", "ahh", "alright", "already", "also", "am", "an", "and", "another", "answer", "answers", "any", "anyway", "are", "as", "ask", "asking", "at", "aw", "awesome", "be", "because", "been", "before", "being", "best", "bit", "boring", "bored", "bye", "busy", "but", "by", "can", "can't", "cool", "come", "could", "cya", "dear", "did", "didn't", "do", "does", "doesn't", "don't", "done", "down", "eh", "else", "enough", "er", "err", "every", "everyone", "excellent", "fine", "first", "for", "from", "fun", "game", "get", "go", "going", "good", "goodbye", "got", "great", "guess", "ha", "had", "haha", "happy", "has", "have", "having", "he", "hello", "help", "her", "here", "hey", "hi", "hiya", "him", "his", "hm", "hmm", "hmmm", "how", "huh", "i", "i'd", "i'll", "i'm", "i've", "if", "in", "is", "isn't", "it", "it's", "just", "k", "keep", "kind", "know", "later", "let", "let's", "like", "lol", "love", "me", "meet", "meh", "mhm", "mine", "more", "morning", "my", "nah", "name", "nao", "nice", "no", "nope", "not", "now", "of", "off", "oh", "ok", "okay", "on", "one", "only", "oops", "or", "other", "our", "out", "play", "playing", "please", "pretty", "quiz", "quite", "really", "ready", "right", "robot", "said", "same", "say", "see", "she", "should", "so", "sorry", "start", "stop", "sure", "than", "thank", "thanks", "that", "that's", "the", "their", "them", "then", "there", "they", "thing", "think", "this", "though", "tired", "to", "today", "too", "try", "uh", "uhh", "um", "umm", "up", "us", "very", "wait", "want", "was", "we", "well", "were", "what", "what's", "when", "where", "which", "who", "why", "will", "with", "wow", "yeah", "yep", "yes", "yet", "yo", "you", "you're", "your", "yup", "sure", "fine", "correct", "wrong", "here", "good", "evening", "afternoon", "night", "hallo", "heya", "hey", "ciao", "cheers", "hmm", "hum", "uh", "yo", "not", "quite", "wanna", "gonna", "okey", "alrighty", "thx", "ty", "bored", "happy", "sad", "done", "ready", "tired", "fine", "busy", "sorry", "back", "whatever", "prefer", "understood", "sense", "same", "cool", "great", "noted", "gotcha", "mean", "maybe", "something", "idea", "clue", "pass", "skip", "nothing", "nobody", "anything", "yours", "mine", "ours", "think", "guess", "exactly", "absolutely", "definitely", "certainly", "sounds", "lets", "wanna", "okey-dokey", "again", "also", "either", "neither", "both", "all", "none"])
_KEYBOARD = ("qwertyuiop", "asdfghjkl", "zxcvbnm", "1234567890")


def _gibberish(word: str) -> bool:
    """A word no one would type meaning something: no vowel, a keyboard run, a letter x3..."""
    if word.isdigit():
        return False
    return (not re.search(r"[aeiouy]", word) or re.search(r"(.)\1\1", word) is not None
            or re.search(r"[bcdfghjklmnpqrstvwxz]{5}", word) is not None
            or (len(word) >= 4 and any(word in row for row in _KEYBOARD))
            or re.fullmatch(r"(..?)\1{2,}.?", word) is not None)
_NAME_CUE = re.compile(r"\b(?:i am|i'm|my name is|my names|my name's|name's|name is|the name is|"
                       r"call me|they call me|it's|it is|this is|mi name is|i said)\s+([a-z][a-z\-]*)")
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
    if cue is not None and cue.group(1) not in _COMMON:
        return cue.group(1)
    if not expecting_name:
        # "I am X" / "I'm X" outside a name request: only an uncommon word after it
        cue = re.search(r"\b(?:i am|i'm)\s+([a-z][a-z\-]*)$", norm)
        if cue is not None and cue.group(1) not in _COMMON and len(words) <= 4:
            return cue.group(1)
        return None
    rest = [w for w in words if w not in _GREETING]
    if (rest and len(rest) <= 4 and rest[0] not in _COMMON and rest[0].isalpha()
            and not _gibberish(rest[0])):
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

    Case, accents and punctuation are ignored (``normalise``).  What fires each feature:

    - ``hasName``: a word of ``names`` (known names); a word after "my name is", "call me",
      "name's", "they call me"; after "I am"/"I'm" at the end of a short utterance; and, when
      ``expecting_name`` (the robot asked for a name), after "it's"/"it is"/"this is" or a lone
      uncommon word ("Maria", "hi, sofia").
    - ``hasYes``: yes, yeah, yep, yup, sure, ok(ay), alright, of course, definitely, why not,
      sounds good, let's go, I do/did, fine ...
    - ``hasNo``: no, nope, nah, not, never, don't want, no way, rather not, didn't, meh, wrong
      (not in "don't know", "no idea", "not sure" ..., which are ``hasIDontKnow``).
    - ``hasCorrect``: correct, right, exactly, spot on, well done, you got it, that's it ...,
      unless negated ("not right" is ``hasIncorrect``).
    - ``hasIncorrect``: wrong, incorrect, not (quite) right/correct, that's not it ...
    - ``hasRepeat``: repeat, again, pardon, come again, didn't catch/hear, what was the ...,
      a lone "what?"/"sorry?"/"huh?", and the person repeating themselves: I said, already,
      told you, as I said.
    - ``hasStop``: stop, quit, enough, end, finish, (I'm) done, no more, have to go, exit,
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


def _words(text: str) -> list[str]:
    return normalise(text).split()

# --------------------------------------------------------------------------------------------
# the labelled utterances


@dataclass(frozen=True)
class Utterance:
    """One labelled example: what was typed, in which context, and the act it realises."""

    text: str
    last_system_act: str
    subtask: str
    act: str


def load_utterances(path: str | Path) -> list[Utterance]:
    """Read a YAML list of ``{text, last_system_act, subtask, act}`` mappings.

    Raises ``SpecError`` (``where`` = the path, and the item's index) for a missing or
    unreadable file, or an item that is not such a mapping of strings.
    """
    path = Path(path)
    data = read_yaml(path, what="utterances", loader=SafeLoader)[0]  # docs/input-limits.md
    if not isinstance(data, list):
        raise SpecError("utterances must be a YAML list", where=str(path),
                        expected="a list of {text, last_system_act, subtask, act}")
    out = []
    keys = ("text", "last_system_act", "subtask", "act")
    for i, item in enumerate(data):
        if not isinstance(item, dict) or set(item) != set(keys):
            raise SpecError(f"item {i}: expected exactly the keys {list(keys)}",
                            where=str(path), found=repr(item)[:80])
        values = [item[k] if item[k] is not None else "" for k in keys]
        if not all(isinstance(v, str) for v in values):
            raise SpecError(f"item {i}: every value must be a string", where=str(path),
                            found=repr(item)[:80])
        out.append(Utterance(*values))
    return out


# --------------------------------------------------------------------------------------------
# the recogniser


def _token(text: str, taken: set[str]) -> str:
    from ..models.fit import _token as token

    return token(text, taken)


@dataclass(eq=False)
class ActRecogniser:
    """P(user act | lastSystemDialogueAct, subtask, binary features), compiled to numpy.

    ``acts``, ``system_acts`` and ``subtasks`` are the state lists (index order).
    ``log_prior[a]`` = log P(act = a); ``log_context[k][v, a]`` = log P(context feature k = v |
    act = a) (k = 0 for the system act, 1 for the subtask); ``log_binary[f, v, a]`` = log
    P(binary feature f = v | act = a).  ``network`` is the ``FittedNetwork`` (pgmpy model) the
    tables came from (``None`` only for a recogniser built by hand).
    """

    acts: tuple[str, ...]
    system_acts: tuple[str, ...]
    subtasks: tuple[str, ...]
    log_prior: np.ndarray
    log_context: tuple[np.ndarray, np.ndarray]
    log_binary: np.ndarray
    lexicon: frozenset[str] = frozenset()
    names: tuple[str, ...] = ()
    equivalent_sample_size: float = 5.0
    context_sample_size: float = 5.0
    #: system acts after which a lone word is taken for the person's name (the domain's
    #: ``play: acts: name_request``)
    name_requests: frozenset[str] = frozenset()
    network: Any = field(default=None, repr=False)
    _sys_index: dict[str, int] = field(init=False, repr=False)
    _sub_index: dict[str, int] = field(init=False, repr=False)
    _rows: np.ndarray = field(init=False, repr=False)
    _inference: Any = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self._sys_index = {s: i for i, s in enumerate(self.system_acts)}
        self._sub_index = {s: i for i, s in enumerate(self.subtasks)}
        self._rows = np.arange(len(BINARY_FEATURES))

    # ------------------------------------------------------------------------- learning

    @classmethod
    def fit(cls, examples: Iterable[Utterance | Mapping[str, str]], system_acts: Sequence[str],
            subtasks: Sequence[str], acts: Sequence[str], *, names: Sequence[str] = (),
            name_requests: Iterable[str] = (), choices: Sequence[str] = (),
            equivalent_sample_size: float = 5.0,
            context_sample_size: float = CONTEXT_SAMPLE_SIZE) -> ActRecogniser:
        """Learn the network from labelled ``examples`` (``Utterance``s or mappings alike).

        ``system_acts``, ``subtasks`` and ``acts`` list every state (seen in the examples or
        not); ``"None"`` is added to ``acts`` if missing.  An example whose system act, subtask
        or act is not listed raises ``ValueError``.

        Parameters are BDeu-smoothed (pgmpy's ``DiscreteBayesianEstimator(prior_type="BDeu")``)
        with an equivalent sample size of ``equivalent_sample_size`` for the act and the binary
        features and of ``context_sample_size`` for the two context features.
        """
        acts = tuple(dict.fromkeys([*acts, NO_ACT]))
        name_requests = frozenset(name_requests)
        system_acts = tuple(dict.fromkeys(system_acts))
        subtasks = tuple(dict.fromkeys(subtasks))
        tokens = {ACT: _tokens(acts), "lastSystemDialogueAct": _tokens(system_acts),
                  "subtask": _tokens(subtasks)}
        rows = []
        lexicon: set[str] = set()
        for i, ex in enumerate(examples):
            u = ex if isinstance(ex, Utterance) else Utterance(
                str(ex.get("text") or ""), str(ex["last_system_act"]), str(ex["subtask"]),
                str(ex["act"]))
            for value, states, what in ((u.act, acts, "act"),
                                        (u.last_system_act, system_acts, "last_system_act"),
                                        (u.subtask, subtasks, "subtask")):
                if value not in states:
                    raise ValueError(f"example {i} ({u.text!r}): unknown {what} {value!r}")
            row = {ACT: tokens[ACT][acts.index(u.act)],
                   "lastSystemDialogueAct":
                       tokens["lastSystemDialogueAct"][system_acts.index(u.last_system_act)],
                   "subtask": tokens["subtask"][subtasks.index(u.subtask)]}
            feats = detect_features(u.text, names,
                                    expecting_name=u.last_system_act in name_requests,
                                    choices=choices)
            row.update({f: str(v) for f, v in feats.items()})
            rows.append(row)
            if u.act != NO_ACT:
                lexicon.update(_words(u.text))
        if not rows:
            raise ValueError("no examples")
        states = {ACT: tokens[ACT], "lastSystemDialogueAct": tokens["lastSystemDialogueAct"],
                  "subtask": tokens["subtask"]}
        states.update({f: ["0", "1"] for f in BINARY_FEATURES})
        ess = {ACT: equivalent_sample_size, **dict.fromkeys(BINARY_FEATURES,
                                                            equivalent_sample_size),
               **dict.fromkeys(CONTEXT_FEATURES, context_sample_size)}
        network = _fit_naive_bayes(rows, states, ess)
        return cls._compile(network, acts, system_acts, subtasks, lexicon=frozenset(lexicon),
                            names=tuple(names), ess=equivalent_sample_size,
                            context_ess=context_sample_size, name_requests=name_requests)

    @classmethod
    def _compile(cls, network: Any, acts: tuple[str, ...], system_acts: tuple[str, ...],
                 subtasks: tuple[str, ...], *, lexicon: frozenset[str], names: tuple[str, ...],
                 ess: float, context_ess: float,
                 name_requests: frozenset[str] = frozenset()) -> ActRecogniser:
        """The numpy tables of a fitted naive-Bayes network whose states are tokens."""
        act_states = network.states[ACT]
        if len(act_states) != len(acts):
            raise ValueError("the network's acts do not match the vocabulary")
        prior_cpd = network.model.get_cpds(ACT)
        if prior_cpd.variables[1:]:
            raise ValueError(f"{ACT} must be the network's root")
        order = [list(prior_cpd.state_names[ACT]).index(t) for t in act_states]
        prior = np.asarray(prior_cpd.values, dtype=float).reshape(-1)[order]

        def table(feature: str, expected: int) -> np.ndarray:
            cond = network[feature]
            if cond.parents != (ACT,) or cond.parent_states[0] != tuple(act_states):
                raise ValueError(f"{feature} must have the single parent {ACT}")
            if cond.card != expected:
                raise ValueError(f"{feature} has {cond.card} states, expected {expected}")
            return np.log(cond.table.T)  # (feature value, act)

        context = (table("lastSystemDialogueAct", len(system_acts)),
                   table("subtask", len(subtasks)))
        binary = np.stack([table(f, 2) for f in BINARY_FEATURES])
        return cls(acts=acts, system_acts=system_acts, subtasks=subtasks,
                   log_prior=np.log(prior), log_context=context, log_binary=binary,
                   lexicon=lexicon, names=names, equivalent_sample_size=ess,
                   context_sample_size=context_ess, name_requests=name_requests,
                   network=network)

    # ---------------------------------------------------------------------- recognition

    def features(self, text: str, last_system_act: str | None = None,
                 subtask: str | None = None, *, names: Sequence[str] = (),
                 choices: Sequence[str] = ()) -> dict[str, Any]:
        """The evidence for ``text`` in context: context values (as given) and binary features."""
        feats: dict[str, Any] = {"lastSystemDialogueAct": last_system_act, "subtask": subtask}
        feats.update(detect_features(text, (*self.names, *names),
                                     expecting_name=last_system_act in self.name_requests,
                                     choices=choices))
        return feats

    def posterior(self, evidence: Mapping[str, Any]) -> np.ndarray:
        """P(act | evidence) over ``self.acts``, from the compiled tables.

        ``evidence`` maps feature names to values: the system act and subtask by name, binary
        features as 0/1; a missing feature, or a context value outside the vocabulary, is
        summed out.
        """
        logp = self.log_prior.copy()
        i = self._sys_index.get(evidence.get("lastSystemDialogueAct"))  # type: ignore[arg-type]
        if i is not None:
            logp += self.log_context[0][i]
        j = self._sub_index.get(evidence.get("subtask"))  # type: ignore[arg-type]
        if j is not None:
            logp += self.log_context[1][j]
        if all(f in evidence for f in BINARY_FEATURES):
            bits = np.fromiter((1 if evidence[f] else 0 for f in BINARY_FEATURES), dtype=np.intp,
                               count=len(BINARY_FEATURES))
            logp += self.log_binary[self._rows, bits].sum(axis=0)
        else:
            for k, f in enumerate(BINARY_FEATURES):
                if f in evidence:
                    logp += self.log_binary[k, 1 if evidence[f] else 0]
        logp -= logp.max()
        p = np.exp(logp)
        return p / p.sum()

    def recognise(self, text: str, last_system_act: str | None = None,
                  subtask: str | None = None, *, names: Sequence[str] = (),
                  choices: Sequence[str] = ()) -> tuple[str, float]:
        """``(act, P(act | evidence))`` for the most probable act; never raises.

        Empty input, input without letters or digits, and gibberish (see the module's
        docstring) give ``("None", 1.0)``; when some detector fired, "None" is ruled out and
        the probability is renormalised over the other acts (``posterior`` stays the network's).  ``names`` (known names) and ``choices`` (the
        current question's choices) help the detectors.
        """
        try:
            s = normalise(text)
            if not re.search(r"[a-z0-9]", s):
                return NO_ACT, 1.0
            evidence = self.features(text, last_system_act, subtask, names=names,
                                     choices=choices)
            if not any(evidence[f] for f in BINARY_FEATURES) and all(
                    w not in self.lexicon and w not in _COMMON and _gibberish(w)
                    for w in s.split()):
                return NO_ACT, 1.0
            p = self.posterior(evidence)
            if NO_ACT in self.acts and any(evidence[f] for f in BINARY_FEATURES):
                # something was understood: not "None" (P renormalised over the other acts)
                p = p.copy()
                p[self.acts.index(NO_ACT)] = 0.0
                p /= p.sum()
            k = int(np.argmax(p))
            return self.acts[k], float(p[k])
        except Exception:  # noqa: BLE001 - a recogniser that raises would crash the chat
            return NO_ACT, 1.0

    # -------------------------------------------------------------------- pgmpy reference

    def token_evidence(self, evidence: Mapping[str, Any]) -> dict[str, str]:
        """``evidence`` as the network's (BIF-safe) state tokens, unknown context values dropped."""
        if self.network is None:
            raise ValueError("this recogniser has no network")
        out: dict[str, str] = {}
        for key, index, states in (("lastSystemDialogueAct", self._sys_index,
                                    self.network.states["lastSystemDialogueAct"]),
                                   ("subtask", self._sub_index, self.network.states["subtask"])):
            i = index.get(evidence.get(key))  # type: ignore[arg-type]
            if i is not None:
                out[key] = states[i]
        for f in BINARY_FEATURES:
            if f in evidence:
                out[f] = "1" if evidence[f] else "0"
        return out

    def query_pgmpy(self, evidence: Mapping[str, Any]) -> dict[str, float]:
        """P(act | evidence) by pgmpy's VariableElimination on the network (slow; for checking).

        Same ``evidence`` as ``posterior``; the answer is keyed by act name.
        """
        from ..models.bayesnet import inference_engine

        if self._inference is None:
            self._inference = inference_engine(self.network.model, "ve")
        factor = self._inference.query([ACT], evidence=self.token_evidence(evidence),
                                       show_progress=False)
        by_token = dict(zip((str(s) for s in factor.state_names[ACT]),
                            np.asarray(factor.values, dtype=float).tolist()))
        return {a: by_token[t] for a, t in zip(self.acts, self.network.states[ACT])}

    # ------------------------------------------------------------------------- files

    def save(self, path: str | Path) -> None:
        """Write the network as BIF at ``path`` and the vocabularies as ``<path>.json``.

        BIF holds state *tokens* (``Confirm(no)+Provide(Name)`` -> ``Confirm_no__Provide_Name_``);
        the JSON sidecar maps them back and keeps the lexicon and known names.  Both files are
        written atomically.
        """
        from ..experiment.files import write_json_atomic
        from ..models.bayesnet import save_network

        if self.network is None:
            raise ValueError("this recogniser has no network to save")
        path = Path(path)
        save_network(self.network, path)
        write_json_atomic(_sidecar(path), {
            "format": SIDECAR_FORMAT, "version": SIDECAR_VERSION, "class": ACT,
            "features": list(FEATURES),
            "states": {ACT: list(self.acts), "lastSystemDialogueAct": list(self.system_acts),
                       "subtask": list(self.subtasks)},
            "tokens": {k: list(self.network.states[k])
                       for k in (ACT, "lastSystemDialogueAct", "subtask")},
            "equivalent_sample_size": self.equivalent_sample_size,
            "context_sample_size": self.context_sample_size,
            "names": list(self.names), "lexicon": sorted(self.lexicon),
            "name_requests": sorted(self.name_requests)})

    @classmethod
    def load(cls, path: str | Path) -> ActRecogniser:
        """Read what ``save`` wrote; ``SpecError`` (``where`` = the file) if it is unusable."""
        from ..models.bayesnet import load_network

        path = Path(path)
        side = _sidecar(path)
        meta = read_json(side, what="recogniser's vocabularies")
        if not isinstance(meta, dict) or meta.get("format") != SIDECAR_FORMAT:
            raise SpecError("not a dialogue-act recogniser sidecar", where=str(side),
                            expected=f"format: {SIDECAR_FORMAT}")
        network = load_network(path, targets=list(FEATURES))
        try:
            states, tokens = meta["states"], meta["tokens"]
            for k in (ACT, "lastSystemDialogueAct", "subtask"):
                if list(network.states[k]) != list(tokens[k]) or len(tokens[k]) != len(states[k]):
                    raise SpecError(f"the states of {k} in the BIF file do not match the sidecar",
                                    where=str(path))
            return cls._compile(network, tuple(states[ACT]), tuple(states["lastSystemDialogueAct"]),
                                tuple(states["subtask"]), lexicon=frozenset(meta["lexicon"]),
                                names=tuple(meta.get("names", ())),
                                ess=float(meta.get("equivalent_sample_size", 5.0)),
                                context_ess=float(meta.get("context_sample_size", 5.0)),
                                name_requests=frozenset(meta.get("name_requests", ())))
        except (KeyError, TypeError, ValueError) as exc:
            raise SpecError(f"unusable recogniser: {exc}", where=str(side)) from None


def _fit_naive_bayes(rows: list[dict[str, str]], states: dict[str, list[str]],
                     ess: dict[str, float]) -> Any:
    """The network act -> every feature with BDeu parameters, as a ``FittedNetwork``.

    The features are its leaves (its "targets", each compiled to P(feature | act)); the act's
    own table is read from the pgmpy model.
    """
    import pandas as pd
    from pgmpy.models import DiscreteBayesianNetwork
    from pgmpy.parameter_estimator import DiscreteBayesianEstimator

    from ..models.bayesnet import ROLE_PROPERTY, ROLE_TARGET, FittedNetwork, compile_network

    frame = pd.DataFrame({v: pd.Categorical([r[v] for r in rows], categories=states[v])
                          for v in states})
    model = DiscreteBayesianNetwork()
    model.add_nodes_from(list(states))
    model.add_edges_from((ACT, f) for f in FEATURES)
    estimator = DiscreteBayesianEstimator(state_names=states, prior_type="BDeu",
                                          equivalent_sample_size=ess)
    estimator.fit(model, frame)
    model.add_cpds(*estimator.parameters_)
    model.check_model()
    for f in FEATURES:
        model.nodes[f][ROLE_PROPERTY] = ROLE_TARGET
    return FittedNetwork(model=model, targets=FEATURES,
                         conditionals=compile_network(model, FEATURES),
                         states={v: tuple(states[v]) for v in states})


def _tokens(values: Sequence[str]) -> list[str]:
    taken: set[str] = set()
    return [_token(v, taken) for v in values]


def _sidecar(path: Path) -> Path:
    return path.with_name(path.name + ".json")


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
