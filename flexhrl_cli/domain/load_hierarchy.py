"""The loader's part for the hierarchy: actions, subtasks, their families, rewards, events and
transitions.

:class:`HierarchyPart` expands parameterised families (``parameters: {L: [R, G]}``), resolves
``Family(*)`` references, reads each subtask's state variables, Q-function, rewards and initial
state symbol, checks that the subtasks form a tree under the root, and reads the world's
``events:`` and ``transitions:`` that name subtasks.
"""

from __future__ import annotations

import itertools
import re
from typing import Any

from .conditions import TRUE
from .load_effects import EffectsPart
from .model import Action, Event, QSpec, RewardRule, Rewards, Subtask, TransitionRule
from .reader import suggest
from .templates import substitute_text
from .yamlsource import KeyPath



class HierarchyPart(EffectsPart):
    top: dict
    instance_of: dict[str, str]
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
            initial = r.name(initial, path + ("initial_states",),
                             what="a grammar symbol like $root")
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
                match.group(1), list(families)) if families else
                "a parameterised action or subtask")
        if text in known:
            return [text]
        members = [k for k in known if k.startswith(text + "(")]
        if members:
            raise self.r.fail(path, f"'{text}' is a family", found=text,
                              expected=f"'{text}(*)' for all of it, or one of "
                              + ", ".join(members))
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
                listed = r.sequence(item["actions"], ipath + ("actions",))
                acts = tuple(r.name(a, ipath + ("actions", j)) for j, a in enumerate(listed))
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


def _substitute(value: Any, binding: dict[str, str]) -> Any:
    """Replace ``{param}`` in every string of a family member's spec, mapping keys included."""
    if isinstance(value, str):
        return substitute_text(value, binding)
    if isinstance(value, list):
        return [_substitute(v, binding) for v in value]
    if isinstance(value, dict):
        return {_substitute(k, binding): _substitute(v, binding) for k, v in value.items()}
    return value
