"""What ``flexhrl evaluate`` computes: a saved policy's greedy dialogues, with 95 % intervals.

Success is a proportion: its interval is Wilson's score interval (right at 0 % and 100 %, where
the normal approximation collapses to a point). The dialogue reward, the length and the flexible
transitions are means: their intervals are Student t intervals over the dialogues. A threshold
(``--min-success``) is checked against the point estimate, inclusively. Nothing here prints.

``Evaluation.as_dict`` is what ``evaluate --json`` prints (``flexhrl-evaluation``, version 1):
its fields are in docs/evaluation-format.md and the JSON Schema shipped beside this module,
``evaluation.schema.json`` (``SCHEMA``).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from .. import __version__
from ..errors import PolicyFileError, UsageError
from ..readers import read_bytes
from ..readers.limits import MAX_NPZ_BYTES
from ..domain.model import Domain
from .bootstrap import Z

LEVEL = 0.95
FORMAT, VERSION = "flexhrl-evaluation", 1
SCHEMA = Path(__file__).with_name("evaluation.schema.json")


def _z(level: float) -> float:
    from statistics import NormalDist

    return NormalDist().inv_cdf(0.5 + level / 2)


def wilson_interval(successes: int, n: int, level: float = LEVEL) -> tuple[float, float]:
    """Wilson's score interval for a proportion of ``successes`` in ``n`` trials."""
    if n <= 0:
        return 0.0, 1.0
    z = _z(level)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def t_interval(values: Sequence[float], level: float = LEVEL) -> tuple[float, float, float]:
    """(mean, low, high): a Student t interval for the mean (the mean itself when n < 2)."""
    x = np.asarray(values, dtype=float)
    if len(x) == 0:
        return math.nan, math.nan, math.nan
    mean = float(x.mean())
    if len(x) < 2:
        return mean, mean, mean
    from scipy import stats

    half = float(stats.t.ppf(0.5 + level / 2, len(x) - 1)) * float(x.std(ddof=1)) / math.sqrt(
        len(x))
    return mean, mean - half, mean + half


@dataclass
class Evaluation:
    domain: str
    policy: str
    control: str
    world: str
    seed: int
    dialogues: int
    successes: int
    rewards: list[float]
    lengths: list[int]
    flexible: list[int]
    min_success: float | None = None
    sha256: str = ""
    overrides: tuple[str, ...] = ()  # the --set of this run
    changes: tuple[str, ...] = ()  # those world knobs that differ from the policy's training
    trained_with: tuple[str, ...] = ()  # the policy's own --set
    support: tuple[int, int] | None = None  # learnt world: (steps, steps off the support)
    spec_hash: str = ""  # the domain's, as a policy file records it
    corpus: object = None  # --bootstrap: the reward's CorpusInterval (experiment.bootstrap)
    bootstrap_dialogues: int = 0
    against: "Evaluation | None" = None  # --against: the other policy, the same dialogues' run
    lead_corpus: object = None  # --against with --bootstrap: the lead's CorpusInterval

    @property
    def success_rate(self) -> float:
        return self.successes / self.dialogues if self.dialogues else 0.0

    @property
    def passed(self) -> bool | None:
        """None without a threshold; else whether the success rate reaches it."""
        return None if self.min_success is None else self.success_rate >= self.min_success

    def as_dict(self) -> dict:
        low, high = wilson_interval(self.successes, self.dialogues)

        def mean(values):
            m, lo, hi = t_interval(values)
            return {"mean": round(m, 6), "low": round(lo, 6), "high": round(hi, 6),
                    "std": round(float(np.std(values, ddof=1)), 6) if len(values) > 1 else 0.0}

        return {
            "format": FORMAT, "version": VERSION,
            "flexhrl": __version__, "domain": self.domain, "spec_hash": self.spec_hash,
            "policy": self.policy,
            "policy_sha256": self.sha256, "control": self.control, "world": self.world,
            "seed": self.seed, "dialogues": self.dialogues, "level": LEVEL,
            "success": {"rate": round(self.success_rate, 6), "successes": self.successes,
                        "low": round(low, 6), "high": round(high, 6), "interval": "wilson"},
            "reward": mean(self.rewards), "length": mean(self.lengths),
            "flexible_transitions": mean(self.flexible),
            "means_interval": "student t over the dialogues",
            "min_success": self.min_success, "passed": self.passed,
            "set": list(self.overrides), "trained_with": list(self.trained_with),
            "world_changes": list(self.changes),
            **({"support": support_dict(*self.support)} if self.support is not None else {}),
            **({"corpus_interval": self._corpus(self.corpus)} if self.corpus is not None
               else {}),
            **({"against": self.against.against_dict(), "lead": self.lead_dict()}
               if self.against is not None else {}),
        }

    def _corpus(self, interval) -> dict:
        return {"refits": len(interval.replicates), "dialogues": self.bootstrap_dialogues,
                **interval.as_dict()}

    def against_dict(self) -> dict:
        """This evaluation as ``against`` (the other policy of ``--against``): its own fields."""
        data = self.as_dict()
        return {k: data[k] for k in AGAINST if k in data}

    def lead_dict(self) -> dict:
        """``--against``: this policy's reward minus the other's, with the dialogues' Welch
        interval and (``--bootstrap``) the corpus interval; which of the two is ahead is judged
        by an interval holding every chance measured: the dialogues' (Welch) alone, or with
        ``--bootstrap`` lead ± 1.96 × √(corpus sd² + the dialogues' standard error²)."""
        assert self.against is not None
        mean, low, high = welch_interval(self.rewards, self.against.rewards)
        ends, by = (low, high), "the dialogues"
        if self.lead_corpus is not None:
            se = welch_se(self.rewards, self.against.rewards)
            half = Z * math.sqrt(self.lead_corpus.sd ** 2 + se ** 2)
            ends, by = (mean - half, mean + half), "the dialogues and the corpus"
        return {"mean": round(mean, 6), "low": round(low, 6), "high": round(high, 6),
                "interval": "welch t over the dialogues",
                **({"corpus_interval": self._corpus(self.lead_corpus)}
                   if self.lead_corpus is not None else {}),
                "judged": {"by": by, "low": round(ends[0], 6), "high": round(ends[1], 6)},
                "verdict": "policy" if ends[0] > 0 else "against" if ends[1] < 0
                else "unsettled"}


AGAINST = ("policy", "policy_sha256", "control", "success", "reward", "length",
           "flexible_transitions", "trained_with", "world_changes", "support", "corpus_interval")


def welch_se(first: Sequence[float], second: Sequence[float]) -> float:
    """The standard error of mean(first) - mean(second), each sample's variance ddof 1 (0
    for a sample of one)."""
    return math.sqrt(sum(float(np.var(x, ddof=1)) / len(x) if len(x) > 1 else 0.0
                         for x in (first, second)))


def welch_interval(first: Sequence[float], second: Sequence[float],
                   level: float = LEVEL) -> tuple[float, float, float]:
    """(difference, low, high): Welch's t interval for mean(first) - mean(second); the
    difference itself when either has fewer than two values or neither varies."""
    a, b = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    diff = float(a.mean() - b.mean())
    if len(a) < 2 or len(b) < 2:
        return diff, diff, diff
    va, vb = float(a.var(ddof=1)) / len(a), float(b.var(ddof=1)) / len(b)
    if va + vb == 0.0:
        return diff, diff, diff
    from scipy import stats

    df = (va + vb) ** 2 / (va * va / (len(a) - 1) + vb * vb / (len(b) - 1))
    half = float(stats.t.ppf(0.5 + level / 2, df)) * math.sqrt(va + vb)
    return diff, diff - half, diff + half


def evaluate_policy(domain: Domain, policy: Path, *, dialogues: int = 200, seed: int = 0,
                    world: str | None = None, min_success: float | None = None,
                    progress=None, overrides: Sequence[str] = (), bootstrap: int = 0,
                    bootstrap_dialogues: int = 500, against: Path | None = None,
                    jobs: int = 1) -> Evaluation:
    """Run ``dialogues`` greedy dialogues of the saved ``policy`` (no learning).

    ``overrides``: the ``--set`` the domain was loaded with; the world knobs among them may
    differ from the policy's training (``load_policy``), and the result records them.
    ``against``: another saved policy of the domain, run for as many dialogues in the same world
    after the first from the same generator; the result's ``lead`` is the first's reward minus
    its. ``bootstrap`` > 0 (learnt world): afterwards, from the same generator, the reward's
    corpus interval over that many refitted worlds (``experiment.bootstrap``), both policies
    run in the same refitted worlds from the same seeds when there are two, in ``jobs``
    processes (the same figures on any number)."""
    from .policy import read_policy_info
    from .runs import default_world, ensure_models

    if dialogues < 1:
        raise UsageError("at least one dialogue", where="--dialogues", found=dialogues)
    if min_success is not None and not 0.0 <= min_success <= 1.0:
        raise UsageError("not a success rate", where="--min-success", found=min_success,
                         expected="a number from 0 to 1, e.g. 0.9")
    if bootstrap == 1 or bootstrap < 0:
        raise UsageError("a corpus interval needs at least two refitted worlds",
                         where="--bootstrap", found=bootstrap, expected="0 (none) or 2 or more")
    if bootstrap_dialogues < 1:
        raise UsageError("at least one dialogue", where="--bootstrap-dialogues",
                         found=bootstrap_dialogues)
    info = read_policy_info(policy)
    other = read_policy_info(against) if against is not None else None
    world = world or info.meta.get("world") or default_world(domain)
    if bootstrap and world != "learnt":
        raise UsageError("the corpus interval refits the learnt world's models",
                         where="--bootstrap", found=f"{bootstrap} with --world {world}",
                         expected="--world learnt, or no --bootstrap")
    if world == "learnt":
        if domain.models is None:
            raise UsageError("the domain has no 'models:' section, so no learnt world",
                             where="--world", found=world, expected="declared")
        ensure_models(domain, progress)
    rng = np.random.default_rng(seed)  # the run's one generator: dialogues, then any refits
    runs = [_greedy(domain, policy, info, rng, world, dialogues, overrides)]
    if against is not None:
        runs.append(_greedy(domain, against, other, rng, world, dialogues, overrides))
    each = list(zip((policy, against), (info, other), runs))  # (path, its info, its run)
    corpus: list = [None] * len(runs)
    if bootstrap:
        from .bootstrap import paired_intervals

        def refitted(done: int, total: int) -> None:
            if progress is not None:
                progress(f"corpus interval: {done} of {total} refitted worlds")

        corpus = paired_intervals(domain, [(path, i.control, float(np.mean(r["rewards"])))
                                           for path, i, r in each],
                                  bootstrap, bootstrap_dialogues, rng, overrides=overrides,
                                  progress=refitted, jobs=jobs)
    results = [Evaluation(domain.name, str(path), i.control, world, seed, dialogues,
                          min_success=min_success if path is policy else None,
                          overrides=tuple(overrides),
                          trained_with=tuple(i.meta.get("overrides") or ()),
                          spec_hash=domain.spec_hash, corpus=interval,
                          bootstrap_dialogues=bootstrap_dialogues if bootstrap else 0, **r)
               for (path, i, r), interval in zip(each, corpus)]
    if against is not None:
        from .bootstrap import lead_interval

        results[0].against = results[1]
        if bootstrap:
            results[0].lead_corpus = lead_interval(corpus[0], corpus[1])
    return results[0]


def _greedy(domain: Domain, policy: Path, info, rng: np.random.Generator, world: str,
            dialogues: int, overrides: Sequence[str]) -> dict:
    """``policy``'s ``dialogues`` greedy dialogues in ``world`` from ``rng``: the Evaluation
    fields they give."""
    from .policy import load_policy
    from .train import make_learner

    learner, env = make_learner(domain, info.control, rng, world=world)
    loaded = load_policy(policy, learner, domain, overrides=overrides)
    wins, rewards, lengths, flexible = 0, [], [], []
    for _ in range(dialogues):
        episode = learner.run_episode(0.0, learn=False)
        wins += bool(episode.success)
        rewards.append(float(episode.reward))
        lengths.append(int(episode.steps))
        flexible.append(int(episode.case1 + episode.case2))
    digest = hashlib.sha256(read_bytes(policy, what="policy file", error=PolicyFileError,
                                       max_bytes=MAX_NPZ_BYTES)).hexdigest()
    tally = env.support_tally() if hasattr(env, "support_tally") else None
    return {"successes": wins, "rewards": rewards, "lengths": lengths, "flexible": flexible,
            "sha256": digest, "changes": loaded.changes, "support": tally}


def support_dict(steps: int, off: int) -> dict:
    """A learnt world's support tally as JSON: the steps, those off the support, their share."""
    return {"steps": steps, "off_support": off, "share": round(off / steps, 6) if steps else 0.0}
