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
factor.  Its parameters are BDeu-smoothed (pgmpy's ``DiscreteBayesianEstimator(prior_type=
"BDeu")``); it is kept as a ``flexhrl_cli.models.bayesnet.FittedNetwork`` (the features are
its leaves) and *compiled*: the log prior and one log-table per feature go into numpy arrays, so
``ActRecogniser.recognise`` costs a few tens of microseconds and never touches pgmpy.
``ActRecogniser.query_pgmpy`` asks pgmpy's VariableElimination the same question, for checking.

Input that has no letters or digits, or in which no detector fires and every word is unknown
(in neither the training texts nor a list of common words) and looks like gibberish (no vowel,
a keyboard run such as "asdf", a letter three times ...), is ``"None"`` (``NO_ACT``) with
probability 1 without consulting the network; anything else gets the network's best guess
(which is often "None" too: the training utterances include unintelligible ones).
Text is cut to ``MAX_CHARS`` characters first, so very long input costs no more than short.

The network is fitted, saved and loaded by ``models/`` (``models/classifier.py``,
``models/bayesnet.py``), which import pgmpy lazily; this module never imports it. The
detectors are in ``detectors.py``.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SpecError
from ..models.bayesnet import inference_engine, load_network, save_network
from ..models.classifier import class_prior, class_query, fit_naive_bayes, state_tokens
from ..readers import SafeLoader, read_json, read_yaml
from ..writers.files import write_json_atomic
from .detectors import (BINARY_FEATURES, COMMON_WORDS, MAX_CHARS, detect_features, extract_name,
                        looks_like_gibberish, normalise, words_of)
from .words import WordModel

__all__ = ["ACT", "BINARY_FEATURES", "CONTEXT_FEATURES", "FEATURES", "NO_ACT",
           "ActRecogniser", "Utterance", "detect_features", "extract_name", "load_utterances"]

NO_ACT = "None"
ACT = "userDialogueAct"
CONTEXT_FEATURES = ("lastSystemDialogueAct", "subtask")
FEATURES = CONTEXT_FEATURES + BINARY_FEATURES
#: BDeu equivalent sample size of the context features' tables (see ``ActRecogniser.fit``).
CONTEXT_SAMPLE_SIZE = 5.0
#: An act whose probability from the typed text alone (no context) is below this share of the
#: best act's is not taken, however likely the context makes it: the text says something else
#: ("I want to stop" is not "I liked it"; "no" at the fare is no payment, issue 21).  The
#: default; a domain may declare its own (``play: text_support``), chosen by the rule of
#: docs/domain-spec.md, "Everyday replies" (the taxi 0.1; the quiz keeps this one).
TEXT_SUPPORT = 0.003
#: Typed text in which no detector fires and no word is one of the training texts' says nothing
#: the network can hear: the context's guess is taken only at this confidence or more ("yo" at
#: a greeting, 1.0), else it is "None" ("banana" after "Did you say the blue stand?" is not a
#: yes at 0.62).  The same bar as the words alone over the context (the taxi's `words_alone`).
CONTEXT_ALONE = 0.9

#: Where a detector fired, "None" is ruled out and the rest renormalised, unless the network
#: itself gives "None" this much or more: then what was typed is no act of this point ("here
#: you go" at the taxi's "Where are you going?": None 0.82, and Request(Repeat) 0.64 once
#: renormalised).  The same bar as ``conversation.MIN_CONFIDENCE``; no held-out figure moves.
NOT_UNDERSTOOD = 0.5
SIDECAR_FORMAT = "flexhrl-nlu"
SIDECAR_VERSION = 1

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
                            where=str(path), found=item)
        values = [item[k] if item[k] is not None else "" for k in keys]
        if not all(isinstance(v, str) for v in values):
            raise SpecError(f"item {i}: every value must be a string", where=str(path),
                            found=item)
        out.append(Utterance(*values))
    return out


# --------------------------------------------------------------------------------------------
# the recogniser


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
    #: binary features never on in the training utterances: text that fires one says what
    #: none of them said (the taxi's "no idea": hasIDontKnow), so it is "None"
    unheard: frozenset[str] = frozenset()
    #: the share of ``TEXT_SUPPORT``, this recogniser's
    text_support: float = TEXT_SUPPORT
    #: acts the words alone may say where the context chose one they do not support (the
    #: domain's ``later`` and ``repeat`` roles: "take me to red" at the taxi's greeting)
    words_acts: frozenset[str] = frozenset()
    #: any other act the words alone say at this probability or more is taken there too (the
    #: domain's ``play: words_alone``: "here you go" at the taxi's greeting, 0.914); None: no
    words_alone: float | None = None
    #: acts that only let the system go on (the ``acknowledge`` role): where the context picks
    #: one the words do not support but the words say an act (``words_say``), it is kept, for
    #: the go-on point reads the words alone itself (docs/domain-spec.md, "go-on points")
    acknowledge: frozenset[str] = frozenset()
    #: the word model beside the network (``words.py``; None: no gate), and its bar: an act
    #: whose words support it against "None" below ``word_support`` is "None"
    words: WordModel | None = field(default=None, repr=False)
    word_support: float = 0.0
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
            context_sample_size: float = CONTEXT_SAMPLE_SIZE,
            text_support: float = TEXT_SUPPORT, words_acts: Iterable[str] = (),
            words_alone: float | None = None, acknowledge: Iterable[str] = (),
            off_topic: Sequence[str] = (), word_support: float | None = None
            ) -> ActRecogniser:
        """Learn the network from labelled ``examples`` (``Utterance``s or mappings alike).

        ``system_acts``, ``subtasks`` and ``acts`` list every state (seen in the examples or
        not); ``"None"`` is added to ``acts`` if missing.  An example whose system act, subtask
        or act is not listed raises ``ValueError``.

        Parameters are BDeu-smoothed (pgmpy's ``DiscreteBayesianEstimator(prior_type="BDeu")``)
        with an equivalent sample size of ``equivalent_sample_size`` for the act and the binary
        features and of ``context_sample_size`` for the two context features.
        ``text_support``, ``words_acts``, ``words_alone`` and ``acknowledge`` are kept as
        the fields of those names.  With ``off_topic`` texts and a ``word_support`` bar, a
        ``WordModel`` is fitted too (the examples' texts, and the off-topic ones as "None").
        """
        acts = tuple(dict.fromkeys([*acts, NO_ACT]))
        name_requests = frozenset(name_requests)
        system_acts = tuple(dict.fromkeys(system_acts))
        subtasks = tuple(dict.fromkeys(subtasks))
        tokens = {ACT: state_tokens(acts), "lastSystemDialogueAct": state_tokens(system_acts),
                  "subtask": state_tokens(subtasks)}
        rows, pairs = [], []
        lexicon: set[str] = set()
        heard: set[str] = set()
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
            pairs.append((u.text, u.act))
            heard.update(f for f in BINARY_FEATURES if feats[f])
            if u.act != NO_ACT:
                lexicon.update(words_of(u.text))
        if not rows:
            raise ValueError("no examples")
        states = {ACT: tokens[ACT], "lastSystemDialogueAct": tokens["lastSystemDialogueAct"],
                  "subtask": tokens["subtask"]}
        states.update({f: ["0", "1"] for f in BINARY_FEATURES})
        ess = {ACT: equivalent_sample_size, **dict.fromkeys(BINARY_FEATURES,
                                                            equivalent_sample_size),
               **dict.fromkeys(CONTEXT_FEATURES, context_sample_size)}
        network = fit_naive_bayes(rows, states, ACT, FEATURES, ess)
        return cls._compile(network, acts, system_acts, subtasks, lexicon=frozenset(lexicon),
                            names=tuple(names), ess=equivalent_sample_size,
                            context_ess=context_sample_size, name_requests=name_requests,
                            unheard=frozenset(BINARY_FEATURES) - heard,
                            text_support=text_support,
                            words_acts=frozenset(words_acts) & frozenset(acts),
                            words_alone=words_alone,
                            acknowledge=frozenset(acknowledge) & frozenset(acts),
                            words=None if word_support is None or not off_topic else
                            WordModel.fit(pairs, off_topic), word_support=word_support or 0.0)

    @classmethod
    def _compile(cls, network: Any, acts: tuple[str, ...], system_acts: tuple[str, ...],
                 subtasks: tuple[str, ...], *, lexicon: frozenset[str], names: tuple[str, ...],
                 ess: float, context_ess: float, name_requests: frozenset[str] = frozenset(),
                 unheard: frozenset[str] = frozenset(), text_support: float = TEXT_SUPPORT,
                 words_acts: frozenset[str] = frozenset(),
                 words_alone: float | None = None,
                 acknowledge: frozenset[str] = frozenset(), words: WordModel | None = None,
                 word_support: float = 0.0) -> ActRecogniser:
        """The numpy tables of a fitted naive-Bayes network whose states are tokens."""
        act_states = network.states[ACT]
        if len(act_states) != len(acts):
            raise ValueError("the network's acts do not match the vocabulary")
        prior = class_prior(network, ACT)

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
                   unheard=unheard, text_support=text_support, words_acts=words_acts,
                   words_alone=words_alone, acknowledge=acknowledge, words=words,
                   word_support=word_support, network=network)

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

        The network's act (``_recognise``) is taken only where the word model, if any, finds
        the words support it against "None" at ``word_support`` or more; else "None".
        """
        act, p = self._recognise(text, last_system_act, subtask, names=names, choices=choices)
        if act != NO_ACT and self.words is not None and self.word_support > 0.0:
            try:
                if self.words.support(text, act) < self.word_support:
                    return NO_ACT, 1.0  # the words say something else (issue 21)
            except Exception:  # noqa: BLE001 - a recogniser that raises would crash the chat
                return NO_ACT, 1.0
        return act, p

    def _recognise(self, text: str, last_system_act: str | None = None,
                   subtask: str | None = None, *, names: Sequence[str] = (),
                   choices: Sequence[str] = ()) -> tuple[str, float]:
        """The network's reading, with its bars (no word model).

        Empty input, input without letters or digits, and gibberish (see the module's
        docstring) give ``("None", 1.0)``; when some detector fired, "None" is ruled out and
        the probability is renormalised over the other acts (``posterior`` stays the
        network's).  An act the typed text alone hardly supports (``text_support``) is "None"
        too, unless the words alone say one of ``words_acts`` at ``NOT_UNDERSTOOD`` or more, or
        another act at ``words_alone`` or more (then it is that act, at that probability); and
        so is one that only the context supports, below ``CONTEXT_ALONE``, and text that fires
        a feature no training utterance fired (``unheard``).  Where a detector fired but the
        network still gives "None" at ``NOT_UNDERSTOOD`` or more, it is "None".  ``names``
        (known names) and ``choices`` (the current question's choices) help the detectors.
        """
        try:
            s = normalise(text)
            if not re.search(r"[a-z0-9]", s):
                return NO_ACT, 1.0
            evidence = self.features(text, last_system_act, subtask, names=names,
                                     choices=choices)
            if not any(evidence[f] for f in BINARY_FEATURES) and all(
                    w not in self.lexicon and w not in COMMON_WORDS and looks_like_gibberish(w)
                    for w in s.split()):
                return NO_ACT, 1.0
            if any(evidence[f] for f in self.unheard):
                return NO_ACT, 1.0  # the words say what no training utterance said
            p = self.posterior(evidence)
            if NO_ACT in self.acts and any(evidence[f] for f in BINARY_FEATURES):
                if p[self.acts.index(NO_ACT)] >= NOT_UNDERSTOOD:
                    return NO_ACT, 1.0  # the network itself finds no act of this point in it
                # something was understood: not "None" (P renormalised over the other acts)
                p = p.copy()
                p[self.acts.index(NO_ACT)] = 0.0
                p /= p.sum()
            k = int(np.argmax(p))
            support = self._text_support(evidence)
            if support[k] < self.text_support * support.max():
                said = None if last_system_act is None and subtask is None else \
                    self.words_say(text, names=names, choices=choices)
                if said is None:
                    return NO_ACT, 1.0  # the context alone chose it: the words say no act
                if self.acts[k] in self.acknowledge:  # a go-on point reads the words itself
                    return self.acts[k], float(p[k])
                return said  # what the words alone say: a request, a place ...
            if p[k] < CONTEXT_ALONE and not any(evidence[f] for f in BINARY_FEATURES) and \
                    not any(w in self.lexicon for w in words_of(text)):
                return NO_ACT, 1.0  # nothing typed says anything, and the context is unsure
            return self.acts[k], float(p[k])
        except Exception:  # noqa: BLE001 - a recogniser that raises would crash the chat
            return NO_ACT, 1.0

    def words_say(self, text: str, *, names: Sequence[str] = (),
                  choices: Sequence[str] = ()) -> tuple[str, float] | None:
        """What the words alone (no context) clearly say: one of ``words_acts`` at
        ``NOT_UNDERSTOOD`` or more, or another act at ``words_alone`` or more; else None."""
        alone, p = self.recognise(text, names=names, choices=choices)
        bar = NOT_UNDERSTOOD if alone in self.words_acts else self.words_alone
        return (alone, p) if alone != NO_ACT and bar is not None and p >= bar else None

    def _text_support(self, evidence: Mapping[str, Any]) -> np.ndarray:
        """P(act | the binary features alone): how far what was typed supports each act."""
        return self.posterior({f: evidence[f] for f in BINARY_FEATURES})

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
        if self._inference is None:
            self._inference = inference_engine(self.network.model, "ve")
        by_token = class_query(self._inference, ACT, self.token_evidence(evidence))
        return {a: by_token[t] for a, t in zip(self.acts, self.network.states[ACT])}

    # ------------------------------------------------------------------------- files

    def save(self, path: str | Path) -> None:
        """Write the network as BIF at ``path`` and the vocabularies as ``<path>.json``.

        BIF holds state *tokens* (``Confirm(no)+Provide(Name)`` -> ``Confirm_no__Provide_Name_``);
        the JSON sidecar maps them back and keeps the lexicon and known names.  Both files are
        written atomically.
        """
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
            "name_requests": sorted(self.name_requests), "unheard": sorted(self.unheard),
            "text_support": self.text_support, "words_acts": sorted(self.words_acts),
            "words_alone": self.words_alone, "acknowledge": sorted(self.acknowledge),
            "words": None if self.words is None else self.words.to_json(),
            "word_support": self.word_support})

    @classmethod
    def load(cls, path: str | Path) -> ActRecogniser:
        """Read what ``save`` wrote; ``SpecError`` (``where`` = the file) if it is unusable."""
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
                                name_requests=frozenset(meta.get("name_requests", ())),
                                unheard=frozenset(f for f in meta.get("unheard", ())
                                                  if f in BINARY_FEATURES),
                                text_support=float(meta.get("text_support", TEXT_SUPPORT)),
                                words_acts=frozenset(meta.get("words_acts", ())),
                                words_alone=meta.get("words_alone"),
                                acknowledge=frozenset(meta.get("acknowledge", ())),
                                words=None if meta.get("words") is None else
                                WordModel.from_json(meta["words"]),
                                word_support=float(meta.get("word_support", 0.0)))
        except (KeyError, TypeError, ValueError) as exc:
            raise SpecError(f"unusable recogniser: {exc}", where=str(side)) from None


def _sidecar(path: Path) -> Path:
    return path.with_name(path.name + ".json")
