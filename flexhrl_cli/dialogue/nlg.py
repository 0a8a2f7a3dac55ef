"""Natural-language generation: what the robot says for each system dialogue act.

A template file (``domains/quiz/nlg.yaml``) gives several variations per primitive action, in
the style of the paper's Table V::

    format: 1
    templates:
      Salutation(Greet):
        - "Hi, my name is NAO. What's your name?"
        - "Hello there! I'm NAO, and you are?"
      Salutation(WithName):
        - "Nice to meet you, {name}."

:meth:`Templates.load` validates the file against a domain: every key is a primitive action of
the domain, every variation is a distinct non-empty string, every placeholder is one of
:data:`PLACEHOLDERS`; an action without templates falls back to its ``say`` text in the domain.
Problems raise :class:`~flexhrl_cli.errors.SpecError` naming ``file:line key.path``.

:meth:`Templates.say` draws one variation with a single uniform draw ``u()`` (for instance a
:class:`~flexhrl_cli.engine.randomness.RandomStream`), never the variation it chose the last
time for the same act, and fills the placeholders; a placeholder without a value stays visible
("{name}"), so a missing value shows instead of silently vanishing.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, NoReturn

import yaml

from ..errors import SpecError, UsageError
from ..domain.model import Domain
from ..domain.yamlsource import KeyPath, SourceMap, SpecLoader, load_yaml

FORMAT_VERSION = 1

#: The placeholders a template may use, and what the caller fills them with.
PLACEHOLDERS: dict[str, str] = {
    "name": "the person's name",
    "question": "the question being played, as read out",
    "choices": "its choices read out with their numbers, e.g. '1 guitar, 2 drums, 3 violin'",
    "answer": "the correct choice, read out, e.g. 'number four, flute'",
    "choice": "the choice the person named, or the robot's pick among the person's choices",
    "wrong": "a wrong choice of the question that the person has not named (for hints)",
    "right": "questions answered right in this round",
    "asked": "questions asked in this round",
    "rounds": "rounds played in this session",
    "score": "the session's score so far, e.g. '4 out of 6'",
    "said": "(in lines:) what the robot said last",
    "options": "(in lines: way_on, go_on) what the person can type to move on",
    "filed": "(in lines: namesake) the name a namesake's session is filed under",
}
#: Besides these, every variable of the domain is a placeholder: its value, said with the
#: first word of its slot when the `play:` section has one (``{heardDest}`` -> "the station").
#: Lines the templates may give under ``lines:`` (say() falls back to built-in texts).
LINES: dict[str, str] = {
    "clarify": "Sorry, I did not understand that. {said}",
    "repeat": "{said}",
    "unsure": "Hmm, I am not sure.",
    "closing": "Okay, let's stop here. Thank you, {name}. Bye!",
    "interject": "(Press Enter to let me go on, or speak.)",
    "way_on": "You can type {options}. {said}",
    "go_on": "Press Enter to let me go on, or type {options}. {said}",
    "later": "Okay, I will do that as soon as we can. {said}",
    "not_yet": "I have to finish this first; then I will do that. {said}",
    "cannot": "Sorry, I can't do that any more. {said}",
    "taken": "As you asked. {said}",
    "not_now": "I can't do that now, so I will go on.",
    "ask_again": "Once more: {question} The choices are {choices}.",
    "welcome_back": "Good to see you again, {name}!",
    "same_person": "{name}, have we played together before?",
    "namesake": "Then nice to meet you, {name}! I will keep your notes as {filed}.",
    "lost": "I am having trouble understanding you, so let's stop here. Bye!",
}

#: Lines about a request of the person's, kept or declined: ``"LINE ACT"`` is for their act ACT.
PER_ACT = ("later", "not_yet", "cannot", "taken")


def _person_acts(domain: Domain) -> set[str]:
    """The person's acts a domain names: its effects' and events' labels, and its play acts."""
    acts = {e.act for a in (*domain.actions, *domain.events) for e in a.effects if e.act}
    play = domain.play
    if play is not None:
        acts |= {a for _, role in play.acts for a in role}
        acts |= {r.act for _, replies in play.replies for r in replies}
        acts |= {r.act for r in play.interjections}
    return acts


#: ``{meant_Var}``: the value a system act meant to give, given only when it gave another one
#: (a taxi that slipped); a variation naming one is then said rather than the others.
MEANT = "meant_"
#: ``{still_Var}``: the value a system act left as it was, given only when it changed nothing
#: (a taxi that drove into the edge of the town); a variation naming one is then said.
STILL = "still_"
_PLACEHOLDER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")
_TOP_KEYS = ("format", "templates", "lines")

Uniform = Callable[[], float]


def fill(text: str, values: Mapping[str, object]) -> str:
    """Replace every ``{key}`` that has a value; the others stay as they are (visible)."""
    return _PLACEHOLDER.sub(
        lambda m: str(values[m.group(1)]) if m.group(1) in values else m.group(0), text)


def placeholders(text: str) -> tuple[str, ...]:
    """The placeholder names in ``text``, in order of appearance."""
    return tuple(m.group(1) for m in _PLACEHOLDER.finditer(text))


@dataclass
class Templates:
    """The variations of every primitive action of a domain, and the last choice per act."""

    variations: dict[str, tuple[str, ...]]
    #: actions that use the domain's ``say`` text because the template file has none for them
    fallbacks: tuple[str, ...] = ()
    source: str = ""
    lines: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: ``"ACTION Var=value"`` -> variations said for ACTION instead while Var has that value
    #: (the quiz's Express(Sadness) after a good round says a happy line: the score decides)
    when: dict[str, tuple[str, ...]] = field(default_factory=dict)
    _last: dict[str, int] = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------------------------ loading

    @classmethod
    def from_domain(cls, domain: Domain) -> Templates:
        """One variation per action: its ``say`` text (actions without one are left out)."""
        variations = {a.name: (a.say,) for a in domain.actions if a.say}
        return cls(variations, fallbacks=tuple(variations), source=domain.source)

    @classmethod
    def load(cls, path: str | Path, domain: Domain) -> Templates:
        """Read and validate a template file for ``domain``; the first problem raises SpecError."""
        path = Path(path)
        data, where = load_yaml(path, what="NLG template file", loader=SpecLoader)

        def fail(message: str, at: KeyPath, found: object = None,
                 expected: str | None = None) -> NoReturn:
            raise SpecError(message, where=where.where(at), found=found, expected=expected)

        table = _top_level(data, fail)
        _check_duplicate_keys(path, where)

        actions = {a.name: a for a in domain.actions}
        known = (*PLACEHOLDERS, *(v.name for v in domain.variables),
                 *(f"now_{v.name}" for v in domain.variables),
                 *(f"{MEANT}{v.name}" for v in domain.variables),
                 *(f"{STILL}{v.name}" for v in domain.variables))
        lines = data.get("lines") or {}
        if not isinstance(lines, dict):
            fail("'lines' must be a mapping", ("lines",), found=type(lines).__name__,
                 expected=f"a mapping of {', '.join(LINES)} to lists of variations")
        acts = _person_acts(domain)
        for key in lines:  # a line, or a line said after one action: "way_on Request(Question)"
            line, _, after = str(key).partition(" ")
            if line not in LINES or after and after not in (acts if line in PER_ACT else actions):
                fail("unknown line", ("lines", str(key)), found=str(key),
                     expected="one of " + ", ".join(LINES) + ", each optionally followed by a "
                     "space and the action it is said after (for " + ", ".join(PER_ACT) +
                     ": the person's act it answers)")
        variations: dict[str, tuple[str, ...]] = {}
        when: dict[str, tuple[str, ...]] = {}
        for name, items in table.items():
            at: KeyPath = ("templates", str(name))
            if " " in str(name):  # "ACTION Var=value": said instead while Var == value
                _check_when(str(name), actions, domain, at, fail)
                when[str(name)] = _variations(items, at, known, fail)
                continue
            if name not in actions:
                close = difflib.get_close_matches(str(name), list(actions), n=1)
                fail("unknown action", at, found=str(name),
                     expected=f"'{close[0]}'" if close else
                     f"a primitive action of domain '{domain.name}'")
            variations[str(name)] = _variations(items, at, known, fail)
        said = {k: _variations(v, ("lines", str(k)), PLACEHOLDERS, fail) for k, v in lines.items()}

        fallbacks = []
        for action in domain.actions:
            if action.name in variations:
                continue
            if not action.say:
                fail("an action has neither templates nor a 'say' text", ("templates",),
                     found=action.name, expected=f"templates for '{action.name}'")
            variations[action.name] = (action.say,)
            fallbacks.append(action.name)
        ordered = {a.name: variations[a.name] for a in domain.actions}
        return cls(ordered, fallbacks=tuple(fallbacks), source=str(path), lines=said, when=when)

    # ---------------------------------------------------------------------------- speaking

    def __contains__(self, action: object) -> bool:
        return action in self.variations

    def choose(self, action: str, u: Uniform) -> int:
        """The index of the variation to say for ``action``, from exactly one draw ``u()``.

        Uniform over the variations, except the one chosen last time for this act (when there
        are at least two).
        """
        options = self._options(action)
        x = u()
        n = len(options)
        last = self._last.get(action)
        if n == 1 or last is None:
            index = min(int(x * n), n - 1)
        else:
            index = min(int(x * (n - 1)), n - 2)
            if index >= last:
                index += 1
        self._last[action] = index
        return index

    def say(self, action: str, values: Mapping[str, Any], u: Uniform,
            state: Mapping[str, str] | None = None) -> str:
        """One variation for ``action`` with its placeholders filled from ``values``.

        ``state`` (variable -> value): where the templates have ``"ACTION Var=value"`` and Var
        has that value, those variations are said instead.

        Only variations whose placeholders all have a value are said; when none has, the
        ``unsure`` line is (nothing is made up, and no "{choice}" shows).  Given a
        ``{meant_Var}`` (the act did not go as meant) or a ``{still_Var}`` (it changed nothing),
        those that name the most of these kinds are said.
        """
        action = next((key for key in self.when if state is not None and
                       key.startswith(action + " ") and
                       state.get(key[len(action) + 1:].partition("=")[0]) ==
                       key.partition("=")[2]), action)
        options = self._options(action)
        usable = [i for i, t in enumerate(options) if all(p in values for p in placeholders(t))]
        if not usable:
            return self.line("unsure", values, u)
        kinds = [k for k in (MEANT, STILL) if any(name.startswith(k) for name in values)]
        told = [sum(any(p.startswith(k) for p in placeholders(options[i])) for k in kinds)
                for i in usable]
        if told and max(told):  # it did not go as meant, or changed nothing: one that says so
            usable = [i for i, n in zip(usable, told) if n == max(told)]
        if len(usable) == len(options):
            return fill(options[self.choose(action, u)], values)
        if len(usable) > 1 and self._last.get(action) in usable:  # not the same twice in a row
            usable.remove(self._last[action])
        index = usable[min(int(u() * len(usable)), len(usable) - 1)]
        self._last[action] = index
        return fill(options[index], values)

    def line(self, key: str, values: Mapping[str, Any], u: Uniform, after: str = "") -> str:
        """One of the ``lines:`` (e.g. ``clarify``; ``"way_on ACTION"`` when said after ACTION
        and the templates have it), or the built-in text for ``key``."""
        if f"{key} {after}" in self.lines:
            key = f"{key} {after}"
        options = self.lines.get(key) or (LINES[key],)
        n, last = len(options), self._last.get(f"lines:{key}")
        index = min(int(u() * (n - 1 if n > 1 and last is not None else n)), n - 1)
        if n > 1 and last is not None and index >= last:  # never the same one twice in a row
            index += 1
        self._last[f"lines:{key}"] = index
        return " ".join(fill(options[index], values).split())

    def reset(self) -> None:
        """Forget the last choices (a new conversation may start with any variation)."""
        self._last.clear()

    def _options(self, action: str) -> tuple[str, ...]:
        if action in self.when:
            return self.when[action]
        try:
            return self.variations[action]
        except KeyError:
            close = difflib.get_close_matches(action, list(self.variations), n=1)
            raise UsageError("no text for this dialogue act", where=self.source or None,
                             found=action, expected=f"'{close[0]}'" if close else
                             "a primitive action of the domain") from None


def _check_when(key: str, actions: Mapping[str, Any], domain: Domain, at: KeyPath,
                fail: Callable[..., NoReturn]) -> None:
    """``"ACTION Var=value"``: a primitive action, a variable of the domain and one of its
    values; else one error naming the key."""
    action, _, condition = key.partition(" ")
    var, _, value = condition.partition("=")
    known = {v.name: v.values for v in domain.variables}
    if action not in actions or var not in known or value not in known[var]:
        fail("unknown action, variable or value", at, found=key,
             expected="'ACTION Var=value': a primitive action, then a variable of domain "
                      f"'{domain.name}' and one of its values")


def _top_level(data: Any, fail: Callable[..., NoReturn]) -> dict:
    """The file's top level checked: a mapping with ``format`` and ``templates``; the table."""
    if not isinstance(data, dict):
        fail("an NLG template file must be a mapping", (), found=type(data).__name__,
             expected="a mapping with 'format' and 'templates'")
    for key in data:
        if key not in _TOP_KEYS:
            fail("unknown top-level key", (str(key),), found=str(key),
                 expected="only 'format', 'templates' and 'lines'")
    if "format" not in data:
        fail("missing key 'format'", (), expected=f"format: {FORMAT_VERSION}")
    if data["format"] != FORMAT_VERSION or isinstance(data["format"], bool):
        fail("unsupported NLG template format", ("format",), found=data["format"],
             expected=f"format: {FORMAT_VERSION}")
    if "templates" not in data:
        fail("missing key 'templates'", (), expected="a mapping of actions to variations")
    table = data["templates"]
    if not isinstance(table, dict):
        fail("'templates' must be a mapping", ("templates",), found=type(table).__name__,
             expected="a mapping of action names to lists of variations")
    return table


def _variations(items: Any, at: KeyPath, known: Any, fail: Callable[..., NoReturn]
                ) -> tuple[str, ...]:
    """A validated list of distinct variations (a lone string is a list of one)."""
    if isinstance(items, str):
        items = [items]
    if not isinstance(items, list) or not items:
        fail("the variations must be a non-empty list of strings", at,
             found=items if not isinstance(items, (dict, list)) else type(items).__name__,
             expected="a list of quoted strings")
    seen: dict[str, int] = {}
    for i, text in enumerate(items):
        here = at + (i,)
        if not isinstance(text, str) or not text.strip():
            fail("a variation must be a non-empty string", here, found=text,
                 expected="a quoted sentence")
        text = " ".join(text.split())
        _check_placeholders(text, lambda m, f, e, at=here: fail(m, at, f, e), known)
        if text in seen:
            fail("duplicate variation", here, found=text,
                 expected=f"a text different from variation [{seen[text]}]")
        seen[text] = i
    return tuple(" ".join(t.split()) for t in items)


def _check_placeholders(text: str, fail: Callable[[str, object, str | None], NoReturn],
                        known: Any = PLACEHOLDERS) -> None:
    for name in placeholders(text):
        if name not in known:
            close = difflib.get_close_matches(name, list(known), n=1)
            fail("unknown placeholder", "{" + name + "}",
                 "{" + close[0] + "}" if close else
                 "one of " + ", ".join("{" + p + "}" for p in PLACEHOLDERS) +
                 " or a variable of the domain")
    rest = _PLACEHOLDER.sub("", text)
    if "{" in rest or "}" in rest:
        fail("malformed placeholder (a stray brace)", text,
             "placeholders written {name}, with no spaces inside")


def _check_duplicate_keys(path: Path, where: SourceMap) -> None:
    """YAML keeps the last of two equal keys silently; an action listed twice is an error."""
    root = yaml.compose(path.read_text(encoding="utf-8"), Loader=SpecLoader)
    if not isinstance(root, yaml.MappingNode):
        return
    for key_node, value_node in root.value:
        if getattr(key_node, "value", None) != "templates":
            continue
        if not isinstance(value_node, yaml.MappingNode):
            return
        first: dict[str, int] = {}
        for action_node, _ in value_node.value:
            name = str(action_node.value)
            line = action_node.start_mark.line + 1
            if name in first:
                raise SpecError("action listed twice", where=f"{where.file}:{line} templates."
                                f"{name}", found=name,
                                expected=f"one entry (the first is at line {first[name]})")
            first[name] = line
