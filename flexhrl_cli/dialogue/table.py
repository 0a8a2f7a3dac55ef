"""Table VI's numbers as plain data (rendering belongs to ``flexhrl_cli/render``): per question,
mean ± sample standard deviation under flexible and strict control, and a two-sided Wilcoxon
signed-rank test over *paired* sessions.

Pairing and which sessions count
--------------------------------
Sessions are grouped by domain (``meta.domain``; :func:`reports_by_domain`) and, within one, by
user (names compared as profiles do: case and spacing ignored).  Per user and control the
latest *rated* session (by its start time; one with at least one answer) is used, so every
person counts once per control and a later session whose questionnaire was skipped loses no
rating.  A pair is one user's flexible and strict session.  Means and standard deviations use
every user's chosen session under that control (also users who played only one control); the
tests use pairs only.  Per question, a pair counts when both sessions answered it.  The
questions are those the sessions asked (the domain's questionnaire), in order.

Overall ("All" row): with ``overall="answers"`` (the default) all answers are pooled, and each
(user, question) answered in both sessions of a pair is one paired observation; with
``overall="users"`` each pair contributes one observation, the mean of its answers.

The test is ``scipy.stats.wilcoxon(flexible, strict, zero_method="wilcox",
alternative="two-sided")`` with scipy's default ``method`` ("auto"); ``zero_method="wilcox"``
drops pairs whose difference is zero.  With fewer than two pairs, or when every difference is
zero, no test is run: ``p`` is None and ``reason`` says why.
"""

from __future__ import annotations

import functools
import math
import statistics
import warnings
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

from ..errors import UsageError
from .profile import user_key
from .questionnaire import CONTROLS, QUESTIONNAIRE, Item, Session

TEST_NAME = "two-sided Wilcoxon signed-rank test (scipy.stats.wilcoxon)"
ZERO_METHOD = "wilcox"
METHOD = "auto"  # scipy's default: exact, permutation or normal approximation by sample


@dataclass(frozen=True)
class Summary:
    """Mean and sample standard deviation (ddof=1) of ``n`` ratings (None when undefined)."""

    mean: float | None
    std: float | None
    n: int


@dataclass(frozen=True)
class WilcoxonResult:
    """A paired test of flexible against strict; ``p`` is None (with ``reason``) if not run."""

    statistic: float | None
    p: float | None
    n_pairs: int
    n_nonzero: int  # pairs with a non-zero difference (the ones zero_method="wilcox" keeps)
    mean_difference: float | None  # flexible - strict, over the pairs
    reason: str | None = None
    note: str | None = None  # warnings scipy gave, if any
    zero_method: str = ZERO_METHOD
    method: str = METHOD
    alternative: str = "two-sided"


@dataclass(frozen=True)
class ReportRow:
    id: str  # Q1..Q9, or "All"
    text: str
    flexible: Summary
    strict: Summary
    test: WilcoxonResult


@dataclass(frozen=True)
class ReportTable:
    """Table VI as data: one row per question and the overall row."""

    rows: tuple[ReportRow, ...]
    overall: ReportRow
    sessions: int  # sessions given
    used: int  # sessions used (the latest per user and control)
    users: int
    pairs: tuple[str, ...]  # the users with both a flexible and a strict session
    unpaired: tuple[str, ...]  # users with only one of them
    overall_unit: str  # "answers" or "users"
    domain: str = ""
    files: tuple[str, ...] = ()  # the sessions used (their files, when loaded from one)
    unrated: int = 0  # sessions given whose questionnaire was skipped
    test: str = TEST_NAME
    zero_method: str = ZERO_METHOD
    method: str = METHOD
    std_ddof: int = 1

    def to_json(self) -> dict[str, Any]:
        def row(r: ReportRow) -> dict[str, Any]:
            return {"id": r.id, "text": r.text, "flexible": vars(r.flexible),
                    "strict": vars(r.strict), "test": vars(r.test)}
        return {"domain": self.domain, "files": list(self.files), "unrated": self.unrated,
                "test": self.test, "zero_method": self.zero_method, "method": self.method,
                "std_ddof": self.std_ddof, "overall_unit": self.overall_unit,
                "sessions": self.sessions, "used": self.used, "users": self.users,
                "pairs": list(self.pairs), "unpaired": list(self.unpaired),
                "rows": [row(r) for r in self.rows], "overall": row(self.overall)}


def summarize(values: Sequence[float]) -> Summary:
    n = len(values)
    if n == 0:
        return Summary(None, None, 0)
    mean = statistics.fmean(values)
    std = statistics.stdev(values) if n >= 2 else None
    return Summary(mean, std, n)


def wilcoxon_test(flexible: Sequence[float], strict: Sequence[float]) -> WilcoxonResult:
    """The two-sided signed-rank test of paired ratings, or the reason it cannot be run."""
    if len(flexible) != len(strict):
        raise ValueError("paired samples must have the same length")
    n = len(flexible)
    diffs = [f - s for f, s in zip(flexible, strict)]
    nonzero = sum(1 for d in diffs if d != 0)
    mean_diff = statistics.fmean(diffs) if diffs else None
    if n < 2:
        return WilcoxonResult(None, None, n, nonzero, mean_diff,
                              reason=f"fewer than 2 pairs ({n})")
    if nonzero == 0:
        return WilcoxonResult(None, None, n, 0, mean_diff,
                              reason="all differences are zero")
    statistic, p, note = _scipy_wilcoxon(tuple(map(float, flexible)), tuple(map(float, strict)))
    if math.isnan(p):
        return WilcoxonResult(None, None, n, nonzero, mean_diff,
                              reason="scipy returned no p-value", note=note)
    return WilcoxonResult(statistic, p, n, nonzero, mean_diff, note=note)


@functools.lru_cache(maxsize=1024)
def _scipy_wilcoxon(flexible: tuple[float, ...],
                    strict: tuple[float, ...]) -> tuple[float, float, str | None]:
    """``(statistic, p, warnings)``; cached, since scipy's default method is deterministic but
    slow for small samples with ties (an exhaustive permutation test)."""
    from scipy.stats import wilcoxon  # lazily: scipy is slow to import

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = wilcoxon(flexible, strict, zero_method=ZERO_METHOD, alternative="two-sided")
    note = "; ".join(sorted({str(w.message) for w in caught})) or None
    return float(result.statistic), float(result.pvalue), note


def latest_sessions(sessions: Iterable[Session]) -> dict[str, dict[str, Session]]:
    """user key -> control -> the latest rated session (ties: the later one given wins)."""
    chosen: dict[str, dict[str, Session]] = {}
    for session in sessions:
        if not session.rated:
            continue
        per_user = chosen.setdefault(user_key(session.user), {})
        old = per_user.get(session.control)
        if old is None or session.started_at >= old.started_at:
            per_user[session.control] = session
    return chosen


def reports_by_domain(sessions: Iterable[Session], overall: str = "answers",
                      domain: str | None = None) -> dict[str, ReportTable]:
    """One table per domain (``meta.domain``), or only ``domain``'s (``UsageError`` when no
    session is of it)."""
    groups: dict[str, list[Session]] = {}
    for session in sessions:
        groups.setdefault(session.domain, []).append(session)
    if domain is not None:
        if domain not in groups:
            raise UsageError("no session of this domain", found=domain,
                             expected=" or ".join(sorted(map(repr, groups))) or "sessions")
        groups = {domain: groups[domain]}
    return {name: report(group, overall, name) for name, group in sorted(groups.items())}


def report(sessions: Iterable[Session], overall: str = "answers",
           domain: str = "") -> ReportTable:
    """Table VI's numbers for ``sessions`` (see the module's notes on pairing)."""
    if overall not in ("answers", "users"):
        raise UsageError("unknown unit for the overall row", found=overall,
                         expected="'answers' or 'users'")
    sessions = list(sessions)
    chosen = latest_sessions(sessions)
    keys = sorted(chosen)
    paired = [k for k in keys if len(chosen[k]) == 2]
    unpaired = [k for k in keys if len(chosen[k]) == 1]
    used = sorted((s for k in keys for s in chosen[k].values()), key=lambda s: s.started_at)
    items = _items(used)
    ids = tuple(item.id for item in items)

    def name(key: str) -> str:
        per_user = chosen[key]
        return max(per_user.values(), key=lambda s: s.started_at).user

    rows = []
    for item in items:
        flex, strict = _paired_ratings(chosen, paired, (item.id,))
        rows.append(ReportRow(item.id, item.text,
                              summarize(_ratings(chosen, keys, "flexible", item.id)),
                              summarize(_ratings(chosen, keys, "strict", item.id)),
                              wilcoxon_test(flex, strict)))
    overall_row = (_pooled_answers(chosen, keys, paired, ids) if overall == "answers"
                   else _user_means(chosen, keys, paired, ids))
    return ReportTable(rows=tuple(rows), overall=overall_row, sessions=len(sessions),
                       used=len(used), users=len(keys),
                       pairs=tuple(name(k) for k in paired),
                       unpaired=tuple(name(k) for k in unpaired), overall_unit=overall,
                       domain=domain, files=tuple(s.source or "" for s in used),
                       unrated=sum(1 for s in sessions if not s.rated))


def _items(used: Sequence[Session]) -> tuple[Item, ...]:
    """The questions the used sessions asked (the latest text of each), by number."""
    texts: dict[str, str] = {}
    for session in used:
        texts.update((q.id, q.text) for q in session.questions)
    if not texts:
        return QUESTIONNAIRE
    return tuple(Item(k, texts[k]) for k in sorted(texts, key=lambda k: int(k[1:])))


_Chosen = dict[str, dict[str, Session]]


def _ratings(chosen: _Chosen, keys: list[str], control: str, question: str) -> list[float]:
    """Every chosen session's rating of ``question`` under ``control``, paired or not."""
    return [float(chosen[k][control].answers[question]) for k in keys
            if control in chosen[k] and question in chosen[k][control].answers]


def _paired_ratings(chosen: _Chosen, paired: list[str],
                    questions: Iterable[str]) -> tuple[list[float], list[float]]:
    """(flexible, strict) ratings, pair by pair, question by question, where both answered."""
    flex, strict = [], []
    for k in paired:
        f, s = chosen[k]["flexible"].answers, chosen[k]["strict"].answers
        for q in questions:
            if q in f and q in s:
                flex.append(float(f[q]))
                strict.append(float(s[q]))
    return flex, strict


def _pooled_answers(chosen: _Chosen, keys: list[str], paired: list[str],
                    ids: Sequence[str]) -> ReportRow:
    """The overall row over all answers pooled (``overall="answers"``)."""
    all_flex = [v for q in ids for v in _ratings(chosen, keys, "flexible", q)]
    all_strict = [v for q in ids for v in _ratings(chosen, keys, "strict", q)]
    test = wilcoxon_test(*_paired_ratings(chosen, paired, ids))
    if len(paired) < 2 and test.p is not None:  # one person's answers are no comparison
        test = WilcoxonResult(None, None, test.n_pairs, test.n_nonzero, test.mean_difference,
                              reason=f"fewer than 2 paired users ({len(paired)})")
    return ReportRow("All", "All answers pooled", summarize(all_flex), summarize(all_strict),
                     test)


def _user_mean(session: Session, only: Iterable[str]) -> float | None:
    values = [session.answers[q] for q in only if q in session.answers]
    return statistics.fmean(values) if values else None


def _user_means(chosen: _Chosen, keys: list[str], paired: list[str],
                ids: Sequence[str]) -> ReportRow:
    """The overall row over each user's mean answer (``overall="users"``)."""
    means = {c: [m for k in keys if c in chosen[k]
                 for m in [_user_mean(chosen[k][c], ids)] if m is not None] for c in CONTROLS}
    mean_flex: list[float] = []
    mean_strict: list[float] = []
    for k in paired:
        f, s = chosen[k]["flexible"], chosen[k]["strict"]
        both = [q for q in ids if q in f.answers and q in s.answers]
        if both:
            mean_flex.append(_user_mean(f, both))  # type: ignore[arg-type]
            mean_strict.append(_user_mean(s, both))  # type: ignore[arg-type]
    return ReportRow("All", "Mean answer per user", summarize(means["flexible"]),
                     summarize(means["strict"]), wilcoxon_test(mean_flex, mean_strict))
