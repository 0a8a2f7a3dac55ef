"""The fallback person's fitted event rates, read back (``models.fallback: fitted``).

``flexhrl fit`` writes fallback.json (``models/fallback.py``: per declared event its declared
and fitted probability, pooled over the corpus and, for the latent user model, per kind).
Off the support the learnt world runs the declared events with these probabilities
(``declared.events_with``); docs/corpus-format.md, "The fallback person".
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, TypeVar

from ..domain.model import Domain
from ..errors import SpecError

FORMAT, VERSION, FILE = "flexhrl-fallback", 1, "fallback.json"

__all__ = ["FILE", "FORMAT", "VERSION", "rates_of", "fallback_rates", "fitted_part"]
T = TypeVar("T")


def _probabilities(items: Any, domain: Domain, where: str) -> tuple[float, ...]:
    if not isinstance(items, list) or len(items) != len(domain.events):
        raise ValueError(f"{where}: one entry per declared event expected")
    out = []
    for i, (item, event) in enumerate(zip(items, domain.events)):
        p = item.get("probability") if isinstance(item, dict) else None
        if not isinstance(item, dict) or item.get("index") != i or item.get("name") != event.name \
                or isinstance(p, bool) or not isinstance(p, (int, float)) or not 0.0 <= p <= 1.0:
            raise ValueError(f"{where}[{i}]: the event '{event.name}' with a probability in "
                             f"[0, 1] expected")
        out.append(float(p) if item.get("fitted") else float(event.probability))
    return tuple(out)


def rates_of(doc: Any, domain: Domain) -> tuple[tuple[float, ...], list[tuple[float, ...]]]:
    """(the pooled rates, per kind the kind's rates or []) of fallback.json ``doc``, one per
    declared event; ValueError when it is not such a document for this domain."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise ValueError(f"not a {FORMAT} version {VERSION} document")
    pooled = _probabilities(doc.get("events"), domain, "events")
    kinds = doc.get("kinds")
    if kinds is None:
        return pooled, []
    if not isinstance(kinds, list) or not kinds:
        raise ValueError("kinds: a list of kinds or null expected")
    return pooled, [_probabilities(k.get("events") if isinstance(k, dict) else None, domain,
                                   f"kinds[{j}].events") for j, k in enumerate(kinds)]


def fallback_rates(domain: Domain, doc: Any
                   ) -> tuple[tuple[float, ...], list[tuple[float, ...]]] | None:
    """The fallback person's rates (pooled, per kind) of ``models.fallback: fitted`` from
    fallback.json ``doc``, else None (the declared events as written); SpecError: no such
    document for this domain."""
    spec = domain.models
    if spec is None or spec.fallback != "fitted":
        return None
    return fitted_part(domain, doc, FILE, "fitted fallback person", rates_of,
                       "the fitted fallback person is missing")


def fitted_part(domain: Domain, doc: Any, file: str, what: str,
                parse: Callable[[Any, Domain], T], missing: str) -> T:
    """``parse(doc, domain)`` of the fitted models' file ``file`` (its document ``doc``, None
    when missing); SpecError naming the file: ``missing``, or ``what`` is unreadable (not one
    for this domain: ``parse``'s ValueError)."""
    assert domain.models is not None
    where = str(Path(domain.models.output) / file)
    if doc is None:
        raise SpecError(missing, where=where,
                        expected=f"run: flexhrl fit {domain.source}")
    try:
        return parse(doc, domain)
    except (ValueError, TypeError, AttributeError) as exc:
        raise SpecError(f"{what} is unreadable: {exc}", where=where,
                        expected=f"run: flexhrl fit {domain.source}") from None
