"""Sub-dialogue templates: declare a subtask once, with parameters, and instantiate it often.

A template (top-level ``templates:``) holds a subtask and what belongs to it: its own variables,
actions, ``start`` effects, events and G rules.  An entry of ``subtasks`` of the form
``Name: {template: T, with: {P: value, ...}}`` is an *instance*: the template's pieces are copied
with every ``{P}`` replaced, in keys as well as in values, and merged into the domain before
anything else is checked.  The rest of the loader sees only the expanded domain.

Every copied node remembers where it came from, so an error inside a template names the
template's line and key path *and* the instance (:class:`ExpandedSource`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from .reader import Reader, suggest
from .yamlsource import KeyPath, SourceMap

TEMPLATE_KEYS = ("description", "parameters", "variables", "actions", "subtask", "start",
                 "events", "transitions")
INSTANCE_KEYS = ("template", "with")
MERGED_MAPPINGS = ("variables", "actions")  # names must not clash with the domain's own
MERGED_LISTS = ("start", "events", "transitions")  # appended after the domain's own, in order
IMPLICIT = "name"  # {name}: the instance's own subtask name
_PARAM = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Instance:
    """One instantiated template, as `info` and `validate` show it."""

    name: str                      # the subtask it became
    template: str
    binding: tuple[tuple[str, str], ...]
    variables: tuple[str, ...]     # names it added
    actions: tuple[str, ...]       # entries it added to `actions` (family bases unexpanded)
    events: int = 0
    transitions: int = 0


class ExpandedSource:
    """A :class:`SourceMap` for the expanded document: copied nodes point into their template."""

    def __init__(self, source: SourceMap, origins: dict[KeyPath, tuple[KeyPath, str]]) -> None:
        self.source = source
        self.file = source.file
        self.origins = origins

    def where(self, path: KeyPath) -> str:
        probe = tuple(path)
        while probe and probe not in self.origins:
            probe = probe[:-1]
        if not probe:
            return self.source.where(path)
        template_path, note = self.origins[probe]
        return f"{self.source.where(template_path + tuple(path[len(probe):]))} ({note})"


def expand_templates(top: dict, reader: Reader) -> tuple[dict, Reader, tuple[Instance, ...]]:
    """The document with every instance expanded, a reader that locates copied nodes, and the
    instances.  ``top`` is not changed.  Without ``templates`` nothing changes."""
    if top.get("templates") is None and not _has_instances(top):
        return {k: v for k, v in top.items() if k != "templates"}, reader, ()
    return _Expander(top, reader).run()


def _has_instances(top: dict) -> bool:
    subtasks = top.get("subtasks")
    return isinstance(subtasks, dict) and any(
        isinstance(s, dict) and "template" in s for s in subtasks.values())


class _Expander:
    def __init__(self, top: dict, reader: Reader) -> None:
        self.top, self.r = top, reader
        self.origins: dict[KeyPath, tuple[KeyPath, str]] = {}
        self.templates = reader.mapping(top.get("templates"), ("templates",),
                                        what="a mapping of template names")
        for name, spec in self.templates.items():
            self._check_template(name, spec)

    def run(self) -> tuple[dict, Reader, tuple[Instance, ...]]:
        r, top = self.r, self.top
        out = {k: v for k, v in top.items() if k != "templates"}
        merged = {key: dict(r.mapping(top.get(key), (key,))) for key in MERGED_MAPPINGS}
        lists = {key: list(r.sequence(top.get(key), (key,))) for key in MERGED_LISTS}
        owner: dict[tuple[str, str], str] = {}  # (section, name) -> instance that added it
        subtasks: dict[str, Any] = {}
        instances = []
        table = r.mapping(top.get("subtasks"), ("subtasks",), what="a mapping of subtask names")
        for name, spec in table.items():
            if not (isinstance(spec, dict) and "template" in spec):
                subtasks[name] = spec
                continue
            subtasks[name], instance = self._expand(name, spec, merged, lists, owner)
            instances.append(instance)
        out["subtasks"] = subtasks
        for key, value in merged.items():
            if value or key in top:
                out[key] = value
        for key, items in lists.items():
            if items or key in top:
                out[key] = items
        unused = [t for t in self.templates if t not in {i.template for i in instances}]
        if unused:
            raise r.fail(("templates", unused[0]), "template is never instantiated",
                         found=unused[0], expected="a subtask entry {template: "
                         f"{unused[0]}, with: {{...}}}}, or remove the template")
        return out, Reader(ExpandedSource(self.r.source, self.origins)), tuple(instances)

    def _expand(self, name: str, spec: dict, merged: dict[str, dict], lists: dict[str, list],
                owner: dict[tuple[str, str], str]) -> tuple[Any, Instance]:
        """One instance: its subtask, with its template's mappings and lists added in place."""
        r, ipath = self.r, ("subtasks", name)
        template, binding = self._instance(name, spec, ipath)
        tpath = ("templates", template)
        body = self.templates[template]
        note = (f"template '{template}', instance '{name}' at "
                f"{self.r.source.where(ipath)}")
        subtask = self._copy(body["subtask"], binding, tpath + ("subtask",), ipath, note)
        added: dict[str, list[str]] = {}
        for key in MERGED_MAPPINGS:
            for item, value in r.mapping(body.get(key), tpath + (key,)).items():
                new = self._key(item, binding, tpath + (key, item), note)
                if new in merged[key]:
                    first = owner.get((key, new))
                    raise r.fail(tpath + (key, item), f"template {key[:-1]} '{new}' is "
                                 "declared twice" + (f" (in instance '{first}' too)" if first
                                                     else " (the domain declares it too)"),
                                 found=f"{new} in instance '{name}'",
                                 expected="a template parameter in the name, e.g. ask-{S}")
                merged[key][new] = self._copy(value, binding, tpath + (key, item), (key, new),
                                              note)
                owner[(key, new)] = name
                added.setdefault(key, []).append(new)
        counts = {}
        for key in MERGED_LISTS:
            items = r.sequence(body.get(key), tpath + (key,))
            for i, item in enumerate(items):
                lists[key].append(self._copy(item, binding, tpath + (key, i),
                                             (key, len(lists[key])), note))
            counts[key] = len(items)
        return subtask, Instance(
            name=name, template=template,
            binding=tuple((k, _text(v)) for k, v in binding.items() if k != IMPLICIT),
            variables=tuple(added.get("variables", ())),
            actions=tuple(added.get("actions", ())),
            events=counts["events"], transitions=counts["transitions"])

    # -- checks -------------------------------------------------------------------------------
    def _check_template(self, name: Any, spec: Any) -> None:
        r, path = self.r, ("templates", name)
        if not isinstance(name, str) or not _PARAM.match(name.replace("-", "_")):
            raise r.fail(path, "invalid template name", found=name,
                         expected="letters, digits, '_' or '-', starting with a letter")
        spec = r.mapping(spec, path, allowed=TEMPLATE_KEYS, required=("parameters", "subtask"),
                         what="a template mapping")
        params = r.sequence(spec["parameters"], path + ("parameters",),
                            what="a list of parameter names")
        for i, p in enumerate(params):
            if not isinstance(p, str) or not _PARAM.match(p):
                raise r.fail(path + ("parameters", i), "invalid parameter name", found=p,
                             expected="letters, digits or '_', starting with a letter")
            if p == IMPLICIT:
                raise r.fail(path + ("parameters", i), f"'{IMPLICIT}' is given by every "
                             "instance (its subtask name)", found=p, expected="another name")
            if params.count(p) > 1:
                raise r.fail(path + ("parameters", i), "parameter listed twice", found=p)
        body = r.mapping(spec["subtask"], path + ("subtask",), what="a subtask mapping")
        for key in ("template", "parameters"):
            if key in body:
                raise r.fail(path + ("subtask", key), f"a template's subtask may not have "
                             f"'{key}'", found=key, expected="one subtask per instance")
        text = _placeholders(spec)
        for p in params:
            if "{" + p + "}" not in text:
                raise r.fail(path + ("parameters",), "parameter is never used", found=p,
                             expected=f"'{{{p}}}' somewhere in the template")

    def _instance(self, name: str, spec: dict, path: KeyPath) -> tuple[str, dict[str, Any]]:
        r = self.r
        spec = r.mapping(spec, path, allowed=INSTANCE_KEYS, required=("template",),
                         what="an instance {template: T, with: {...}}")
        template = spec["template"]
        if not isinstance(template, str) or template not in self.templates:
            raise r.fail(path + ("template",), "unknown template", found=template,
                         expected=suggest(str(template), list(self.templates)))
        given = r.mapping(spec.get("with"), path + ("with",),
                          what="a mapping parameter: value")
        params = list(self.templates[template]["parameters"])
        for key, value in given.items():
            if key not in params:
                raise r.fail(path + ("with", key), f"template '{template}' has no parameter "
                             f"'{key}'", found=key, expected=suggest(key, params))
            items = value if isinstance(value, list) else [value]
            for i, item in enumerate(items):
                if isinstance(item, (dict, list)) or item is None:
                    raise r.fail(path + ("with", key) + ((i,) if isinstance(value, list) else ()),
                                 "a parameter's value must be a value or a list of values",
                                 found=item, expected="text, a number, or [a, b, ...]")
        missing = [p for p in params if p not in given]
        if missing:
            raise r.fail(path + ("with",), f"instance of '{template}' does not give "
                         f"parameter '{missing[0]}'", expected="values for "
                         + ", ".join(params))
        return template, {IMPLICIT: name, **given}

    # -- copying ------------------------------------------------------------------------------
    def _copy(self, value: Any, binding: dict[str, Any], tpath: KeyPath, epath: KeyPath,
              note: str) -> Any:
        self.origins[epath] = (tpath, note)
        if isinstance(value, str):
            return substitute_text(value, binding, lambda: self.r.fail(
                tpath, "a list parameter must be a whole value", found=value,
                expected=f"\"{{P}}\" alone, not inside other text ({note})"))
        if isinstance(value, list):
            return [self._copy(v, binding, tpath + (i,), epath + (i,), note)
                    for i, v in enumerate(value)]
        if isinstance(value, dict):
            out = {}
            for k, v in value.items():
                new = self._key(k, binding, tpath + (k,), note)
                out[new] = self._copy(v, binding, tpath + (k,), epath + (new,), note)
            return out
        return value

    def _key(self, key: Any, binding: dict[str, Any], tpath: KeyPath, note: str) -> Any:
        if not isinstance(key, str):
            return key
        new = substitute_text(key, binding, lambda: self.r.fail(
            tpath, "a list parameter cannot be part of a key", found=key,
            expected=f"a parameter with a single value ({note})"))
        if not isinstance(new, str):
            new = _text(new)
        return new


def substitute_text(text: str, binding: dict[str, Any], list_error=None) -> Any:
    """``text`` with each ``{P}`` replaced by its value.

    A text that is exactly ``{P}`` becomes P's value itself (a number stays a number, a list a
    list); inside other text a value is spelled as text, and a list is an error (``list_error()``
    returns the exception to raise).
    """
    for key, val in binding.items():
        mark = "{" + key + "}"
        if mark not in text:
            continue
        if text == mark:
            return val
        if isinstance(val, list):
            if list_error is None:
                raise ValueError(f"list parameter {key} inside text")
            raise list_error()
        text = text.replace(mark, _text(val))
    return text


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return str(value)


def _placeholders(value: Any) -> str:
    """Every string (keys included) of ``value``, joined: to find unused parameters."""
    if isinstance(value, str):
        return value
    if isinstance(value, list):
        return "\n".join(_placeholders(v) for v in value)
    if isinstance(value, dict):
        return "\n".join(f"{k}\n{_placeholders(v)}" for k, v in value.items())
    return ""
