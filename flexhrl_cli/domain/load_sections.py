"""The loader's part for the ``models:`` and ``play:`` sections.

:class:`SectionsPart` types ``models:`` (what the corpus fits: user model, transitions,
recognition families and confidence, structure search limits; docs/models.md) into a
:class:`~.model.ModelsSpec`, and ``play:`` (files, slots, replies, interjections; its meaning is
dialogue/'s) into a :class:`~.model.PlaySpec`.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from .load_effects import _has_confidence_bins
from .load_hierarchy import HierarchyPart
from .model import ModelsSpec, PlayReply, PlaySlot, PlaySpec
from .reader import suggest
from .yamlsource import KeyPath



MAX_KINDS = 16  # models.kinds: more kinds than this would each see a handful of dialogues


# models: keys of a few values: (the default, (each value, what it means), what a wrong one is)
_CHOICES = {
    "memory": ("last", (("last", "the user's last act"), ("pending", "kept through acts that "
                        "change nothing, such as insisting")), "unknown user memory"),
    "world": ("learnt", (("learnt", "the fitted models"), ("declared", "the YAML's own")),
              "unknown default world"),
    "fallback": ("declared", (("declared", "the YAML's event rates off the support"),
                              ("fitted", "the rates fitted to the corpus")),
                 "unknown fallback person"),
    "subtask_fallback": ("declared", (("declared", "the G rules' declared probabilities off G's "
                                       "support"),
                                      ("fitted", "their probabilities fitted to the corpus")),
                         "unknown fallback for G's rules"),
    "repeat_turns": ("all", (("all", "every turn of the act"),
                             ("same_subtask", "the turns in which the subtask stays")),
                     "unknown turns to judge a repeat by"),
    "initiative": ("user", (("user", "the fitted user model says it"),
                            ("events", "the declared events at the fitted rates, every step")),
                   "unknown source of the person's initiative"),
    "fallback_check": ("sets", (("sets", "an explanation checked on the variables it sets"),
                                ("changes", "... and on the observed changes no effect of the "
                                            "system act can make")),
                       "unknown check of the fallback person's explanations"),
}


class SectionsPart(HierarchyPart):
    path: Path
    def _models(self) -> ModelsSpec | None:
        raw = self.top.get("models")
        if raw is None:
            return None
        r, path = self.r, ("models",)
        spec = r.mapping(raw, path, required=("corpus", "output"), allowed=(
            "corpus", "output", "user", "transitions", "subtask_transitions", "recognition",
            "structure", "logged", "world", "memory", "support", "kinds", "fallback",
            "subtask_fallback", "repeat_turns", "initiative", "fallback_check"))
        memory, world, fallback, subtask_fallback, repeat_turns, initiative, fallback_check = (
            self._choice(spec, path, key, *rule) for key, rule in _CHOICES.items())
        parts, user_model = self._model_parts(spec, path)
        kinds = self._kinds(spec, path, user_model)
        logged = self._logged(spec.get("logged", []), path + ("logged",))
        base = self.path.parent
        rec = r.mapping(spec.get("recognition"), path + ("recognition",),
                        allowed=("error_rate", "confidence", "good", "bad", "families"))
        error_rate = r.number(rec.get("error_rate", 0.2), path + ("recognition", "error_rate"),
                              low=0.0, high=1.0)
        families = self._families(rec.get("families", []), path + ("recognition", "families"),
                                  error_rate)
        confidence = None
        if "confidence" in rec:
            confidence = self._fitted_confidence(rec["confidence"],
                                                 path + ("recognition", "confidence"))
        beta = {key: self._beta_pair(rec.get(key, list(default)), path + ("recognition", key))
                for key, default in (("good", (6, 2)), ("bad", (2, 6)))}
        st = r.mapping(spec.get("structure"), path + ("structure",),
                       allowed=("max_indegree", "equivalent_sample_size"))
        support = r.mapping(spec.get("support"), path + ("support",),
                            allowed=("min_count", "keep_act", "keep_choice", "repeat_declared",
                                     "insist_declared"))
        min_support = r.integer(support.get("min_count", 5), path + ("support", "min_count"),
                                low=0)
        for key in ("keep_act", "keep_choice", "repeat_declared", "insist_declared"):
            if not isinstance(support.get(key, False), bool):
                raise r.fail(path + ("support", key), "expected true or false",
                             found=support[key], expected="true or false")
        repeat_declared = support.get("repeat_declared", False)  # each implies keep_choice
        insist_declared = support.get("insist_declared", False)
        keep_choice = support.get("keep_choice", False) or repeat_declared or insist_declared
        keep_act = support.get("keep_act", False) or keep_choice
        return ModelsSpec(
            min_support=min_support, kinds=kinds, fallback=fallback, keep_act=keep_act,
            keep_choice=keep_choice, subtask_fallback=subtask_fallback,
            repeat_declared=repeat_declared, repeat_turns=repeat_turns,
            insist_declared=insist_declared, initiative=initiative,
            fallback_check=fallback_check,
            corpus=str((base / r.name(spec["corpus"], path + ("corpus",))).resolve()),
            output=str((base / r.name(spec["output"], path + ("output",))).resolve()),
            error_rate=error_rate, user_model=user_model, logged=logged, memory=memory,
            families=families, world=world,
            confidence=confidence, good=beta["good"], bad=beta["bad"],
            max_indegree=r.integer(st.get("max_indegree", 3), path + ("structure", "max_indegree"),
                                   low=1),
            equivalent_sample_size=r.number(st.get("equivalent_sample_size", 5.0),
                                            path + ("structure", "equivalent_sample_size"),
                                            low=1e-9),
            **parts)

    def _choice(self, spec: dict, path: KeyPath, key: str, default: str,
                values: tuple[tuple[str, str], ...], what: str) -> str:
        """``spec[key]`` (else ``default``), one of ``values`` or a one-line error."""
        value = spec.get(key, default)
        if value not in [v for v, _ in values]:
            raise self.r.fail(path + (key,), what, found=value,
                              expected=" or ".join(f"{v} ({meaning})" for v, meaning in values))
        return value

    def _model_parts(self, spec: dict, path: KeyPath) -> tuple[dict[str, bool], str]:
        """Which parts the corpus fits (``user``, ``transitions``, ...), and the user model."""
        r, parts = self.r, {}
        user = spec.get("user", "context")
        if user not in ("state", "context", "bigram", "latent", "corpus", "declared"):
            raise r.fail(path + ("user",), "unknown user model", found=user,
                         expected="context (with memory), state (sees the state), latent "
                                  "(kinds of person, models.kinds), bigram (the paper's) or "
                                  "declared")
        parts["user"] = user != "declared"
        for key in ("transitions", "subtask_transitions"):
            value = spec.get(key, "corpus")
            if value not in ("corpus", "declared"):
                raise r.fail(path + (key,), "unknown source", found=value,
                             expected="corpus (fitted) or declared (the YAML's own)")
            parts[key] = value == "corpus"
        return parts, {"bigram": "bigram", "state": "state", "latent": "latent"}.get(user,
                                                                                   "context")

    def _kinds(self, spec: dict, path: KeyPath, user_model: str) -> int:
        """``kinds:``: how many kinds of person the latent user model has.  Checked whatever the
        user model; the others ignore it (1), so that ``--set models.user=state`` works on a
        domain whose YAML declares a latent user."""
        r = self.r
        if "kinds" not in spec and user_model != "latent":
            return 1
        if "kinds" not in spec:
            raise r.fail(path + ("kinds",), "the latent user model needs its number of kinds",
                         found="nothing", expected=f"an integer from 1 to {MAX_KINDS}")
        value = spec["kinds"]
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_KINDS:
            raise r.fail(path + ("kinds",), "bad number of kinds of person", found=value,
                         expected=f"an integer from 1 to {MAX_KINDS}")
        return value if user_model == "latent" else 1

    def _logged(self, raw: Any, path: KeyPath) -> tuple[str, ...]:
        logged = []
        for i, item in enumerate(self.r.sequence(raw, path)):
            var = self._var(item, path + (i,))
            if not var.hidden:
                raise self.r.fail(path + (i,), "only hidden variables are logged",
                                  found=var.name, expected="a hidden variable (observed ones are "
                                                           "always in the corpus)")
            logged.append(var.name)
        return tuple(logged)

    def _families(self, raw: Any, fpath: KeyPath,
                  error_rate: float) -> tuple[tuple[tuple[str, ...], float], ...]:
        """``families:``: disjoint groups of user acts, each with its own error rate."""
        r, families = self.r, []
        for i, item in enumerate(r.sequence(raw, fpath)):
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
        return tuple(families)

    def _fitted_confidence(self, raw: Any, cpath: KeyPath) -> str:
        var = self._var(raw, cpath)
        numeric = len(var.confidence_bins()) + var.values.count("null") == len(var.values)
        if var.bins is not None or not numeric or not _has_confidence_bins(var):
            raise self.r.fail(cpath, "fitted recognition needs numeric confidence values",
                              found=var.name, expected="values null, 0.1, ..., 1.0 (declared "
                              "bins work with beta effects only)")
        return var.name

    def _beta_pair(self, pair: Any, path: KeyPath) -> tuple[int, int]:
        if (not isinstance(pair, list) or len(pair) != 2 or not all(
                isinstance(x, int) and not isinstance(x, bool) and x >= 1 for x in pair)):
            raise self.r.fail(path, "expected [alpha, beta]", found=pair,
                              expected="two whole numbers such as [6, 2]")
        return pair[0], pair[1]

    def _play(self, actions, subtasks) -> PlaySpec | None:
        """The `play:` section (docs/domain-spec.md, "play"); its meaning is dialogue/'s."""
        raw = self.top.get("play")
        if raw is None:
            return None
        r, path = self.r, ("play",)
        spec = r.mapping(raw, path, allowed=(
            "templates", "utterances", "questions", "answer_variable", "returning_user",
            "speaker", "acts", "repeat_limit", "reveal", "confidence", "slots", "replies",
            "interject", "questionnaire", "words_alone", "text_support", "off_topic",
            "word_support"))
        files = {}
        for key in ("templates", "utterances", "questions", "off_topic"):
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
        alone = None if spec.get("words_alone") is None else r.number(
            spec["words_alone"], path + ("words_alone",), low=0.5, high=1.0)
        support = None if spec.get("text_support") is None else r.number(
            spec["text_support"], path + ("text_support",), low=0.0, high=1.0)
        word_bar = None if spec.get("word_support") is None else r.number(
            spec["word_support"], path + ("word_support",), low=0.0, high=1.0)
        reveal = None
        if spec.get("reveal") is not None:
            rv = r.mapping(spec["reveal"], path + ("reveal",), allowed=("action", "after"),
                           required=("action", "after"))
            reveal = (self._action_ref(rv["action"], path + ("reveal", "action"), actions),
                      r.integer(rv["after"], path + ("reveal", "after"), low=1))
        confidence = None
        if spec.get("confidence") is not None:
            confidence = self._play_confidence(spec["confidence"], path + ("confidence",))
        slots = self._slots(spec.get("slots"), path + ("slots",))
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
        questionnaire = self._questionnaire(spec.get("questionnaire"), path + ("questionnaire",))
        return PlaySpec(answer_variable=answer, returning_user=returning,
                        questionnaire=questionnaire,
                        speaker=r.name(spec.get("speaker", "robot"), path + ("speaker",)),
                        acts=acts, repeat_limit=limit, reveal=reveal, confidence=confidence,
                        words_alone=alone, text_support=support, word_support=word_bar,
                        slots=slots, replies=replies, interject_subtasks=where,
                        interjections=interjections, **files)

    def _questionnaire(self, raw: Any, path: KeyPath) -> tuple[tuple[str, str], ...]:
        """``questionnaire: {Q1: "Was the taxi easy to understand?", ...}`` (1 to 20)."""
        if raw is None:
            return ()
        items = self.r.mapping(raw, path, what="a mapping Q1: question text")
        if not 1 <= len(items) <= 20:
            raise self.r.fail(path, "a questionnaire has 1 to 20 questions",
                              found=len(items), expected="Q1 .. Q20")
        out = []
        for key, text in items.items():
            if not re.fullmatch(r"Q(?:[1-9]|1[0-9]|20)", str(key)):
                raise self.r.fail(path + (key,), "bad question id", found=key,
                                  expected="Q1 .. Q20")
            out.append((str(key), self.r.value(text, path + (key,))))
        return tuple(out)

    def _play_confidence(self, raw: Any, path: KeyPath):
        """``confidence: {variable, levels: {value: lowest confidence}}``."""
        r = self.r
        cf = r.mapping(raw, path, allowed=("variable", "levels"), required=("variable", "levels"))
        var = self._var(cf["variable"], path + ("variable",))
        levels = r.mapping(cf["levels"], path + ("levels",),
                           what="a mapping value: lowest confidence")
        return (var.name, tuple(
            (self._val(var, k, path + ("levels", k)),
             r.number(v, path + ("levels", k), low=0.0, high=1.0))
            for k, v in levels.items()))

    def _slots(self, raw: Any, path: KeyPath) -> tuple[PlaySlot, ...]:
        r, slots = self.r, []
        for name, sl in r.mapping(raw, path).items():
            at = path + (name,)
            sl = r.mapping(sl, at, allowed=("variables", "words"), required=("variables", "words"))
            listed = r.sequence(sl["variables"], at + ("variables",))
            variables = tuple(self._var(v, at + ("variables", i)).name
                              for i, v in enumerate(listed))
            words = []
            for value, ws in r.mapping(sl["words"], at + ("words",)).items():
                for v in variables:
                    self._val(self.variables[v], value, at + ("words", value))
                listed_words = r.sequence(ws, at + ("words", value))
                words.append((value, tuple(r.name(w, at + ("words", value, i), what="a word")
                                           for i, w in enumerate(listed_words))))
            slots.append(PlaySlot(name, tuple(words), variables))
        return tuple(slots)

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
