"""``flexhrl fit``'s part for ``models.user: latent``: the corpus's dialogues encoded for EM
(``models/latent.py``), the held-out mixture likelihood, and user.json (world/latentuser.py)."""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from .heldout import user_figures
from .latent import SEED, fit_latent, mixture_log_likelihood, posterior

SYSTEM, USER = "a_sys", "a_usr"


def _dialogues(turns, repeats, systems, acts, quads_of) -> list[list[tuple]]:
    """The turns' (a_sys, memory, a_usr, state before) as indices, grouped by dialogue."""
    out: list[list[tuple]] = []
    last = None
    for turn, (a, m, w, before) in zip(turns, quads_of(turns, repeats)):
        if turn.dialogue != last:
            out.append([])
            last = turn.dialogue
        out[-1].append((systems.index(a), acts.index(m), acts.index(w), before))
    return out


def fit_latent_user(fitting: Any, spec: Any, repeats: list[str], chosen: dict[str, str],
                    user_quads: Callable) -> None:
    """Fit the latent user model of ``spec.kinds`` kinds (base: the state model, its
    ``repeats`` and state variables ``chosen`` on the training dialogues; ``user_quads`` is
    fit.py's); write user.json and the manifest's ``fidelity.user``."""
    k = spec.kinds
    fitting.say(f"user simulation: {k} latent kinds of person per dialogue (EM), each "
                f"Witten-Bell over a state variable per a_sys or the previous user act")
    systems, acts = fitting.vocab.states[SYSTEM], fitting.vocab.states[USER]
    train, test = fitting.train, fitting.test
    variables = {systems.index(a): v for a, v in chosen.items()}
    repeat_ix = [acts.index(w) for w in repeats]
    rng = np.random.default_rng(SEED)  # the fit's one Generator: both EM fits draw from it
    held_dialogues = _dialogues(train, repeats, systems, acts, user_quads)
    held_model = fit_latent(held_dialogues, k, systems, acts, variables, repeat_ix, "state",
                            rng)
    test_dialogues = _dialogues(test, repeats, systems, acts, user_quads)
    triples = [(a, m, w) for turns in test_dialogues for a, m, w, _ in turns]
    bigram = user_figures(held_model.pooled.bigram, held_model.pooled.bigram, triples)
    ll = mixture_log_likelihood(held_model, test_dialogues)
    fitting.manifest.setdefault("fidelity", {})["user"] = {
        "model": "latent", "turns": len(triples),
        "log_likelihood": round(ll, 4) if triples else None,
        "bigram_log_likelihood": bigram["bigram_log_likelihood"], "repeats": repeats,
        "state_variables": dict(sorted(chosen.items())), "kinds": k,
        "held_out_weights": [round(w, 4) for w in held_model.weights],
        "held_out_em": held_model.em}
    dialogues = _dialogues(list(fitting.corpus.turns), repeats, systems, acts, user_quads)
    model = fit_latent(dialogues, k, systems, acts, variables, repeat_ix, "state", rng)
    fitting.responsibilities = posterior(model, dialogues)  # for a fitted fallback per kind
    fitting.manifest["fidelity"]["user"]["weights"] = [round(w, 4) for w in model.weights]
    fitting.write_user(model.to_dict())


__all__ = ["fit_latent_user"]
