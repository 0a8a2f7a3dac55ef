"""Fit a domain's learnt models to its corpus, and save them in formats other tools read.

* the user simulation (``user.json``): Witten-Bell over (a_sys, the user's previous act) that
  backs off to the paper's bigram P(a_usr | a_sys) (``models.user: context``); per system act,
  over (a_sys, the one state variable BIC picks for it on the training dialogues), and the
  previous-act model for acts without one (``models.user: state``, ``world/stateuser.py``);
  or the bigram alone (``models.user: bigram``);
* T, the state transition function: joint changes per (a_sys, a_usr, state) with Witten-Bell
  backoff (``world/change.py``; counts in ``compiled.npz``) to a Bayesian network over
  {f_i, a_sys, a_usr, f'_i} (``transitions.bif``): each f'_i has f_i and a_sys as required
  parents and more that hill climbing picks among {f_j, a_sys, a_usr} and the earlier f'_j; a
  Dirichlet prior (BDeu's plus one pseudo-count on "unchanged") makes parent configurations the
  corpus never shows predict no change.  The f_i are the observed variables and the hidden ones
  the system logs (``models.logged``); the focus variable is set by the subtask in focus;
* G, the subtask transition function: a network over {m, f_i, a_sys, a_usr, m'}
  (``subtasks.bif``);
* ``compiled.npz``: the conditional tables of both networks, for sampling without pgmpy;
* ``manifest.json``: what was fitted from what (hashes of the corpus and the spec), so that
  ``train`` can tell when the models are missing or stale (``models/fitted.py`` reads them
  back);
* the corpus's evidence per parent configuration of each network (``support/...`` in
  ``compiled.npz``), where the fitted world's support ends (``world/learnt.py``).

a_usr is the user act *as recognised*: the system updates its knowledge from what it heard.
BIF cannot hold every character of dialogue-act names, so states are written as safe tokens;
the manifest maps them back.

Held-out figures (``models/heldout.py``): the structures and parameters are first fitted to the
corpus without every 5th dialogue and scored on those; the saved models keep the structures
found there and have their parameters (and counts) estimated on the whole corpus.
"""

from __future__ import annotations

import os
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Collection, Sequence

import numpy as np

from ..errors import SpecError
from ..writers.files import replace_folder, staging_folder, tidy, write_atomic, write_json_atomic
from .recording import NO_ACT, user_acts
from ..domain.model import Domain
from ..world.change import ChangeModel
from ..world.stateuser import StateUser, choose_variables
from ..world.usersim import ContextUser, Recognition
from .corpus import Corpus, Turn, load_corpus
from .heldout import HOLD_OUT, held_out_dialogues, t_figures, user_figures
from .fallback import fit_fallback
from .rules import fit_rules
from .latent_fit import fit_latent_user
from .fitted import (FORMAT, MANIFEST, VERSION, file_hash, inputs_hash, models_status,
                     read_fitted, read_manifest, user_act_names)

SYSTEM, USER, SUBTASK, NEXT_SUBTASK = "a_sys", "a_usr", "m", "next_m"


def next_name(variable: str) -> str:
    return f"next_{variable}"


def _token(text: str, taken: set[str]) -> str:
    base = re.sub(r"[^A-Za-z0-9_]", "_", text) or "_"
    if base[0].isdigit():
        base = "v" + base
    token, k = base, 1
    while token in taken:
        k += 1
        token = f"{base}_{k}"
    taken.add(token)
    return token


@dataclass
class Vocabulary:
    """The states of every network variable, and their BIF-safe tokens."""

    states: dict[str, list[str]]

    def tokens(self) -> dict[str, list[str]]:
        out = {}
        for name, values in self.states.items():
            taken: set[str] = set()
            out[name] = [_token(v, taken) for v in values]
        return out


def t_inputs(domain: Domain) -> list[str]:
    """The state T reads: the observed variables, then the logged hidden ones."""
    logged = list(domain.models.logged) if domain.models else []
    return [v.name for v in domain.observed_variables] + logged


def t_targets(domain: Domain) -> list[str]:
    """The variables T predicts: the inputs except the focus variable (the confidence variable
    included: acts such as Acknowledgement set it)."""
    return [v for v in t_inputs(domain) if v != domain.focus_variable]


def vocabulary(domain: Domain, corpus: Corpus) -> Vocabulary:
    acts = list(dict.fromkeys(list(user_acts(domain)) + list(corpus.user_acts)))
    states: dict[str, list[str]] = {v: list(domain.variable(v).values) for v in t_inputs(domain)}
    states[SYSTEM] = [a.name for a in domain.actions]
    states[USER] = acts
    states[SUBTASK] = [s.name for s in domain.subtasks]
    for name in t_targets(domain):
        states[next_name(name)] = list(domain.variable(name).values)
    states[NEXT_SUBTASK] = list(states[SUBTASK])
    return Vocabulary(states)


MIN_TURNS = 2  # structure search needs at least two rows of data


def check_corpus(corpus: Corpus, vocab: Vocabulary, path: Path) -> None:
    """Enough turns, and every name a turn uses known to the networks: one line otherwise."""
    if len(corpus.turns) < MIN_TURNS:
        raise SpecError("the corpus has too few turns to fit models from", where=str(path),
                        found=f"{len(corpus.turns)} turns", expected=f"at least {MIN_TURNS}")
    for i, turn in enumerate(corpus.turns):
        for field, var, value in (("system_act", SYSTEM, turn.system_act),
                                  ("recognised_act", USER, turn.recognised_act),
                                  ("subtask", SUBTASK, turn.subtask),
                                  ("next_subtask", NEXT_SUBTASK, turn.next_subtask)):
            if value not in vocab.states[var]:
                raise SpecError(f"the corpus names an unknown {field.replace('_', ' ')}",
                                where=f"{path}:{i + 2} {field}", found=value,
                                expected=f"one of the domain's ({len(vocab.states[var])})")


def _rows(domain: Domain, turns: list[Turn], tokens: dict[str, list[str]], vocab: Vocabulary):
    """Turns as network rows (token strings), one per turn, for T and for G."""
    def tok(var: str, value: str) -> str:
        return tokens[var][vocab.states[var].index(value)]

    inputs, observed = t_inputs(domain), [v.name for v in domain.observed_variables]
    targets = t_targets(domain)
    t_rows, g_rows = [], []
    for turn in turns:
        before, after = turn.before_dict(), dict(turn.after)
        common = {v: tok(v, before[v]) for v in inputs}
        common[SYSTEM] = tok(SYSTEM, turn.system_act)
        common[USER] = tok(USER, turn.recognised_act)
        t_row = dict(common)
        for v in targets:
            t_row[next_name(v)] = tok(next_name(v), after[v])
        t_rows.append(t_row)
        # G sees the most recent state, as the world has it when G is drawn: after T, but
        # with the focus variable still naming the subtask the turn was in (the corpus's
        # "after" already names the subtask G moved to, which would give G's answer away)
        g_row = {v: tok(v, before[v] if v == domain.focus_variable else after[v])
                 for v in observed}
        g_row[SYSTEM], g_row[USER] = common[SYSTEM], common[USER]
        g_row[SUBTASK] = tok(SUBTASK, turn.subtask)
        g_row[NEXT_SUBTASK] = tok(NEXT_SUBTASK, turn.next_subtask)
        g_rows.append(g_row)
    return t_rows, g_rows


def support_counts(rows: Sequence[dict[str, str]], parents: Sequence[str],
                   tokens: dict[str, list[str]]) -> np.ndarray:
    """The corpus's evidence for a network's target: per parent configuration (the row order of
    its compiled table: mixed radix over the sorted parents, the last one fastest), the number
    of corpus rows that show it (docs/corpus-format.md, "The support")."""
    sizes = [len(tokens[p]) for p in parents]
    counts = np.zeros(int(np.prod(sizes, dtype=np.int64)), dtype=np.int64)
    position = {p: {t: i for i, t in enumerate(tokens[p])} for p in parents}
    for row in rows:
        r = 0
        for p, size in zip(parents, sizes):
            r = r * size + position[p][row[p]]
        counts[r] += 1
    return counts


def is_counter(values: Sequence[str]) -> bool:
    """Are ``values`` the integers 0, 1, 2, … in order (a counter, whose changes are steps)?"""
    return len(values) > 1 and list(values) == [str(i) for i in range(len(values))]


def _encoded(domain: Domain, turns: list[Turn], vocab: Vocabulary):
    """Turns as ``(a_sys, a_usr heard, inputs before, inputs after)`` value indices."""
    inputs = t_inputs(domain)
    position = {v: {x: i for i, x in enumerate(vocab.states[v])} for v in inputs + [SYSTEM, USER]}
    out = []
    for turn in turns:
        before, after = turn.before_dict(), dict(turn.after)
        out.append((position[SYSTEM][turn.system_act], position[USER][turn.recognised_act],
                    tuple(position[v][before[v]] for v in inputs),
                    tuple(position[v][after[v]] for v in inputs)))
    return out


def user_triples(turns: list[Turn], repeats: Collection[str] = ()) -> list[tuple[str, str, str]]:
    """(system act, the user's previous spoken act, user act) per turn; silent turns and the
    ``repeats`` keep the memory, and each dialogue starts with none (``NO_ACT``)."""
    out, memory, dialogue = [], NO_ACT, None
    for turn in turns:
        if turn.dialogue != dialogue:
            memory, dialogue = NO_ACT, turn.dialogue
        out.append((turn.system_act, memory, turn.user_act))
        if turn.user_act != NO_ACT and turn.user_act not in repeats:
            memory = turn.user_act
    return out


def repeat_acts(turns: list[Turn], confidence: str | None, same_subtask: bool = False
                ) -> list[str]:
    """The user acts after which nothing changes in more than half of their turns: the system's
    act had no effect, because the user said again what they had said (insisted on a request).
    The memory of the context user model skips them.  The confidence variable does not count
    as a change (recognition sets it whenever the user speaks).  ``same_subtask``
    (models.repeat_turns: same_subtask): only the turns in which the subtask stays count; in
    one where G moved, the state changed because the wizard moved, whatever the user said."""
    total: dict[str, int] = {}
    same: dict[str, int] = {}
    for turn in turns:
        w = turn.user_act
        if w == NO_ACT or (same_subtask and turn.next_subtask != turn.subtask):
            continue
        total[w] = total.get(w, 0) + 1
        before, after = turn.before_dict(), dict(turn.after)
        if all(after[v] == before[v] for v in before if v != confidence):
            same[w] = same.get(w, 0) + 1
    return sorted(w for w, n in total.items() if same.get(w, 0) * 2 > n)


def user_quads(turns: list[Turn], repeats: Collection[str] = ()
               ) -> list[tuple[str, str, str, dict[str, str]]]:
    """:func:`user_triples` with the state before each turn (variable name -> value)."""
    return [(a, m, w, t.before_dict())
            for (a, m, w), t in zip(user_triples(turns, repeats), turns)]


def check_families(domain: Domain, acts: list[str]) -> None:
    """A recognition family naming an act the domain's user never says is a spec error."""
    spec = domain.models
    assert spec is not None
    try:
        Recognition(acts, domain.variable(spec.confidence).values if spec.confidence else
                    ("1.0",), spec.families, spec.good, spec.bad)
    except ValueError as exc:
        raise SpecError(str(exc), where=f"{domain.source} models.recognition.families",
                        expected="the user acts of the domain's effects and events") from None


def fit_models(domain: Domain, *, progress=None) -> dict:
    """Fit every part ``domain.models`` asks for; write them and a manifest; return it."""
    spec = domain.models
    if spec is None:
        raise SpecError("the domain declares no learnt models", where=domain.source,
                        expected="a 'models:' section naming a corpus")
    corpus_path, final = Path(spec.corpus), Path(spec.output)
    tidy(final)  # killed fits' staging folders go, even if this fit fails early
    corpus = load_corpus(corpus_path, domain)
    out = staging_folder(final)  # the new set is built aside and swapped in whole at the end
    vocab = vocabulary(domain, corpus)
    check_corpus(corpus, vocab, corpus_path)
    tokens = vocab.tokens()
    manifest = {"format": FORMAT, "version": VERSION, "domain": domain.name,
                "inputs_hash": inputs_hash(domain),
                "corpus": os.path.relpath(corpus_path, final),
                "corpus_hash": file_hash(corpus_path), "states": vocab.states, "tokens": tokens,
                "parts": {}, "seconds": {}}
    started = time.perf_counter()
    held = held_out_dialogues(corpus.dialogue_ids)
    fitting = _Fitting(domain, corpus, held, vocab, tokens, manifest, {}, out,
                       progress or (lambda text: None))
    manifest["held_out"] = {"every": HOLD_OUT, "dialogues": sorted(held),
                            "turns": len(fitting.test)}
    check_families(domain, vocab.states[USER])
    if spec.user:
        fitting.user()
    person = None
    if spec.fallback == "fitted":  # after the user: a latent one's responsibilities weigh it
        person = fit_fallback(fitting)
    if spec.subtask_fallback == "fitted":  # the replay's person: the one fitted above
        fit_rules(fitting, person)
    for network in fitting.networks():
        fitting.network(*network)
    if fitting.arrays:
        arrays = fitting.arrays
        write_atomic(out / "compiled.npz", lambda h: np.savez_compressed(h, **arrays))
        manifest["parts"]["compiled"] = "compiled.npz"
    manifest["seconds"]["total"] = round(time.perf_counter() - started, 3)
    manifest["corpus_summary"] = {"dialogues": corpus.dialogues, "turns": len(corpus.turns),
                                  "user_turns": len(corpus.user_turns)}
    manifest["files"] = {p.name: file_hash(p) for p in sorted(out.iterdir()) if p.is_file()}
    write_json_atomic(out / MANIFEST, manifest)
    replace_folder(out, final)
    return manifest


@dataclass
class _Fitting:
    """One ``fit_models`` call: the corpus, its held-out dialogues, and what is written."""

    domain: Domain
    corpus: Corpus
    held: set
    vocab: Vocabulary
    tokens: dict[str, list[str]]
    manifest: dict
    arrays: dict[str, np.ndarray]
    out: Path
    say: Callable[[str], None]
    responsibilities: Any = None  # latent: the corpus's dialogues x kinds (models/fallback.py)

    @property
    def train(self) -> list[Turn]:
        return [t for t in self.corpus.turns if t.dialogue not in self.held]

    @property
    def test(self) -> list[Turn]:
        return [t for t in self.corpus.turns if t.dialogue in self.held]

    def repeats(self) -> list[str]:
        """The acts the memory skips (:func:`repeat_acts`), judged without the held-out part."""
        spec = self.domain.models
        assert spec is not None
        return repeat_acts(self.train, spec.confidence, spec.repeat_turns == "same_subtask")

    def user(self) -> None:
        """user.json, fitted to the whole corpus; held-out figures from a fit without them."""
        spec = self.domain.models
        assert spec is not None
        kind = spec.user_model
        if kind == "latent":  # as for state: repeats and variables without the held-out part
            repeats = self.repeats() if spec.memory == "pending" else []
            chosen = choose_variables(user_quads(self.train, repeats), t_inputs(self.domain))
            fit_latent_user(self, spec, repeats, chosen, user_quads)
            return
        self.say(f"user simulation: Witten-Bell, {kind} (P(a_usr | a_sys"
                 + {"state": ", a state variable per a_sys or the previous user act",
                    "context": ", previous user act"}.get(kind, "")
                 + (") backing off to P(a_usr | a_sys))" if kind != "bigram" else "))"))
        systems, acts = self.vocab.states[SYSTEM], self.vocab.states[USER]
        # the repeats and the state variables are chosen without the held-out dialogues
        repeats = self.repeats() if kind != "bigram" and spec.memory == "pending" else []
        test_triples = [(systems.index(a), acts.index(m), acts.index(w))
                        for a, m, w in user_triples(self.test, repeats)]
        states = None
        if kind == "state":
            quads = user_quads(self.train, repeats)
            chosen = choose_variables(quads, t_inputs(self.domain))
            held_model: Any = StateUser.fit(quads, systems, acts, chosen, repeats)
            states = [t.before_dict() for t in self.test]
        else:
            held_model = ContextUser.fit(user_triples(self.train, repeats), systems, acts,
                                         repeats)
        bigram = held_model.bigram
        figures = user_figures(bigram if kind == "bigram" else held_model, bigram, test_triples,
                               states)
        self.manifest.setdefault("fidelity", {})["user"] = {"model": kind, **figures,
                                                            "repeats": repeats}
        turns = list(self.corpus.turns)
        if kind == "state":
            model: Any = StateUser.fit(user_quads(turns, repeats), systems, acts, chosen, repeats)
            self.manifest["fidelity"]["user"]["state_variables"] = dict(sorted(chosen.items()))
        else:
            model = ContextUser.fit(user_triples(turns, repeats), systems, acts, repeats)
        self.write_user(model.bigram.to_dict() if kind == "bigram" else model.to_dict())

    def write_user(self, data: dict) -> None:
        write_json_atomic(self.out / "user.json", data)
        self.manifest["parts"]["user"] = "user.json"

    def networks(self) -> list[tuple]:
        """(name, rows, rows for the structure search or None, inputs, targets, required edges,
        persistence) of T's and G's networks, as the spec asks for them.

        Prior knowledge kept whatever the score: a variable's next value depends on its value
        and on the system act; the next subtask on the current one and on what the user said.
        """
        domain, spec = self.domain, self.domain.models
        assert spec is not None
        t_rows, g_rows = _rows(domain, list(self.corpus.turns), self.tokens, self.vocab)
        train_rows = [r for r, t in zip(t_rows, self.corpus.turns) if t.dialogue not in self.held]
        inputs, targets = t_inputs(domain), t_targets(domain)
        networks = []
        if spec.transitions:
            networks.append(("transitions", t_rows, train_rows, inputs + [SYSTEM, USER],
                             [next_name(v) for v in targets],
                             [(e, next_name(v)) for v in targets for e in (v, SYSTEM)],
                             {next_name(v): v for v in targets}))
        if spec.subtask_transitions:
            networks.append(("subtasks", g_rows, None,
                             [SUBTASK] + [v.name for v in domain.observed_variables]
                             + [SYSTEM, USER],
                             [NEXT_SUBTASK], [(SUBTASK, NEXT_SUBTASK), (USER, NEXT_SUBTASK)],
                             {NEXT_SUBTASK: SUBTASK}))
        return networks

    def network(self, name: str, rows, search_rows, net_inputs: list[str],
                net_targets: list[str], required, persistence: dict[str, str]) -> None:
        """Fit one network (with T's joint changes, for the transitions), save it as BIF and
        keep its compiled tables."""
        from .bayesnet import fit_network, save_network  # pgmpy is imported here, lazily

        spec = self.domain.models
        assert spec is not None
        self.say(f"{name}: structure (hill climbing, BDeu) and parameters with pgmpy")
        states = {v: self.tokens[v] for v in net_inputs + net_targets}
        tick = time.perf_counter()
        options = dict(max_indegree=spec.max_indegree, persistence=persistence,
                       equivalent_sample_size=spec.equivalent_sample_size)
        if search_rows is None:
            net = fit_network(rows, states, net_targets, required=required, **options)
        else:  # structure and held-out figures from the training dialogues
            held_net = fit_network(search_rows, states, net_targets, required=required,
                                   target_order=True, **options)
            parents = {t: list(held_net.parents(t)) for t in net_targets}
            net = fit_network(rows, states, net_targets, structure="fixed", parents=parents,
                              **options)
            net.forced_parents.update(held_net.forced_parents)
            self.change(held_net, net, net_targets)
        parts = self.manifest["parts"]
        parts.setdefault("required_edges", {})[name] = [list(e) for e in required]
        self.manifest["seconds"][name] = round(time.perf_counter() - tick, 3)
        save_network(net, self.out / f"{name}.bif", verify=False)  # round trip: tests/models
        parts[name] = {"bif": f"{name}.bif", "targets": net_targets,
                       "parents": {t: list(net.parents(t)) for t in net_targets},
                       "forced_parents": dict(net.forced_parents)}
        for target in net_targets:
            self.arrays[f"{name}/{target}"] = np.asarray(net[target].table, dtype=np.float64)
            self.arrays[f"support/{name}/{target}"] = support_counts(
                rows, sorted(net.parents(target)), self.tokens)

    def change(self, held_net, net, net_targets: list[str]) -> None:
        """T's joint changes with Witten-Bell backoff to ``net``, and T's held-out figures
        (changes and network fitted without the held-out dialogues)."""
        self.say("transitions: joint changes with Witten-Bell backoff; held-out figures")
        domain, vocab, turns = self.domain, self.vocab, self.corpus.turns
        inputs, targets = t_inputs(domain), t_targets(domain)
        index = {v: i for i, v in enumerate(inputs)}
        target_inputs = [index[v] for v in targets]

        def depends(network):
            return {j: [index[p] for p in network.parents(next_name(v)) if p in index]
                    for j, v in enumerate(targets)}

        encoded = _encoded(domain, list(turns), vocab)
        enc_train = [e for e, t in zip(encoded, turns) if t.dialogue not in self.held]
        enc_test = [e for e, t in zip(encoded, turns) if t.dialogue in self.held]
        n_system = len(vocab.states[SYSTEM])
        sizes = [len(vocab.states[v]) for v in targets]
        counters = [is_counter(vocab.states[v]) for v in targets]
        held_change = ChangeModel.fit(enc_train, n_system=n_system,
                                      target_inputs=target_inputs, depends=depends(held_net),
                                      sizes=sizes, counters=counters)
        seen = {tuple(s[i] for i in target_inputs) for e in enc_train for s in (e[2], e[3])}
        self.manifest.setdefault("fidelity", {})["transitions"] = t_figures(
            held_change, held_net, enc_test, inputs=inputs, targets=net_targets,
            network_inputs=inputs + [SYSTEM, USER], seen=seen)
        change = ChangeModel.fit(encoded, n_system=n_system, target_inputs=target_inputs,
                                 depends=depends(net), sizes=sizes, counters=counters)
        self.arrays.update(change.arrays(len(inputs)))
        self.manifest["parts"]["change"] = {"inputs": inputs, "targets": targets,
                                            "changes": len(change.changes),
                                            "contexts": [len(level) for level in change.levels]}


__all__ = ["fit_models", "models_status", "read_fitted", "read_manifest", "NO_ACT", "FORMAT",
           "MANIFEST", "VERSION", "file_hash", "inputs_hash", "user_act_names"]
