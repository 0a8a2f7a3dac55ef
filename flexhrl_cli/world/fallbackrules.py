"""G's declared rules with probabilities fitted to the corpus, read back
(``models.subtask_fallback: fitted``).

``flexhrl fit`` writes rules.json (``models/rules.py``: per declared rule of ``transitions:``
its declared and fitted probability).  Where the fitted G lacks the evidence, and in the
declared steps off the support, the learnt world asks the declared rules with these
probabilities (``declared.rules_with``); docs/corpus-format.md, "G's rules off the support".
"""

from __future__ import annotations

from typing import Any

from ..domain.model import Domain
from .fallbackperson import fitted_part

FORMAT, VERSION, FILE = "flexhrl-rules", 1, "rules.json"

__all__ = ["FILE", "FORMAT", "VERSION", "probabilities_of", "fallback_rules"]


def probabilities_of(doc: Any, domain: Domain) -> tuple[float, ...]:
    """One probability per declared G rule from rules.json ``doc``; ValueError when it is not
    such a document for this domain."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise ValueError(f"not a {FORMAT} version {VERSION} document")
    items = doc.get("rules")
    if not isinstance(items, list) or len(items) != len(domain.transitions):
        raise ValueError("rules: one entry per declared G rule expected")
    out = []
    for i, (item, rule) in enumerate(zip(items, domain.transitions)):
        p = item.get("probability") if isinstance(item, dict) else None
        if not isinstance(item, dict) or item.get("index") != i or item.get("to") != rule.target \
                or isinstance(p, bool) or not isinstance(p, (int, float)) or not 0.0 <= p <= 1.0:
            raise ValueError(f"rules[{i}]: the rule to '{rule.target}' with a probability in "
                             f"[0, 1] expected")
        out.append(float(p))
    return tuple(out)


def fallback_rules(domain: Domain, doc: Any) -> tuple[float, ...] | None:
    """G's rules' fitted probabilities (``models.subtask_fallback: fitted``) from rules.json
    ``doc``, else None (the declared rules as written); SpecError: no such document for this
    domain."""
    spec = domain.models
    if spec is None or spec.subtask_fallback != "fitted":
        return None
    return fitted_part(domain, doc, FILE, "fitted G rules", probabilities_of,
                       "the fitted G rules are missing")
