"""Record simulated dialogues as corpus turns (docs/corpus-format.md).

A :class:`TurnRecorder` is an engine trace: each system act opens a turn; the user's response
and any initiative of theirs join it; the next thing that happens closes it with the state after.
Speech recognition of the user's act is simulated here as the paper describes it: the right act
with probability 1 − error rate, else a uniformly random other act, and a confidence score from
Beta(6,2) when right or Beta(2,6) when wrong, as a value of the domain's confidence variable.
"""

from __future__ import annotations

from typing import Callable, Sequence

__all__ = ["NO_ACT", "Recognition", "TurnRecorder", "record_dialogue", "user_acts",
           "write_generated"]

from ..engine.hierarchy import KB
from ..domain.model import Domain
from ..models.corpus import corpus_variables
from .corpus_format import user_acts  # every user act a domain declares (re-exported)
from ..world.usersim import Recognition

NO_ACT = "None"


class TurnRecorder:
    """An engine trace that turns one dialogue into corpus turns (dicts)."""

    def __init__(self, domain: Domain, task_names: Sequence[str], dialogue: str,
                 recognition: Recognition, u: Callable[[], float],
                 task_actions: Sequence[Sequence[str]] | None = None) -> None:
        self.domain = domain
        self.names = list(task_names)
        self.actions = (list(task_actions) if task_actions is not None
                        else [s.actions for s in domain.subtasks])
        self.dialogue = dialogue
        self.recognition = recognition
        self.u = u
        # the corpus's variables: the observed ones, then those the domain logs (models.logged)
        names = corpus_variables(domain)
        self.observed = sorted(((i, v) for i, v in enumerate(domain.variables) if v.name in names),
                               key=lambda pair: names.index(pair[1].name))
        self.act_index = {a: i for i, a in enumerate(recognition.acts)}
        self.turns: list[dict] = []
        self._open: dict | None = None
        self._said: list[tuple[str, str, str | None]] = []

    def _state(self, kb: KB) -> dict[str, str]:
        return {v.name: v.values[kb[i]] for i, v in self.observed}

    def _close(self, kb: KB) -> None:
        turn, self._open = self._open, None
        if turn is None:
            return
        user = [(text, act) for who, text, act in self._said if who == "user"]
        act = next((a for _, a in reversed(user) if a), NO_ACT)
        heard, confidence = self.recognition.hear(self.act_index.get(act, 0), self.u)
        values = self.recognition.values
        turn.update(user_act=act, user_text=" ".join(t for t, _ in user if t),
                    recognised_act=self.recognition.acts[heard],
                    confidence=values[confidence] if confidence >= 0 else None,
                    after=self._state(kb))
        turn.setdefault("next_subtask", turn["subtask"])
        self.turns.append({k: turn[k] for k in (
            "dialogue", "turn", "subtask", "system_act", "system_text", "user_act", "user_text",
            "recognised_act", "confidence", "before", "after", "next_subtask")})

    def push(self, task: int, depth: int, kb: KB, reason: str) -> None:
        self._close(kb)

    def pop(self, task: int, depth: int, kb: KB, reason: str) -> None:
        self._close(kb)

    def step(self, task: int, kb_before: KB, action: int, said_system: bool,
             said: list[tuple[str, str, str | None]]) -> None:
        if action < 0:  # the user's own initiative joins the open turn
            self._said.extend(said)
            return
        self._close(kb_before)
        system = next((t for who, t, _ in said if who == "system"), "")
        self._open = {"dialogue": self.dialogue, "turn": len(self.turns) + 1,
                      "subtask": self.names[task],
                      "system_act": self.actions[task][action],
                      "system_text": system, "before": self._state(kb_before)}
        self._said = list(said)

    def flexible(self, case: int, source: int, target: int, interrupted: list[int]) -> None:
        if self._open is not None and case in (1, 2):
            self._open["next_subtask"] = self.names[target]

    def finish(self, kb: KB) -> list[dict]:
        self._close(kb)
        return self.turns


def record_dialogue(learner, domain: Domain, name: str, recognition: Recognition) -> list[dict]:
    """One dialogue of ``learner``'s policy, learning off, as corpus turns (a corpus script's)."""
    recorder = TurnRecorder(domain, [t.name for t in learner.tasks], name, recognition, learner.u)
    learner.run_episode(0.0, learn=False, trace=recorder)
    return recorder.finish(learner.kb)


def write_generated(out, generate: Callable[[], tuple[dict, list]], domain: Domain) -> int:
    """Write what ``generate`` makes as a corpus of ``domain`` at ``out`` (atomically) and say
    so; a problem is one line on stderr and exit status 2 (the corpus scripts' ``main``)."""
    import sys

    from ..errors import FlexHRLError
    from ..models.corpus import corpus_summary, write_corpus

    try:
        header, turns = generate()
        summary = corpus_summary(write_corpus(out, header, turns, domain=domain))
    except FlexHRLError as exc:
        print(f"error: {exc.line()}", file=sys.stderr)
        return 2
    print(f"wrote {out}: {summary['dialogues']} dialogues, {summary['turns']} turns, "
          f"{summary['user_turns']} user turns")
    return 0
