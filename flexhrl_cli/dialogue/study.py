"""A user study (the paper's Table VI): each participant plays both robots, in a
counterbalanced order, and rates each one.

The two conditions are two policy files of one domain, one flexible and one strict ("A" is the
first given, "B" the second).  Participants alternate between the orders AB and BA in the order
they first come (the sessions folder says who came before); a participant who comes back keeps
their order.  Every session file says the study's participant, order, position and condition
(``meta.study``), and is filed under the participant, so ``flexhrl report`` pairs them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..domain.model import Domain
from ..errors import UsageError
from ..experiment.policy import read_policy_info
from .play import PlayResult, Read, Write, check_playable, check_writable, play
from .profile import user_key
from .questionnaire import load_sessions, sessions_dir

CONDITIONS = ("A", "B")


@dataclass(frozen=True)
class Condition:
    name: str      # "A" or "B"
    policy: Path
    control: str   # flexible or strict (read from the policy file)


def conditions(domain: Domain, policies: list[Path]) -> tuple[Condition, Condition]:
    """The study's two conditions; ``UsageError`` unless one policy is flexible and one strict,
    both of ``domain``."""
    if len(policies) != 2:
        raise UsageError("a study compares two policies", found=f"{len(policies)} --policy",
                         expected="--policy A.npz --policy B.npz")
    out = []
    for name, path in zip(CONDITIONS, policies):
        info = read_policy_info(path)
        if info.domain != domain.name:
            raise UsageError("the policy is of another domain", where=str(path),
                             found=info.domain, expected=domain.name)
        out.append(Condition(name, Path(path), info.control))
    if {c.control for c in out} != {"flexible", "strict"}:
        raise UsageError("the two policies must be one flexible and one strict",
                         found=" and ".join(c.control for c in out),
                         expected="flexible and strict (Table VI compares them)")
    return out[0], out[1]


def order_for(participant: str, domain: Domain, data_dir: Path | None) -> str:
    """"AB" or "BA": a returning participant's own order, else alternating by arrival."""
    folder = sessions_dir(data_dir)
    seen: dict[str, str] = {}  # participant key -> order, in order of arrival
    if folder.is_dir():
        for session in sorted(load_sessions(folder), key=lambda s: s.started_at):
            study = session.meta.get("study")
            if session.domain != domain.name or not isinstance(study, dict):
                continue
            order = study.get("order")
            if order in ("AB", "BA"):
                seen.setdefault(user_key(str(study.get("participant", session.user))), order)
    key = user_key(participant)
    if key in seen:
        return seen[key]
    return "AB" if len(seen) % 2 == 0 else "BA"


def run_study(domain: Domain, policies: list[Path], participant: str, *, seed: int,
              data_dir: Path | None, read: Read, write: Write,
              announce: Callable[[str], None] = lambda text: None) -> list[PlayResult]:
    """Both conditions for one participant, in their order; each is rated.  Stops early when
    the input ends or the person interrupts (what was played is saved)."""
    check_playable(domain)
    check_writable(data_dir)
    user_key(participant)
    first, second = conditions(domain, policies)
    order = order_for(participant, domain, data_dir)
    by_name = {first.name: first, second.name: second}
    results = []
    for position, name in enumerate(order, start=1):
        cond = by_name[name]
        announce(f"part {position} of 2: robot {name}")
        meta = {"study": {"participant": participant, "order": order, "position": position,
                          "condition": name, "policy": str(cond.policy)}}
        result = play(domain, policy=cond.policy, control=cond.control, user=participant,
                      seed=seed + position - 1, data_dir=data_dir, read=read, write=write,
                      meta=meta)
        results.append(result)
        if result.ended in ("end of input", "interrupted", "nothing understood"):
            break
    return results
