"""Load a domain YAML file into a validated :class:`~flexhrl_cli.domain.model.Domain`.

Everything is checked here, once: names, values, conditions, the hierarchy, the grammar and its
expansion.  Each failure is a :class:`SpecError` naming ``file:line key.path``.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
import sys
from pathlib import Path
from typing import Any, Sequence


from ..errors import FlexHRLError, SpecError, UsageError
from .conditions import TRUE, Condition, Lookup, VarRef, parse_condition
from .model import (Action, BetaEffect, ChooseEffect, CopyEffect, Domain, Effect, Event, Learning,
                    ModelsSpec, MoveEffect, PlayReply, PlaySlot, PlaySpec, QSpec, RewardRule,
                    Rewards, SetEffect, Subtask, TransitionRule, UniformEffect, Variable)
from .reader import Reader, suggest
from ..readers import parse_yaml
from .templates import expand_templates, substitute_text
from .yamlsource import KeyPath, load_yaml

FORMAT_VERSION = 1
TOP_KEYS = ("format", "name", "description", "discount", "grammar", "root", "focus_variable",
            "focus_values", "unresponsive", "layout", "models", "play", "templates", "variables",
            "maps", "start", "success", "episode", "learning", "actions", "subtasks", "events",
            "transitions")
EFFECT_KINDS = ("set", "copy", "choose", "uniform", "move", "beta")
DIRECTIONS = ("north", "south", "east", "west")
DEFAULT_GRAMMAR_LIMIT = 1_000_000
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")
# actions and subtasks may be named as speech acts with parameters: Feedback(IncorrectAnswer)
_ACT_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-+=(),.]*$")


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
                                 expected=f"an index below {len(node)} at {'.'.join(parts[:depth]) or 'top'}")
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


class _Builder:
    def __init__(self, path: Path, data: Any, reader: Reader, grammar_limit: int) -> None:
        self.path = path
        if isinstance(data, dict):  # "x-..." keys hold YAML anchors for reuse, as in Compose files
            data = {k: v for k, v in data.items() if not (isinstance(k, str) and k.startswith("x-"))}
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

    def _models(self) -> ModelsSpec | None:
        raw = self.top.get("models")
        if raw is None:
            return None
        r, path = self.r, ("models",)
        spec = r.mapping(raw, path, required=("corpus", "output"), allowed=(
            "corpus", "output", "user", "transitions", "subtask_transitions", "recognition",
            "structure", "logged", "world"))
        parts = {}
        world = spec.get("world", "learnt")
        if world not in ("learnt", "declared"):
            raise r.fail(path + ("world",), "unknown default world", found=world,
                         expected="learnt (the fitted models) or declared (the YAML's own)")
        user = spec.get("user", "context")
        if user not in ("context", "bigram", "corpus", "declared"):
            raise r.fail(path + ("user",), "unknown user model", found=user,
                         expected="context (with memory), bigram (the paper's) or declared")
        parts["user"] = user != "declared"
        user_model = "bigram" if user == "bigram" else "context"
        for key in ("transitions", "subtask_transitions"):
            value = spec.get(key, "corpus")
            if value not in ("corpus", "declared"):
                raise r.fail(path + (key,), "unknown source", found=value,
                             expected="corpus (fitted) or declared (the YAML's own)")
            parts[key] = value == "corpus"
        logged = []
        for i, item in enumerate(r.sequence(spec.get("logged", []), path + ("logged",))):
            var = self._var(item, path + ("logged", i))
            if not var.hidden:
                raise r.fail(path + ("logged", i), "only hidden variables are logged",
                             found=var.name, expected="a hidden variable (observed ones are "
                                                      "always in the corpus)")
            logged.append(var.name)
        base = self.path.parent
        rec = r.mapping(spec.get("recognition"), path + ("recognition",),
                        allowed=("error_rate", "confidence", "good", "bad", "families"))
        error_rate = r.number(rec.get("error_rate", 0.2), path + ("recognition", "error_rate"),
                              low=0.0, high=1.0)
        families = []
        fpath = path + ("recognition", "families")
        for i, item in enumerate(r.sequence(rec.get("families", []), fpath)):
            rate = error_rate
            if isinstance(item, dict):
                item = r.mapping(item, fpath + (i,), required=("acts",),
                                 allowed=("acts", "error_rate"))
                rate = r.number(item.get("error_rate", error_rate), fpath + (i, "error_rate"),
                                low=0.0, high=1.0)
                acts_raw, apath = item["acts"], fpath + (i, "acts")
            else:
                acts_raw, apath = item, fpath + (i,)
            acts = tuple(r.name(a, apath + (j,), what="a user act")
                         for j, a in enumerate(r.sequence(acts_raw, apath)))
            if not acts or len(set(acts)) != len(acts):
                raise r.fail(apath, "a family lists each of its acts once", found=list(acts),
                             expected="one or more distinct user acts")
            for other, _ in families:
                shared = set(acts) & set(other)
                if shared:
                    raise r.fail(apath, "an act belongs to one family only",
                                 found=sorted(shared)[0], expected="disjoint families")
            families.append((acts, rate))
        confidence = None
        if "confidence" in rec:
            cpath = path + ("recognition", "confidence")
            var = self._var(rec["confidence"], cpath)
            numeric = len(var.confidence_bins()) + var.values.count("null") == len(var.values)
            if var.bins is not None or not numeric or not _has_confidence_bins(var):
                raise r.fail(cpath, "fitted recognition needs numeric confidence values",
                             found=var.name, expected="values null, 0.1, ..., 1.0 (declared bins "
                             "work with beta effects only)")
            confidence = var.name
        beta = {}
        for key, default in (("good", (6, 2)), ("bad", (2, 6))):
            pair = rec.get(key, list(default))
            if (not isinstance(pair, list) or len(pair) != 2 or not all(
                    isinstance(x, int) and not isinstance(x, bool) and x >= 1 for x in pair)):
                raise r.fail(path + ("recognition", key), "expected [alpha, beta]", found=pair,
                             expected="two whole numbers such as [6, 2]")
            beta[key] = (pair[0], pair[1])
        st = r.mapping(spec.get("structure"), path + ("structure",),
                       allowed=("max_indegree", "equivalent_sample_size"))
        return ModelsSpec(
            corpus=str((base / r.name(spec["corpus"], path + ("corpus",))).resolve()),
            output=str((base / r.name(spec["output"], path + ("output",))).resolve()),
            error_rate=error_rate, user_model=user_model, logged=tuple(logged),
            families=tuple(families), world=world,
            confidence=confidence, good=beta["good"], bad=beta["bad"],
            max_indegree=r.integer(st.get("max_indegree", 3), path + ("structure", "max_indegree"),
                                   low=1),
            equivalent_sample_size=r.number(st.get("equivalent_sample_size", 5.0),
                                            path + ("structure", "equivalent_sample_size"),
                                            low=1e-9),
            **parts)

    def _play(self, actions, subtasks) -> PlaySpec | None:
        """The `play:` section (docs/domain-spec.md, "play"); its meaning is dialogue/'s."""
        raw = self.top.get("play")
        if raw is None:
            return None
        r, path = self.r, ("play",)
        spec = r.mapping(raw, path, allowed=(
            "templates", "utterances", "questions", "answer_variable", "returning_user",
            "speaker", "acts", "repeat_limit", "reveal", "confidence", "slots", "replies",
            "interject"))
        files = {}
        for key in ("templates", "utterances", "questions"):
            if key in spec:
                name = r.name(spec[key], path + (key,), what="a path relative to the domain")
                files[key] = str((self.path.parent / name).resolve())
        answer = None
        if "answer_variable" in spec:
            answer = self._var(spec["answer_variable"], path + ("answer_variable",)).name
        known = r.mapping(spec.get("returning_user"), path + ("returning_user",),
                          what="a mapping variable: value")
        returning = tuple((self._var(k, path + ("returning_user", k)).name,
                           self._val(self.variables[k], v, path + ("returning_user", k)))
                          for k, v in known.items())
        acts = tuple((role, tuple(r.name(a, path + ("acts", role, i), what="a dialogue act")
                                  for i, a in enumerate(r.sequence(v, path + ("acts", role)))))
                     for role, v in r.mapping(spec.get("acts"), path + ("acts",)).items())
        limit = None if spec.get("repeat_limit") is None else r.integer(
            spec["repeat_limit"], path + ("repeat_limit",), low=1)
        reveal = None
        if spec.get("reveal") is not None:
            rv = r.mapping(spec["reveal"], path + ("reveal",), allowed=("action", "after"),
                           required=("action", "after"))
            reveal = (self._action_ref(rv["action"], path + ("reveal", "action"), actions),
                      r.integer(rv["after"], path + ("reveal", "after"), low=1))
        confidence = None
        if spec.get("confidence") is not None:
            cf = r.mapping(spec["confidence"], path + ("confidence",),
                           allowed=("variable", "levels"), required=("variable", "levels"))
            var = self._var(cf["variable"], path + ("confidence", "variable"))
            levels = r.mapping(cf["levels"], path + ("confidence", "levels"),
                               what="a mapping value: lowest confidence")
            confidence = (var.name, tuple(
                (self._val(var, k, path + ("confidence", "levels", k)),
                 r.number(v, path + ("confidence", "levels", k), low=0.0, high=1.0))
                for k, v in levels.items()))
        slots = []
        for name, sl in r.mapping(spec.get("slots"), path + ("slots",)).items():
            at = path + ("slots", name)
            sl = r.mapping(sl, at, allowed=("variables", "words"), required=("variables", "words"))
            variables = tuple(self._var(v, at + ("variables", i)).name
                              for i, v in enumerate(r.sequence(sl["variables"], at + ("variables",))))
            words = []
            for value, ws in r.mapping(sl["words"], at + ("words",)).items():
                for v in variables:
                    self._val(self.variables[v], value, at + ("words", value))
                words.append((value, tuple(r.name(w, at + ("words", value, i), what="a word")
                                           for i, w in enumerate(r.sequence(ws, at + ("words", value))))))
            slots.append(PlaySlot(name, tuple(words), variables))
        slot_names = {s.name for s in slots}
        replies = tuple((self._action_ref(a, path + ("replies", a), actions),
                         self._play_replies(v, path + ("replies", a), slot_names, False))
                        for a, v in r.mapping(spec.get("replies"), path + ("replies",)).items())
        inter = r.mapping(spec.get("interject"), path + ("interject",),
                          allowed=("subtasks", "acts"))
        where = self._subtask_refs(inter.get("subtasks"), path + ("interject", "subtasks"),
                                   subtasks) or ()
        interjections = self._play_replies(inter.get("acts"), path + ("interject", "acts"),
                                           slot_names, True)
        return PlaySpec(answer_variable=answer, returning_user=returning,
                        speaker=r.name(spec.get("speaker", "robot"), path + ("speaker",)),
                        acts=acts, repeat_limit=limit, reveal=reveal, confidence=confidence,
                        slots=tuple(slots), replies=replies, interject_subtasks=where,
                        interjections=interjections, **files)

    def _action_ref(self, name: Any, path: KeyPath, actions) -> str:
        if name not in actions:
            raise self.r.fail(path, "unknown action", found=name,
                              expected=suggest(str(name), list(actions)))
        return name

    def _play_replies(self, raw: Any, path: KeyPath, slots: set[str],
                      events: bool) -> tuple[PlayReply, ...]:
        """``{act: {Var: value, ...}}`` (or, for interjections, ``{act: {event, set}}``)."""
        r, out = self.r, []
        names = [str(e.get("name")) for e in (self.top.get("events") or [])
                 if isinstance(e, dict)]
        for act, body in r.mapping(raw, path).items():
            at, event = path + (act,), None
            body = r.mapping(body, at)
            if events:
                body = r.mapping(body, at, allowed=("event", "set"), required=("event",))
                event = body["event"]
                if event not in names:
                    raise r.fail(at + ("event",), "unknown event", found=event,
                                 expected=suggest(str(event), names))
                body = r.mapping(body.get("set"), at + ("set",))
                at = at + ("set",)
            assign = []
            for var, value in body.items():
                v = self._var(var, at + (var,))
                text = r.value(value, at + (var,))
                ref = re.fullmatch(r"!?\{(\w+)\}", text)
                if ref is None:
                    self._val(v, text, at + (var,))
                elif ref.group(1) not in slots and ref.group(1) not in self.variables:
                    raise r.fail(at + (var,), "unknown slot or variable", found=text,
                                 expected="{slot}, {Variable} or !{Variable}")
                assign.append((v.name, text))
            out.append(PlayReply(act, tuple(assign), event))
        return tuple(out)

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

    # -- variables and maps -------------------------------------------------------------------
    def _variables(self, raw: Any) -> dict[str, Variable]:
        r = self.r
        table = r.mapping(raw, ("variables",), what="a mapping of variable names")
        if not table:
            raise r.fail(("variables",), "a domain needs at least one variable",
                         expected="variables: {name: [value, ...]}")
        out: dict[str, Variable] = {}
        for name, spec in table.items():
            path = ("variables", name)
            self._check_name(name, path)
            out[name] = self._variable(name, spec, path)
        return out

    def _variable(self, name: str, spec: Any, path: KeyPath) -> Variable:
        r = self.r
        if isinstance(spec, list):
            spec = {"values": spec}
        spec = r.mapping(spec, path, allowed=("values", "grid", "hidden", "default", "bins"),
                         what="a list of values or a mapping with 'values' or 'grid'")
        hidden = spec.get("hidden", False)
        if not isinstance(hidden, bool):
            raise r.fail(path + ("hidden",), "expected true or false", found=hidden)
        if ("grid" in spec) == ("values" in spec):
            raise r.fail(path, "a variable needs exactly one of 'values' or 'grid'",
                         expected="values: [a, b] or grid: {width: W, height: H}")
        if "grid" in spec:
            grid = r.mapping(spec["grid"], path + ("grid",), allowed=("width", "height"),
                             required=("width", "height"))
            width = r.integer(grid["width"], path + ("grid", "width"), low=1)
            height = r.integer(grid["height"], path + ("grid", "height"), low=1)
            width, height = r.grid(width, height, path + ("grid",))
            values = tuple(f"{x},{y}" for x in range(width) for y in range(height))
            if "bins" in spec:
                raise r.fail(path + ("bins",), "a grid variable cannot hold confidence bins",
                             expected="bins on a variable with 'values'")
            return Variable(name, values, hidden, (width, height),
                            self._default(spec, values, path))
        items = r.sequence(spec["values"], path + ("values",))
        values = tuple(r.value(v, path + ("values", i)) for i, v in enumerate(items))
        if not values:
            raise r.fail(path + ("values",), "a variable needs at least one value",
                         expected="a non-empty list")
        if len(set(values)) != len(values):
            dup = next(v for v in values if values.count(v) > 1)
            raise r.fail(path + ("values",), "duplicate value", found=dup,
                         expected="each value once")
        return Variable(name, values, hidden, None, self._default(spec, values, path),
                        self._bins(spec.get("bins"), values, path + ("bins",)))

    def _bins(self, raw: Any, values: tuple[str, ...], path: KeyPath):
        """``bins: {low: 0.4, medium: 0.7, high: 1.0}``: confidence bins of an ordered variable."""
        if raw is None:
            return None
        r = self.r
        table = r.mapping(raw, path, what="a mapping value: upper edge")
        if not table:
            raise r.fail(path, "bins must not be empty", expected="value: upper edge, ...")
        out, last, order = [], 0.0, -1
        for key, edge in table.items():
            value = r.value(key, path + (key,))
            if value not in values:
                raise r.fail(path + (key,), "a bin must be one of the variable's values",
                             found=value, expected=suggest(value, list(values)))
            if values.index(value) < order:
                raise r.fail(path + (key,), "bins must follow the order of the values",
                             found=value, expected="the values in their declared order")
            order = values.index(value)
            x = r.number(edge, path + (key,), low=0.0, high=1.0)
            if x <= last:
                raise r.fail(path + (key,), "bin edges must increase and be above 0",
                             found=edge, expected=f"an upper edge above {last:g}")
            out.append((value, x))
            last = x
        if last != 1.0:
            raise r.fail(path, "the last bin must end at 1.0", found=last,
                         expected="an upper edge of 1.0 for the highest value")
        return tuple(out)

    def _default(self, spec: dict, values: tuple[str, ...], path: KeyPath) -> str | None:
        if "default" not in spec:
            return None
        value = self.r.value(spec["default"], path + ("default",))
        if value not in values:
            raise self.r.fail(path + ("default",), "default is not one of the values",
                              found=value, expected=suggest(value, list(values)))
        return value

    def _maps(self, raw: Any) -> dict[str, dict[str, str]]:
        r = self.r
        out = {}
        for name, table in r.mapping(raw, ("maps",)).items():
            self._check_name(name, ("maps", name))
            if name in self.variables:
                raise r.fail(("maps", name), "a map may not share a variable's name", found=name)
            table = r.mapping(table, ("maps", name), what="a mapping of key: value")
            out[name] = {r.value(k, ("maps", name)): r.value(v, ("maps", name, k))
                         for k, v in table.items()}
        return out

    # -- conditions and effects ---------------------------------------------------------------
    def _condition(self, raw: Any, path: KeyPath) -> Condition:
        return parse_condition(raw, where=self.r.source.where(path),
                               variables={k: v.values for k, v in self.variables.items()},
                               maps=self.maps, warn=lambda text: self.warnings.setdefault(text))

    def _optional_condition(self, raw: Any, path: KeyPath) -> Condition | None:
        return None if raw is None else self._condition(raw, path)

    def _var(self, name: Any, path: KeyPath) -> Variable:
        if not isinstance(name, str) or name not in self.variables:
            raise self.r.fail(path, "unknown variable", found=name,
                              expected=suggest(str(name), list(self.variables)))
        return self.variables[name]

    def _val(self, var: Variable, raw: Any, path: KeyPath) -> str:
        value = self.r.value(raw, path)
        if value not in var.values:
            raise self.r.fail(path, f"unknown value for variable '{var.name}'", found=value,
                              expected=suggest(value, list(var.values)))
        return value

    def _effects(self, raw: Any, path: KeyPath) -> tuple[Effect, ...]:
        items = self.r.sequence(raw, path, what="a list of effects")
        return tuple(self._effect(item, path + (i,)) for i, item in enumerate(items))

    def _effect(self, raw: Any, path: KeyPath) -> Effect:
        r = self.r
        spec = r.mapping(raw, path, allowed=EFFECT_KINDS + ("when", "user", "act", "p", "otherwise",
                                                             "among"), what="an effect mapping")
        kinds = [k for k in EFFECT_KINDS if k in spec]
        if len(kinds) != 1:
            raise r.fail(path, "an effect needs exactly one kind", found=", ".join(kinds) or None,
                         expected="one of " + ", ".join(EFFECT_KINDS))
        kind = kinds[0]
        common = {"when": self._condition(spec["when"], path + ("when",)) if "when" in spec
                  else TRUE, "user": r.text(spec.get("user"), path + ("user",)),
                  "act": r.text(spec.get("act"), path + ("act",))}
        body = r.mapping(spec[kind], path + (kind,), what=f"a mapping under '{kind}'")
        if not body:
            raise r.fail(path + (kind,), f"'{kind}' needs at least one variable")
        kpath = path + (kind,)
        if kind in ("copy", "choose", "move", "beta") and len(body) != 1:
            raise r.fail(kpath, f"'{kind}' takes exactly one variable", found=len(body))
        for key, kinds in (("p", ("copy", "move")), ("otherwise", ("copy", "move")),
                           ("among", ("copy",))):
            if key in spec and kind not in kinds:
                raise r.fail(path + (key,), f"'{key}' only applies to {' and '.join(kinds)} "
                             "effects")
        if kind == "set":
            pairs = tuple((self._var(k, kpath + (k,)).name,
                           self._val(self.variables[k], v, kpath + (k,))) for k, v in body.items())
            return SetEffect(pairs, **common)
        if kind == "uniform":
            return UniformEffect(tuple(self._uniform(k, v, kpath + (k,))
                                       for k, v in body.items()), **common)
        target, value = next(iter(body.items()))
        var = self._var(target, kpath + (target,))
        if kind == "choose":
            return ChooseEffect(var.name, self._distribution(var, value, kpath + (target,)),
                                **common)
        if kind == "beta":
            return self._beta(var, value, kpath + (target,), common)
        p = r.number(spec.get("p", 1.0), path + ("p",), low=0.0, high=1.0)
        otherwise = spec.get("otherwise", "other" if kind == "copy" else "neighbour")
        wanted = "other" if kind == "copy" else "neighbour"
        if otherwise != wanted:
            raise r.fail(path + ("otherwise",), f"unknown 'otherwise' for {kind}",
                         found=otherwise, expected=f"'{wanted}'")
        if kind == "move":
            if var.grid is None:
                raise r.fail(kpath + (target,), "'move' needs a grid variable", found=var.name,
                             expected="a variable declared with grid: {width, height}")
            if value not in DIRECTIONS:
                raise r.fail(kpath + (target,), "unknown direction", found=value,
                             expected=suggest(str(value), list(DIRECTIONS)))
            return MoveEffect(var.name, value, p, **common)
        source = self._source(value, kpath + (target,))
        among = None
        if "among" in spec:
            among = tuple(self._val(var, v, path + ("among", i))
                          for i, v in enumerate(r.sequence(spec["among"], path + ("among",))))
        return CopyEffect(var.name, source, p, among, **common)

    def _beta(self, var: Variable, raw: Any, path: KeyPath, common: dict) -> BetaEffect:
        params = self.r.sequence(raw, path, what="[alpha, beta]")
        if len(params) != 2 or not all(isinstance(p, int) and not isinstance(p, bool) and p >= 1
                                       for p in params):
            raise self.r.fail(path, "beta takes two whole numbers", found=raw,
                              expected="[alpha, beta] such as [6, 2]")
        if not _has_confidence_bins(var):
            raise self.r.fail(path, "beta needs confidence bins", found=var.name, expected=(
                "numeric values increasing in (0, 1] up to 1.0 (0.1, ..., 1.0), or an ordered "
                "variable with bins: {low: 0.4, medium: 0.7, high: 1.0}"))
        return BetaEffect(var.name, params[0], params[1], **common)

    def _source(self, raw: Any, path: KeyPath) -> VarRef | Lookup:
        text = self.r.name(raw, path, what="a variable or map[variable] to copy from")
        match = re.fullmatch(r"\s*([A-Za-z_][\w\-]*)\s*\[\s*([A-Za-z_][\w\-]*)\s*\]\s*", text)
        if match:
            mname, key = match.groups()
            if mname not in self.maps:
                raise self.r.fail(path, "unknown map", found=mname,
                                  expected=suggest(mname, list(self.maps)))
            if key not in self.variables:
                raise self.r.fail(path, "a copy from a map needs a variable as its key",
                                  found=key, expected=suggest(key, list(self.variables)))
            return Lookup(mname, VarRef(key))
        return VarRef(self._var(text.strip(), path).name)

    def _uniform(self, name: str, raw: Any, path: KeyPath) -> tuple[str, tuple[str, ...]]:
        var = self._var(name, path)
        if raw == "all":
            return var.name, var.values
        items = self.r.sequence(raw, path, what="'all' or a list of values")
        if not items:
            raise self.r.fail(path, "uniform needs at least one value",
                              expected="'all' or a non-empty list")
        return var.name, tuple(self._val(var, v, path + (i,)) for i, v in enumerate(items))

    def _distribution(self, var: Variable, raw: Any, path: KeyPath):
        table = self.r.mapping(raw, path, what="a mapping value: probability")
        pairs = tuple((self._val(var, k, path + (k,)),
                       self.r.number(p, path + (k,), low=0.0, high=1.0)) for k, p in table.items())
        total = sum(p for _, p in pairs)
        if abs(total - 1.0) > 1e-6:
            raise self.r.fail(path, "probabilities must sum to 1", found=round(total, 6),
                              expected="a total of 1.0")
        return pairs

    # -- actions ------------------------------------------------------------------------------
    def _actions(self, raw: Any) -> dict[str, Action]:
        r = self.r
        table = r.mapping(raw, ("actions",), what="a mapping of action names")
        out: dict[str, Action] = {}
        self.action_families: dict[str, list[str]] = {}
        for base, spec in table.items():
            for name, member, path in self._members(base, spec, ("actions", base)):
                if name != base:
                    self.action_families.setdefault(base, []).append(name)
                spec_m = r.mapping(member, path, allowed=("say", "precondition", "effects"),
                                   what="an action mapping")
                if name in out or name in self.variables:
                    raise r.fail(path, "duplicate name", found=name, expected="a unique name")
                out[name] = Action(
                    name=name,
                    precondition=self._condition(spec_m["precondition"], path + ("precondition",))
                    if "precondition" in spec_m else TRUE,
                    effects=self._effects(spec_m.get("effects"), path + ("effects",)),
                    say=r.text(spec_m.get("say"), path + ("say",)),
                )
        return out

    def _members(self, base: str, spec: Any, path: KeyPath):
        """Expand a parameterised family (``parameters: {L: [R, G]}``) into its members.

        Members are named ``base(v1,v2)``, or ``Act(X,v1)`` when the base already ends in ``)``.
        """
        self._check_name(base, path, act=True)
        if not isinstance(spec, dict) or "parameters" not in spec:
            yield base, spec, path
            return
        params = self.r.mapping(spec["parameters"], path + ("parameters",),
                                what="a mapping of parameter: [values]")
        if not params:
            raise self.r.fail(path + ("parameters",), "parameters must not be empty")
        names = list(params)
        for name in names:
            if name in self.variables:
                raise self.r.fail(path + ("parameters", name),
                                  "a parameter may not share a variable's name", found=name)
        choices = [[self.r.value(v, path + ("parameters", n, i))
                    for i, v in enumerate(self.r.sequence(params[n], path + ("parameters", n)))]
                   for n in names]
        for n, options in zip(names, choices):
            if not options:
                raise self.r.fail(path + ("parameters", n), "a parameter needs at least one value")
        body = {k: v for k, v in spec.items() if k != "parameters"}
        for combo in itertools.product(*choices):
            binding = dict(zip(names, combo))
            if not combo:
                continue
            member = (f"{base[:-1]},{','.join(combo)})" if base.endswith(")")
                      else f"{base}({','.join(combo)})")
            yield member, _substitute(body, binding), path

    # -- subtasks -----------------------------------------------------------------------------
    def _subtasks(self, raw: Any, actions: dict[str, Action]) -> tuple[Subtask, ...]:
        r = self.r
        table = r.mapping(raw, ("subtasks",), what="a mapping of subtask names")
        if not table:
            raise r.fail(("subtasks",), "a domain needs at least one subtask")
        raw_members: list[tuple[str, str, dict, KeyPath]] = []
        for base, spec in table.items():
            for name, member, path in self._members(base, spec, ("subtasks", base)):
                member = r.mapping(member, path, what="a subtask mapping", allowed=(
                    "variables", "actions", "precondition", "goal", "terminal", "rewards", "q",
                    "initial_states"), required=("variables", "actions"))
                if name in actions or name in self.variables or name in (m[0] for m in raw_members):
                    raise r.fail(path, "duplicate name", found=name, expected="a unique name")
                raw_members.append((name, base, member, path))
        families = {k: list(v) for k, v in self.action_families.items()}
        for name, base, _, _ in raw_members:
            if name != base:
                families.setdefault(base, []).append(name)
        known = list(actions) + [m[0] for m in raw_members]
        subtasks = [self._subtask(name, base, spec, path, actions, families, known)
                    for name, base, spec, path in raw_members]
        root_name = self.top.get("root", subtasks[0].name)
        if root_name not in [s.name for s in subtasks]:
            raise r.fail(("root",), "unknown root subtask", found=root_name,
                         expected=suggest(str(root_name), [s.name for s in subtasks]))
        subtasks.sort(key=lambda s: s.name != root_name)
        self._check_hierarchy(subtasks, {m[0]: m[3] for m in raw_members})
        return tuple(subtasks)

    def _subtask(self, name, base, spec, path, actions, families, known) -> Subtask:
        r = self.r
        variables = []
        for i, v in enumerate(r.sequence(spec["variables"], path + ("variables",))):
            var = self._var(v, path + ("variables", i))
            if var.hidden:
                raise r.fail(path + ("variables", i), "a hidden variable cannot be part of a "
                             "subtask's state", found=var.name, expected="an observed variable")
            if var.name in variables:
                raise r.fail(path + ("variables", i), "variable listed twice", found=var.name)
            variables.append(var.name)
        refs = []
        for i, a in enumerate(r.sequence(spec["actions"], path + ("actions",))):
            refs.extend(self._resolve(a, path + ("actions", i), families, known))
        if not refs:
            raise r.fail(path + ("actions",), "a subtask needs at least one action")
        if len(set(refs)) != len(refs):
            raise r.fail(path + ("actions",), "action listed twice",
                         found=next(a for a in refs if refs.count(a) > 1))
        goal = self._optional_condition(spec.get("goal"), path + ("goal",))
        terminal = self._optional_condition(spec.get("terminal"), path + ("terminal",))
        initial, select = spec.get("initial_states"), ()
        if isinstance(initial, dict):
            ipath = path + ("initial_states",)
            table = r.mapping(initial, ipath, allowed=("symbol", "select"), required=("symbol",))
            chosen = r.mapping(table.get("select"), ipath + ("select",),
                               what="a mapping variable: value")
            select = tuple((self._var(k, ipath + ("select", k)).name,
                            self._val(self.variables[k], v, ipath + ("select", k)))
                           for k, v in chosen.items())
            initial = table["symbol"]
        if initial is not None:
            initial = r.name(initial, path + ("initial_states",), what="a grammar symbol like $root")
            if "grammar" not in self.top:
                raise r.fail(path + ("initial_states",), "initial_states needs a grammar file",
                             expected="a top-level 'grammar: path/to/file.cfg'")
        return Subtask(
            name=name, variables=tuple(variables), actions=tuple(refs),
            q=self._qspec(spec.get("q", "linear"), path + ("q",), variables),
            precondition=self._condition(spec["precondition"], path + ("precondition",))
            if "precondition" in spec else TRUE,
            goal=goal, terminal=terminal,
            rewards=self._rewards(spec.get("rewards"), path + ("rewards",), known),
            initial_symbol=initial, initial_select=select,
            family=base if name != base else None,
            template=self.instance_of.get(name),
        )

    def _resolve(self, raw: Any, path: KeyPath, families: dict[str, list[str]],
                 known: list[str]) -> list[str]:
        text = self.r.name(raw, path, what="an action or subtask name")
        match = re.fullmatch(r"(.+)\(\*\)", text)
        if match and match.group(1) in families:
            return list(families[match.group(1)])
        if match:
            raise self.r.fail(path, "unknown family", found=text, expected=suggest(
                match.group(1), list(families)) if families else "a parameterised action or subtask")
        if text in known:
            return [text]
        members = [k for k in known if k.startswith(text + "(")]
        if members:
            raise self.r.fail(path, f"'{text}' is a family", found=text,
                              expected=f"'{text}(*)' for all of it, or one of " + ", ".join(members))
        raise self.r.fail(path, "unknown action or subtask", found=text,
                          expected=suggest(text, known))

    def _qspec(self, raw: Any, path: KeyPath, variables: list[str]) -> QSpec:
        if raw == "tabular":
            return QSpec("tabular", (tuple(variables),), bias=False)
        if raw == "linear":
            return QSpec("linear", tuple((v,) for v in variables), bias=True)
        spec = self.r.mapping(raw, path, allowed=("features",),
                              what="'linear', 'tabular' or {features: [[var, ...], ...]}")
        templates = []
        for i, t in enumerate(self.r.sequence(spec.get("features"), path + ("features",))):
            group = [t] if isinstance(t, str) else self.r.sequence(t, path + ("features", i))
            for v in group:
                if v not in variables:
                    raise self.r.fail(path + ("features", i), "feature variable is not one of "
                                      "the subtask's variables", found=v,
                                      expected=", ".join(variables))
            templates.append(tuple(group))
        if not templates:
            raise self.r.fail(path + ("features",), "at least one feature template is needed")
        return QSpec("linear", tuple(templates), bias=True)

    def _rewards(self, raw: Any, path: KeyPath, known: list[str]) -> Rewards:
        r = self.r
        spec = r.mapping(raw, path, allowed=("step", "turn", "same_state", "goal", "terminal",
                                             "rules"))
        rules = []
        for i, item in enumerate(r.sequence(spec.get("rules"), path + ("rules",))):
            ipath = path + ("rules", i)
            item = r.mapping(item, ipath, allowed=("when", "value", "actions"),
                             required=("when", "value"))
            acts = None
            if "actions" in item:
                acts = tuple(r.name(a, ipath + ("actions", j))
                             for j, a in enumerate(r.sequence(item["actions"], ipath + ("actions",))))
                for j, a in enumerate(acts):
                    if a not in known:
                        raise r.fail(ipath + ("actions", j), "unknown action", found=a,
                                     expected=suggest(a, known))
            rules.append(RewardRule(self._condition(item["when"], ipath + ("when",)),
                                    r.number(item["value"], ipath + ("value",)), acts))
        return Rewards(
            step=r.number(spec.get("step", 0.0), path + ("step",)),
            turn=r.number(spec.get("turn", 0.0), path + ("turn",)),
            same_state=r.number(spec.get("same_state", 0.0), path + ("same_state",)),
            goal=r.number(spec.get("goal", 0.0), path + ("goal",)),
            terminal=r.number(spec.get("terminal", 0.0), path + ("terminal",)),
            rules=tuple(rules),
        )

    def _check_hierarchy(self, subtasks: list[Subtask], paths: dict[str, KeyPath]) -> None:
        children = {s.name: [a for a in s.actions if a in paths] for s in subtasks}
        state: dict[str, int] = {}

        def visit(name: str, trail: list[str]) -> None:
            state[name] = 1
            for child in children[name]:
                if state.get(child) == 1:
                    cycle = " -> ".join(trail[trail.index(child):] + [child])
                    raise self.r.fail(paths[name] + ("actions",), "the hierarchy has a cycle",
                                      found=cycle, expected="a tree of subtasks (no recursion)")
                if child not in state:
                    visit(child, trail + [child])
            state[name] = 2

        root = subtasks[0].name
        visit(root, [root])
        for s in subtasks:
            if s.name not in state:
                raise self.r.fail(paths[s.name], "subtask is never invoked", found=s.name,
                                  expected=f"listed among the actions of '{root}' or a descendant")

    # -- world dynamics -----------------------------------------------------------------------
    def _subtask_refs(self, raw: Any, path: KeyPath, subtasks) -> tuple[str, ...] | None:
        if raw is None:
            return None
        families, names = self._subtask_families(subtasks)
        out: list[str] = []
        for i, item in enumerate(self.r.sequence(raw, path, what="a list of subtask names")):
            out.extend(self._resolve(item, path + (i,), families, names))
        return tuple(out)

    @staticmethod
    def _subtask_families(subtasks) -> tuple[dict[str, list[str]], list[str]]:
        families: dict[str, list[str]] = {}
        for s in subtasks:
            if s.family:
                families.setdefault(s.family, []).append(s.name)
        return families, [s.name for s in subtasks]

    def _events(self, raw: Any, subtasks) -> tuple[Event, ...]:
        r = self.r
        out = []
        for i, item in enumerate(r.sequence(raw, ("events",))):
            path = ("events", i)
            item = r.mapping(item, path, allowed=("name", "probability", "when", "subtasks",
                                                  "effects"), required=("probability", "effects"))
            out.append(Event(
                name=r.text(item.get("name"), path + ("name",)) or f"event {i}",
                probability=r.number(item["probability"], path + ("probability",), low=0, high=1),
                when=self._condition(item["when"], path + ("when",)) if "when" in item else TRUE,
                effects=self._effects(item["effects"], path + ("effects",)),
                subtasks=self._subtask_refs(item.get("subtasks"), path + ("subtasks",), subtasks),
            ))
        return tuple(out)

    def _transitions(self, raw: Any, subtasks) -> tuple[TransitionRule, ...]:
        r = self.r
        out = []
        names = [s.name for s in subtasks]
        for i, item in enumerate(r.sequence(raw, ("transitions",))):
            path = ("transitions", i)
            item = r.mapping(item, path, allowed=("from", "when", "to", "probability"),
                             required=("when", "to"))
            target = r.name(item["to"], path + ("to",))
            if target not in names:
                raise r.fail(path + ("to",), "unknown subtask", found=target,
                             expected=suggest(target, names))
            out.append(TransitionRule(
                when=self._condition(item["when"], path + ("when",)), target=target,
                sources=self._subtask_refs(item.get("from"), path + ("from",), subtasks),
                probability=r.number(item.get("probability", 1.0), path + ("probability",),
                                     low=0, high=1),
            ))
        return tuple(out)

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

    # -- initial state spaces -----------------------------------------------------------------
    def _initial_states(self, subtasks):
        if "grammar" not in self.top:
            return None, ()
        from ..grammar import expand_symbol, load_grammar  # the grammar room owns the notation

        rel = self.r.name(self.top["grammar"], ("grammar",), what="a path to a grammar file")
        gpath = (self.path.parent / rel).resolve()
        if not gpath.is_file():
            raise self.r.fail(("grammar",), "grammar file not found", found=str(gpath),
                              expected="a path relative to the domain file")
        grammar = load_grammar(gpath)
        values = {k: v.values for k, v in self.variables.items()}
        out = []
        for sub in subtasks:
            if sub.initial_symbol is None:
                continue
            path = ("subtasks", sub.family or sub.name, "initial_states")
            symbol = sub.initial_symbol.lstrip("$")
            if symbol not in grammar.symbols:
                raise self.r.fail(path, f"symbol not defined in {gpath.name}",
                                  found=sub.initial_symbol,
                                  expected=suggest(symbol, list(grammar.symbols)))
            partial = expand_symbol(grammar, symbol, variables=values, limit=self.grammar_limit)
            partial = [a for a in partial
                       if all(a.get(var) == value for var, value in sub.initial_select)]
            out.append((sub.name, self._complete(sub, partial, path)))
        return gpath, tuple(out)

    def _complete(self, sub: Subtask, partial: list[dict[str, str]], path: KeyPath):
        """Full states over the subtask's variables.

        A variable a rule does not mention takes its declared ``default``, or every value.
        """
        sizes = {v: 1 if self.variables[v].default is not None else
                 len(self.variables[v].values) for v in sub.variables}
        count = 0
        for assignment in partial:
            n = 1
            for v in sub.variables:
                if v not in assignment:
                    n *= sizes[v]
            count += n
        if count > self.grammar_limit:
            raise self.r.fail(path, "initial state space too large", found=f"{count:,} states",
                              expected=f"at most {self.grammar_limit:,} (raise --grammar-limit)")
        states: dict[tuple[str, ...], None] = {}
        for assignment in partial:
            choices = [(assignment[v],) if v in assignment else
                       (self.variables[v].default,) if self.variables[v].default is not None
                       else self.variables[v].values for v in sub.variables]
            for combo in itertools.product(*choices):
                states[combo] = None
        return tuple(states)

    def _check_name(self, name: Any, path: KeyPath, *, act: bool = False) -> None:
        pattern = _ACT_NAME if act else _NAME
        if not isinstance(name, str) or not pattern.match(name) or name.endswith("(*)"):
            raise self.r.fail(path, "invalid name", found=name, expected=(
                "letters, digits and _ - + = ( ) , . starting with a letter" if act else
                "letters, digits, '_' or '-', starting with a letter"))


def _has_confidence_bins(var: Variable) -> bool:
    """Whether a Beta score has bins in ``var``: edges increasing in (0, 1], the last 1.0."""
    edges = [x for _, x in var.confidence_bins()]
    return (bool(edges) and edges[0] > 0.0 and edges[-1] == 1.0
            and all(b > a for a, b in zip(edges, edges[1:])))


def _substitute(value: Any, binding: dict[str, str]) -> Any:
    """Replace ``{param}`` in every string of a family member's spec, mapping keys included."""
    if isinstance(value, str):
        return substitute_text(value, binding)
    if isinstance(value, list):
        return [_substitute(v, binding) for v in value]
    if isinstance(value, dict):
        return {_substitute(k, binding): _substitute(v, binding) for k, v in value.items()}
    return value


__all__ = ["load_domain", "FlexHRLError", "SpecError", "FORMAT_VERSION"]
