"""Load a domain YAML file into a validated :class:`~flexhrl_cli.domain.model.Domain`.

Everything is checked here, once: names, values, conditions, the hierarchy, the grammar and its
expansion.  Each failure is a :class:`SpecError` naming ``file:line key.path``.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any, Sequence

from ..errors import FlexHRLError, SpecError, UsageError
from ..readers import parse_yaml
from .load_effects import DIRECTIONS, EFFECT_KINDS, _has_confidence_bins
from .load_hierarchy import _substitute
from .load_initial import InitialStatesPart
from .load_sections import SectionsPart
from .load_values import _ACT_NAME, _NAME
from .model import Domain, Learning, Variable
from .reader import Reader
from .templates import expand_templates
from .yamlsource import load_yaml

FORMAT_VERSION = 1
TOP_KEYS = ("format", "name", "description", "discount", "grammar", "root", "focus_variable",
            "focus_values", "unresponsive", "layout", "models", "play", "templates", "variables",
            "maps", "start", "success", "episode", "learning", "actions", "subtasks", "events",
            "transitions")
DEFAULT_GRAMMAR_LIMIT = 1_000_000


def load_domain(path: str | Path, *, grammar_limit: int = DEFAULT_GRAMMAR_LIMIT,
                overrides: Sequence[str] = ()) -> Domain:
    """Read, validate and type a domain file (and its grammar, if it names one).

    ``overrides`` are ``key.path=value`` strings (the CLI's ``--set``) applied to the YAML data
    before validation, e.g. ``events.0.probability=0``; the spec hash covers them.
    """
    path = Path(path)
    data, source = load_yaml(path)
    for override in overrides:
        apply_override(data, override)
    return _Builder(path, data, Reader(source), grammar_limit).build()


def apply_override(data: Any, override: str) -> None:
    """Set one ``key.path=value`` in raw YAML data (value read as YAML: numbers, lists, ...)."""
    where = f"--set {override}"
    key, sep, text = override.partition("=")
    parts = [p for p in key.strip().split(".") if p]
    if not sep or not parts:
        raise UsageError("expected KEY.PATH=VALUE", where=where, found=override,
                         expected="e.g. learning.episodes=500 or events.0.probability=0")
    try:
        value = parse_yaml(text, where, error=UsageError,  # bounded like every file
                           syntax="value is not valid YAML")[0]
    except UsageError as exc:  # a line:column inside a one-line value says nothing: drop it
        raise UsageError(exc.message, where=where, found=exc.found,
                         expected=exc.expected) from None
    node = data
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise UsageError("no such list item", where=where, found=part,
                                 expected=f"an index below {len(node)} at "
                                          f"{'.'.join(parts[:depth]) or 'top'}")
            if last:
                node[int(part)] = value
            node = node[int(part)]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            elif part not in node or node[part] is None:
                node[part] = {}
            node = node[part]
        else:
            raise UsageError("cannot descend into a plain value", where=where, found=part,
                             expected=f"a mapping or list at {'.'.join(parts[:depth])}")


class _Builder(SectionsPart, InitialStatesPart):
    """Builds one :class:`Domain`; each part of the file is read by one of its bases
    (:mod:`.load_values`, :mod:`.load_effects`, :mod:`.load_hierarchy`, :mod:`.load_sections`,
    :mod:`.load_initial`)."""

    def __init__(self, path: Path, data: Any, reader: Reader, grammar_limit: int) -> None:
        self.path = path
        if isinstance(data, dict):  # "x-..." keys hold YAML anchors for reuse, as in Compose files
            data = {k: v for k, v in data.items()
                    if not (isinstance(k, str) and k.startswith("x-"))}
        top = reader.mapping(data, (), allowed=TOP_KEYS, required=("name", "subtasks"),
                             what="a domain mapping")
        # sub-dialogue templates are expanded first; self.r then locates copied nodes in them
        self.top, self.r, self.instances = expand_templates(top, reader)
        self.grammar_limit = grammar_limit
        self.variables: dict[str, Variable] = {}
        self.maps: dict[str, dict[str, str]] = {}
        self.warnings: dict[str, None] = {}  # ordered, each once
        self.instance_of = {i.name: i.template for i in self.instances}

    # -- the whole domain ---------------------------------------------------------------------
    def build(self) -> Domain:
        top, r = self.top, self.r
        version = top.get("format", FORMAT_VERSION)
        if isinstance(version, bool) or version != FORMAT_VERSION:
            raise r.fail(("format",), "unsupported domain format", found=version,
                         expected=f"format: {FORMAT_VERSION}")
        name = r.file_name(top["name"], ("name",), what="a domain name")
        self.variables = self._variables(top.get("variables"))
        self.maps = self._maps(top.get("maps"))
        actions = self._actions(top.get("actions"))
        subtasks = self._subtasks(top.get("subtasks"), actions)
        learning, max_steps = self._learning(top.get("learning")), self._max_steps()
        grammar_path, initial = self._initial_states(subtasks)
        domain = Domain(
            name=name,
            description=r.text(top.get("description"), ("description",)) or "",
            source=str(self.path),
            spec_hash=self._hash(grammar_path),
            identity_hash=self._hash(grammar_path, leave_out=("play", "learning")),
            discount=r.number(top.get("discount", 0.95), ("discount",), low=0.0, high=1.0),
            variables=tuple(self.variables.values()),
            maps=tuple((k, tuple(v.items())) for k, v in self.maps.items()),
            actions=tuple(actions.values()),
            subtasks=subtasks,
            start=self._effects(top.get("start"), ("start",)),
            events=self._events(top.get("events"), subtasks),
            transitions=self._transitions(top.get("transitions"), subtasks),
            success=self._optional_condition(top.get("success"), ("success",)),
            max_steps=max_steps,
            learning=learning,
            grammar_path=str(grammar_path) if grammar_path else None,
            focus_variable=self._focus_variable(subtasks),
            focus_values=self._focus_values(subtasks),
            instances=self.instances,
            layout=self._layout(),
            models=self._models(),
            play=self._play(actions, subtasks),
            **self._unresponsive(),
            initial_states=initial,
            warnings=tuple(self.warnings),
        )
        for warning in self.warnings:  # one line each, on stderr: they do not stop the load
            print(f"warning: {warning}", file=sys.stderr)
        return domain

    def _layout(self) -> str:
        layout = self.top.get("layout", "state")
        if layout not in ("state", "conversation"):
            raise self.r.fail(("layout",), "unknown layout", found=layout,
                              expected="state (Table III) or conversation (Table V)")
        return layout

    def _unresponsive(self) -> dict:
        spec = self.r.mapping(self.top.get("unresponsive"), ("unresponsive",),
                              allowed=("when", "user", "act"), required=() if
                              self.top.get("unresponsive") is None else ("when",))
        if not spec:
            return {}
        return {"unresponsive": self._condition(spec["when"], ("unresponsive", "when")),
                "unresponsive_user": self.r.text(spec.get("user"), ("unresponsive", "user")),
                "unresponsive_act": self.r.text(spec.get("act"), ("unresponsive", "act"))}

    def _focus_variable(self, subtasks) -> str | None:
        raw = self.top.get("focus_variable")
        if raw is None:
            return None
        var = self._var(raw, ("focus_variable",))
        names = {s.name for s in subtasks}
        if not names & set(var.values) and self.top.get("focus_values") is None:
            raise self.r.fail(("focus_variable",), "none of the variable's values names a "
                              "subtask", found=var.name, expected=", ".join(sorted(names))
                              + " (or give the subtasks values with focus_values)")
        return var.name

    def _focus_values(self, subtasks) -> tuple[tuple[str, str], ...]:
        """``focus_values: {root: none}``: a subtask's own value of the focus variable."""
        raw = self.top.get("focus_values")
        if raw is None:
            return ()
        path = ("focus_values",)
        if "focus_variable" not in self.top:
            raise self.r.fail(path, "focus_values needs a focus_variable",
                              expected="a top-level 'focus_variable: name'")
        var = self.variables[self.top["focus_variable"]]
        table = self.r.mapping(raw, path, what="a mapping subtask: value")
        out: dict[str, str] = {}
        families, names = self._subtask_families(subtasks)
        for key, value in table.items():
            for name in self._resolve(key, path + (key,), families, names):
                out[name] = self._val(var, value, path + (key,))
        return tuple(out.items())

    def _hash(self, grammar_path: Path | None, leave_out: tuple[str, ...] = ("play",)) -> str:
        # `play:` changes no simulation, so editing it does not make policies stale; without
        # `learning:` too it is what a policy is, whatever ε, α and budget learnt it (--init)
        learnt = {k: v for k, v in self.top.items() if k not in leave_out}
        digest = hashlib.sha256(json.dumps(learnt, sort_keys=True, default=str).encode())
        if grammar_path is not None:
            digest.update(grammar_path.read_bytes())
        return digest.hexdigest()[:16]

    # -- learning and episodes ----------------------------------------------------------------
    def _learning(self, raw: Any) -> Learning:
        r = self.r
        path = ("learning",)
        spec = r.mapping(raw, path, allowed=("episodes", "alpha", "epsilon"))
        eps = r.mapping(spec.get("epsilon"), path + ("epsilon",), allowed=("start", "end", "decay"))
        default = Learning()
        return Learning(
            episodes=r.integer(spec.get("episodes", default.episodes), path + ("episodes",), low=1),
            alpha=r.number(spec.get("alpha", default.alpha), path + ("alpha",), low=0, high=1),
            epsilon_start=r.number(eps.get("start", default.epsilon_start),
                                   path + ("epsilon", "start"), low=0, high=1),
            epsilon_end=r.number(eps.get("end", default.epsilon_end), path + ("epsilon", "end"),
                                 low=0, high=1),
            epsilon_decay=r.number(eps.get("decay", default.epsilon_decay),
                                   path + ("epsilon", "decay"), low=0, high=1),
        )

    def _max_steps(self) -> int:
        spec = self.r.mapping(self.top.get("episode"), ("episode",), allowed=("max_steps",))
        return self.r.integer(spec.get("max_steps", 1000), ("episode", "max_steps"), low=1)



# re-exported: these lived here before the loader was split into its parts
_REEXPORTED = (DIRECTIONS, EFFECT_KINDS, _has_confidence_bins, _substitute, _ACT_NAME, _NAME)

__all__ = ["load_domain", "FlexHRLError", "SpecError", "FORMAT_VERSION"]
