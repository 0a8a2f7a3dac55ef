"""What a learnt world keeps of the declared person (world/learnt.py): their own hidden state in
step with the fitted person (docs/corpus-format.md, "The support"), and a declared utterance
for each user act."""

from __future__ import annotations

from ..domain.model import Domain, SetEffect
from .compile import Compiler
from .declared import _Event

__all__ = ["person_state", "act_texts", "own_variables", "is_bookkeeping"]


def person_state(domain: Domain, compiler: Compiler, task_index: dict[str, int], flat: bool,
                  names: list[str]) -> tuple[dict[int, tuple[tuple[int, int], ...]],
                                             list[list[_Event]]]:
    """What keeps the declared person's own state (the hidden variables neither observed nor
    logged: no fitted model sees them) in step with the fitted world, so that a declared step
    starts where the declared world would be (docs/corpus-format.md, "The support"):

    * per user act, the values the declared effects that say it set on those variables, where
      every such effect sets the same ones (a request sets what is wanted);
    * per subtask, the declared events that say nothing and set nothing but those variables
      (a request met is forgotten), which run after every fitted step too.
    """
    own = own_variables(domain)
    effects = [e for ev in domain.events for e in ev.effects]
    effects += [e for a in domain.actions for e in a.effects]
    options: dict[str, set] = {}
    for effect in effects:
        if effect.act:
            sets = tuple(sorted((n, x) for n, x in effect.assignments if n in own)) \
                if isinstance(effect, SetEffect) else ("?",)
            options.setdefault(effect.act, set()).add(sets)
    acts = {a: i for i, a in enumerate(names)}
    person = {}
    for act, found in options.items():
        if len(found) == 1 and act in acts:
            sets = next(iter(found))
            if sets and sets != ("?",) and all(x in compiler.values[compiler.index[n]]
                                               for n, x in sets):
                person[acts[act]] = tuple((compiler.index[n],
                                           compiler.values[compiler.index[n]].index(x))
                                          for n, x in sets)
    books: list[list[_Event]] = [[] for _ in task_index]
    for event in domain.events:
        if is_bookkeeping(event, own):
            compiled = _Event(event.name, event.probability, compiler.predicate(event.when),
                              compiler.effects(event.effects))
            for name, m in task_index.items():
                if flat or event.subtasks is None or name in event.subtasks:
                    books[m].append(compiled)
    return person, books


def own_variables(domain: Domain) -> set[str]:
    """The declared person's own variables: hidden, neither observed nor logged."""
    modelled = {v.name for v in domain.observed_variables}
    modelled |= set(domain.models.logged if domain.models else ())
    return {v.name for v in domain.variables if v.hidden} - modelled


def is_bookkeeping(event, own: set[str]) -> bool:
    """Does the declared ``event`` say nothing and set nothing but the person's ``own``
    variables (a request met is forgotten)?  Such events run after every fitted step too."""
    return all(isinstance(e, SetEffect) and not e.act and not e.user
               and all(n in own for n, _ in e.assignments) for e in event.effects)


def act_texts(domain: Domain) -> dict[str, str]:
    """A declared utterance for each user act, to show learnt acts as words."""
    texts: dict[str, str] = {}
    effects = [e for a in domain.actions for e in a.effects]
    effects += [e for ev in domain.events for e in ev.effects]
    for effect in effects:
        if effect.act and effect.user and effect.act not in texts:
            texts[effect.act] = effect.user
    if domain.unresponsive_act and domain.unresponsive_user and "{" not in domain.unresponsive_user:
        texts.setdefault(domain.unresponsive_act, domain.unresponsive_user)
    return texts
