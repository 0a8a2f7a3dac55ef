"""The typed, immutable domain model the rest of flexhrl works with.

``domain.loader`` builds these from YAML and checks everything once; nothing downstream sees a raw
dict.  Names follow the paper: a :class:`Subtask` is one SMDP ``M^(i,j)``, ``discount`` is γ.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from .conditions import TRUE, Condition, Lookup, VarRef
from .templates import Instance


@dataclass(frozen=True)
class Variable:
    """A discrete state variable f_i of the knowledge base."""

    name: str
    values: tuple[str, ...]
    hidden: bool = False  # known to the simulated world only, never part of a subtask's state
    grid: tuple[int, int] | None = None  # (width, height) for grid variables whose values are "x,y"
    default: str | None = None  # the value a grammar expansion gives it when it is not mentioned
    bins: tuple[tuple[str, float], ...] | None = None  # declared confidence bins: (value, edge)

    def index(self, value: str) -> int:
        return self.values.index(value)

    def confidence_bins(self) -> tuple[tuple[int, float], ...]:
        """(value index, upper edge) of each bin a Beta confidence score can fall in.

        Declared ``bins`` for an ordered categorical variable (``low: 0.4, ..., high: 1.0``),
        otherwise the variable's numeric values (``0.1, ..., 1.0``).  Bin ``i`` is the interval
        (edge[i-1], edge[i]] with edge[-1] = 0; other values (``null``, ``none``) are no bin.
        """
        if self.bins is not None:
            return tuple((self.values.index(v), edge) for v, edge in self.bins)
        out = []
        for i, value in enumerate(self.values):
            try:
                out.append((i, float(value)))
            except ValueError:
                continue
        return tuple(out)


@dataclass(frozen=True)
class SetEffect:
    """Assign fixed values: ``set: {destination: requested}``."""

    assignments: tuple[tuple[str, str], ...]
    when: Condition = TRUE
    user: str | None = None
    act: str | None = None  # the user's dialogue act, e.g. Provide(Name)


@dataclass(frozen=True)
class CopyEffect:
    """Copy a value, right with probability ``p``, else a random other value (``among``)."""

    target: str
    source: Union[VarRef, Lookup]
    p: float = 1.0
    among: tuple[str, ...] | None = None
    when: Condition = TRUE
    user: str | None = None
    act: str | None = None  # the user's dialogue act, e.g. Provide(Name)


@dataclass(frozen=True)
class ChooseEffect:
    """Draw a value from a categorical distribution."""

    target: str
    distribution: tuple[tuple[str, float], ...]
    when: Condition = TRUE
    user: str | None = None
    act: str | None = None  # the user's dialogue act, e.g. Provide(Name)


@dataclass(frozen=True)
class UniformEffect:
    """Draw each variable uniformly from the given values."""

    assignments: tuple[tuple[str, tuple[str, ...]], ...]
    when: Condition = TRUE
    user: str | None = None
    act: str | None = None  # the user's dialogue act, e.g. Provide(Name)


@dataclass(frozen=True)
class MoveEffect:
    """Move on a grid variable; with probability 1-p to a random other neighbouring cell."""

    target: str
    direction: str  # north (y+1), south (y-1), east (x+1), west (x-1)
    p: float = 1.0
    when: Condition = TRUE
    user: str | None = None
    act: str | None = None  # the user's dialogue act, e.g. Provide(Name)


@dataclass(frozen=True)
class BetaEffect:
    """A confidence score: x ~ Beta(alpha, beta) put in the bin (edge_prev, edge] that holds it.

    The bins are the target's :meth:`Variable.confidence_bins`: numeric values or declared bins.
    """

    target: str
    alpha: int
    beta: int
    when: Condition = TRUE
    user: str | None = None
    act: str | None = None  # the user's dialogue act, e.g. Provide(Name)


Effect = Union[SetEffect, CopyEffect, ChooseEffect, UniformEffect, MoveEffect, BetaEffect]


@dataclass(frozen=True)
class Action:
    """A primitive action (a system dialogue act or a motor action)."""

    name: str
    precondition: Condition = TRUE
    effects: tuple[Effect, ...] = ()
    say: str | None = None


@dataclass(frozen=True)
class RewardRule:
    when: Condition
    value: float
    actions: tuple[str, ...] | None = None  # only after these actions (None: any)


@dataclass(frozen=True)
class Rewards:
    """R^m: what a subtask receives for one of its actions (primitive or composite)."""

    step: float = 0.0
    turn: float = 0.0  # for each primitive action only (a system turn), not for composite ones
    same_state: float = 0.0
    goal: float = 0.0
    terminal: float = 0.0
    rules: tuple[RewardRule, ...] = ()


@dataclass(frozen=True)
class QSpec:
    """How Q^m is represented: linear (bias + one-hot per template) or tabular (one template)."""

    kind: str  # "linear" | "tabular"
    templates: tuple[tuple[str, ...], ...]
    bias: bool


@dataclass(frozen=True)
class Subtask:
    """One SMDP of the hierarchy."""

    name: str
    variables: tuple[str, ...]
    actions: tuple[str, ...]  # primitive action names or child subtask names, in order
    q: QSpec
    precondition: Condition = TRUE  # when a parent may invoke it
    goal: Condition | None = None
    terminal: Condition | None = None
    rewards: Rewards = field(default_factory=Rewards)
    initial_symbol: str | None = None
    initial_select: tuple[tuple[str, str], ...] = ()  # keep expansions with these values only
    family: str | None = None  # "nav" for nav(R)
    template: str | None = None  # the sub-dialogue template it is an instance of


@dataclass(frozen=True)
class Event:
    """Something the simulated user may do on their own initiative after a primitive step."""

    name: str
    probability: float
    when: Condition
    effects: tuple[Effect, ...]
    subtasks: tuple[str, ...] | None = None  # only while one of these is in focus


@dataclass(frozen=True)
class TransitionRule:
    """One declared rule of the subtask transition function G: m' = target when ``when`` holds."""

    when: Condition
    target: str
    sources: tuple[str, ...] | None = None  # subtasks m it applies to (None: all)
    probability: float = 1.0


@dataclass(frozen=True)
class Learning:
    episodes: int = 2000
    alpha: float = 0.1
    epsilon_start: float = 1.0
    epsilon_end: float = 0.01
    epsilon_decay: float = 0.8  # fraction of the episodes over which ε decays linearly


@dataclass(frozen=True)
class ModelsSpec:
    """Which parts of the world are fitted to example dialogues (docs/domain-spec.md, models)."""

    corpus: str                      # the example dialogues (docs/corpus-format.md)
    output: str                      # where `flexhrl fit` writes the fitted models
    user: bool                       # user acts fitted to the corpus (else the YAML's events)
    transitions: bool                # T as a Bayesian network over {f_i, a, f'_i}
    subtask_transitions: bool        # G as a Bayesian network over {f_i, a, m, m'}
    error_rate: float = 0.2          # speech recognition errors, spread evenly
    confidence: str | None = None    # the variable that receives confidence scores
    good: tuple[int, int] = (6, 2)   # Beta parameters of good recognition
    bad: tuple[int, int] = (2, 6)    # ... and of bad recognition
    max_indegree: int = 3
    equivalent_sample_size: float = 5.0
    user_model: str = "context"      # "context": Witten-Bell over (a_sys, previous user act);
    #                                  "state": over (a_sys, a state variable chosen per a_sys),
    #                                  else context; both back off to "bigram": P(a_usr | a_sys);
    #                                  "latent": `kinds` state models, one kind per dialogue
    logged: tuple[str, ...] = ()     # hidden variables the system keeps and the corpus logs
    memory: str = "last"             # the context user's memory: "last" act, or "pending":
    #                                  kept through the acts that change nothing (insisting)
    families: tuple[tuple[tuple[str, ...], float], ...] = ()  # (acts, value error rate)
    world: str = "learnt"            # the default --world: learnt, or declared (models.world)
    min_support: int = 5             # models.support.min_count: the corpus turns a context
    #                                  needs to be on the support (0: every context is)
    kinds: int = 1                   # models.kinds: kinds of person of the "latent" user model
    fallback: str = "declared"       # models.fallback: the person off the support, "declared"
    #                                  (the YAML's rates) or "fitted" (rates fitted to the corpus)
    keep_act: bool = False           # models.support.keep_act: an initiative act the fitted
    #                                  user drew is kept where T lacks evidence (its event fires)
    keep_choice: bool = False        # models.support.keep_choice: keep_act, and an act of no
    #                                  initiative drawn where T lacks evidence keeps the step quiet
    subtask_fallback: str = "declared"  # models.subtask_fallback: G's rules off G's support,
    #                                  "declared" (their probabilities) or "fitted" (to the corpus)
    repeat_turns: str = "all"        # models.repeat_turns: the turns that judge a repeat, "all"
    #                                  or "same_subtask" (those in which G did not move)
    repeat_declared: bool = False    # models.support.repeat_declared: with keep_choice, a repeat
    #                                  drawn where T lacks evidence runs the declared events
    insist_declared: bool = False    # models.support.insist_declared: with keep_choice, a step
    #                                  that starts with the person insisting is never quiet
    initiative: str = "user"         # models.initiative: who says the person's initiative on
    #                                  the support, the fitted "user" model or the declared
    #                                  "events" at the fitted rates (docs/corpus-format.md)
    fallback_check: str = "sets"     # models.fallback_check: the fallback fit's explanations must
    #                                  set the observed variables they set ("sets"), and also
    #                                  make the changes the system act cannot ("changes")


@dataclass(frozen=True)
class PlayReply:
    """What a recognised user act means in play: the values it gives, or the event it starts.

    A value is a value of the variable, ``{slot}`` (the value a slot's words named in what the
    person typed), ``{Var}`` (the value of another variable) or ``!{Var}`` (the first value
    that differs from it)."""

    act: str
    assign: tuple[tuple[str, str], ...] = ()
    event: str | None = None          # interjections: the declared event whose effects run


@dataclass(frozen=True)
class PlaySlot:
    """Words that name the values of variables in what the person types and the robot says."""

    name: str
    words: tuple[tuple[str, tuple[str, ...]], ...]  # value -> words (the first is said)
    variables: tuple[str, ...]


@dataclass(frozen=True)
class PlaySpec:
    """What `flexhrl play` needs besides the world: texts, understanding, questions, limits."""

    templates: str | None = None      # NLG variations (dialogue/nlg.py)
    utterances: str | None = None     # labelled utterances the act recogniser learns from
    questions: str | None = None      # the question bank (optional)
    off_topic: str | None = None      # off-topic replies: the word model's None (words.py)
    answer_variable: str | None = None  # set yes/no by whether the person's answer was right
    returning_user: tuple[tuple[str, str], ...] = ()  # set at the start for a known person
    speaker: str = "robot"            # the name the system's lines are shown under
    acts: tuple[tuple[str, tuple[str, ...]], ...] = ()  # role -> dialogue acts (see ROLES)
    repeat_limit: int | None = None   # one system act at most this many times in a row
    reveal: tuple[str, int] | None = None  # (action, after K wrong answers) reveals the answer
    confidence: tuple[str, tuple[tuple[str, float], ...]] | None = None  # variable, levels
    words_alone: float | None = None  # go-on points: the words alone say another act at p >=
    text_support: float | None = None  # the recogniser's bar on the words' support (nlu.py)
    word_support: float | None = None  # the word model's bar, act against None (words.py)
    slots: tuple[PlaySlot, ...] = ()
    replies: tuple[tuple[str, tuple[PlayReply, ...]], ...] = ()  # system action -> replies
    interject_subtasks: tuple[str, ...] = ()  # where the person may speak between steps
    interjections: tuple[PlayReply, ...] = ()
    questionnaire: tuple[tuple[str, str], ...] = ()  # (Q1, text) ...; () = Table VI's nine

    def role(self, name: str) -> tuple[str, ...]:
        return dict(self.acts).get(name, ())


@dataclass(frozen=True)
class Domain:
    """A whole validated domain: variables, actions, the hierarchy, G, rewards and the world."""

    name: str
    description: str
    source: str
    spec_hash: str
    discount: float
    variables: tuple[Variable, ...]
    maps: tuple[tuple[str, tuple[tuple[str, str], ...]], ...]
    actions: tuple[Action, ...]
    subtasks: tuple[Subtask, ...]  # the root first
    start: tuple[Effect, ...]
    events: tuple[Event, ...]
    transitions: tuple[TransitionRule, ...]
    success: Condition | None
    max_steps: int
    learning: Learning
    grammar_path: str | None = None
    focus_variable: str | None = None  # set to the name of the subtask in focus
    models: ModelsSpec | None = None
    play: PlaySpec | None = None
    layout: str = "state"  # how `simulate` prints dialogues: state (Table III) or conversation
    unresponsive: Condition | None = None  # while it holds, primitive actions have no effect
    unresponsive_user: str | None = None  # what the user says instead
    unresponsive_act: str | None = None  # and the dialogue act it counts as
    identity_hash: str = ""  # spec_hash without `learning:`: what a policy is (train --init)
    initial_states: tuple[tuple[str, tuple[tuple[str, ...], ...] | None], ...] = ()
    focus_values: tuple[tuple[str, str], ...] = ()  # subtask -> focus value other than its name
    instances: tuple[Instance, ...] = ()  # the template instances the subtasks came from
    warnings: tuple[str, ...] = ()  # things that load but are probably not what was meant

    @property
    def root(self) -> Subtask:
        return self.subtasks[0]

    def variable(self, name: str) -> Variable:
        return next(v for v in self.variables if v.name == name)

    def subtask(self, name: str) -> Subtask:
        return next(s for s in self.subtasks if s.name == name)

    def action(self, name: str) -> Action:
        return next(a for a in self.actions if a.name == name)

    def is_subtask(self, name: str) -> bool:
        return any(s.name == name for s in self.subtasks)

    def map(self, name: str) -> dict[str, str]:
        return dict(dict(self.maps)[name])

    def focus_value(self, subtask: str) -> str:
        """The value ``focus_variable`` takes while ``subtask`` is in focus."""
        return dict(self.focus_values).get(subtask, subtask)

    def initial_states_of(self, subtask: str) -> tuple[tuple[str, ...], ...] | None:
        """The subtask's initial states as value tuples, or ``None`` for the full product."""
        return dict(self.initial_states).get(subtask)

    @property
    def observed_variables(self) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if not v.hidden)
