#!/usr/bin/env python
"""Deliberate mistakes in the engine, one at a time: does a test in tests/engine catch each?

    python tests/mutation/engine_mutations.py            # every mistake, stop at the first failure
    python tests/mutation/engine_mutations.py --all      # list every failing test of each
    python tests/mutation/engine_mutations.py --only stale-focus,gamma-not-tau

For each mistake the script copies ``flexhrl_cli`` and ``tests`` to a temporary folder, makes the
one textual change in the copy (the checkout is never touched), runs ``pytest tests/engine``
there with that copy first on the path, and reports "caught" with the failing tests, or "NOT
CAUGHT".  A change whose text is no longer found in the source is reported as "stale": the
mistake list must follow the code.  Exit status: 0 when every mistake was caught, 1 otherwise.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LEARNER = "flexhrl_cli/engine/learner.py"
QFUNCTION = "flexhrl_cli/engine/qfunction.py"

_FLEX_BLOCK = """\
                    r, tau = self._flexible_transition(m, target, r, tau)
"""

# name: (what the mistake is, [(file, exact old text, new text), ...])
MUTATIONS: dict[str, tuple[str, list[tuple[str, str, str]]]] = {
    "trigger-not-updated": (
        "the action that triggered a flexible transition gets no update (the old reading)",
        [(LEARNER, _FLEX_BLOCK, _FLEX_BLOCK + """\
                    total += discount * r
                    with_pseudo += discount * r
                    discount *= gamma
                    tau_total += tau
                    _, offsets, state, outside, outcome, choices = self._look(m)
                    continue
""")]),
    "case2-steps-not-in-tau": (
        "the primitive steps of a case-2 subtask are left out of τ",
        [(LEARNER, "        tau += tau_flex\n", "")]),
    "case2-return-dropped": (
        "a case-2 subtask's return (line 13's r) is thrown away",
        [(LEARNER, "        r += self.gamma ** tau * r_flex  # line 13's r; it began τ primitive "
                   "steps after a did\n", "")]),
    "interrupted-not-updated": (
        "subtasks interrupted while their child ran skip the update of that composite action",
        [(LEARNER, "            if self.learn:  # line 25",
          "            if self.learn and not (child >= 0 and stack.focus < depth):  # line 25")]),
    "gamma-not-tau": (
        "γ instead of γ^τ in the target",
        [(LEARNER, "smdp_target(r + pseudo, gamma, tau, future)",
          "smdp_target(r + pseudo, gamma, 1, future)")]),
    "bootstrap-unfiltered": (
        "the bootstrap max ranges over every available action, children that cannot act too",
        [(LEARNER, "future = qf.best(nxt_offsets, nxt_choices) if nxt_choices else 0.0",
          "future = (qf.best(nxt_offsets, nxt_available)\n"
          "                          if nxt_outcome == CONTINUE and nxt_available else 0.0)")]),
    "epsilon-unfiltered": (
        "ε-greedy and the greedy choice range over every available action",
        [(LEARNER, "            if len(choices) == 1:  # line 5",
          "            choices = task.available(kb)\n"
          "            if len(choices) == 1:  # line 5")]),
    "stale-focus": (
        "the focus is announced on pop to the subtask below (as before), not at the transitions",
        [(LEARNER, "            self._announce(target)\n", ""),
         (LEARNER, "            self._announce(0)\n", ""),
         (LEARNER, "                    self._announce(m)  # control came back to m\n",
          "                    pass\n"),
         (LEARNER, "        stack.pop()  # line 30",
          "        stack.pop()\n        if stack.focus >= 0:\n"
          "            self._announce(stack.items[stack.focus])  # line 30")]),
    "no-announce-on-return": (
        "no announcement when control comes back to a subtask",
        [(LEARNER, "                    self._announce(m)  # control came back to m\n",
          "                    pass\n")]),
    "pending-case2-overrides": (
        "after a case-2 subtask, control goes to the root even when a case-1 jump took it",
        [(LEARNER, "        if why != INTERRUPTED:", "        if True:")]),
    "own-end-before-interruption": (
        "a subtask's own end is checked before the loss of control",
        [(LEARNER, """\
    if interrupted:  # losing control comes first, whatever else holds
        return INTERRUPTED
    if outcome != CONTINUE:
        return GOAL_STATE if outcome == GOAL else TERMINAL_STATE
""", """\
    if outcome != CONTINUE:
        return GOAL_STATE if outcome == GOAL else TERMINAL_STATE
    if interrupted:
        return INTERRUPTED
""")]),
    "growth-on-observation": (
        "a state counts for growth when it is looked at, not when the subtask acts in it",
        [(LEARNER, "            cache = self._cache[m]\n",
          "            if entry[3]:\n                self.spaces[m].unseen.add(state)\n"
          "            cache = self._cache[m]\n")]),
    "trigger-reward-not-counted": (
        "the dialogue reward leaves out the reward of the action that triggered a transition",
        [(LEARNER, _FLEX_BLOCK, _FLEX_BLOCK + "                    episode.reward -= own\n")]),
    "root-goal-not-counted": (
        "the dialogue reward leaves out the root's own goal reward",
        [(LEARNER, "            episode.reward += pseudo[0]\n", "            pass\n")]),
    "pseudo-passed-up": (
        "a child's pseudo-rewards are passed up to its parent",
        [(LEARNER, "            total += discount * r  # line 22",
          "            total += discount * (r + pseudo)  # line 22")]),
    "g-asked-when-interrupted": (
        "G is consulted by a subtask that no longer holds control",
        [(LEARNER, "if self.flexible and stack.focus == depth:  # line 8",
          "if self.flexible:  # line 8")]),
    "g-only-after-primitives": (
        "G is consulted after primitive actions only, not after a composite action returns",
        [(LEARNER, "if self.flexible and stack.focus == depth:  # line 8",
          "if self.flexible and stack.focus == depth and child < 0:  # line 8")]),
    "update-wrong-divisor": (
        "the in-place update divides α by the template count, forgetting θ0",
        [(QFUNCTION, "len(offsets) + (1 if self.bias else 0))", "len(offsets))")]),
    "update-theta0-fixed": (
        "the in-place update does not move θ0",
        [(QFUNCTION, "        if self.bias:\n            w[0] += step\n", "")]),
    # -- the issue-20 mistakes: each passed every test before tests/engine caught it --------
    "ties-to-last": (
        "greedy ties go to the last of the tied actions instead of the first",
        [(QFUNCTION, "            if q > best_q:\n", "            if q >= best_q:\n")]),
    "reward-after-transition": (
        "R^m of the triggering action is computed after G and the case-2 subtask ran",
        [(LEARNER, """\
            own = task.reward(a, nxt_state == state, nxt_outcome, kb)  # line 16: R^m
            episode.reward += own
            r += own
""", ""),
         (LEARNER, "            pseudo = pseudo_of[nxt_outcome]\n", """\
            own = task.reward(a, nxt_state == state, nxt_outcome, kb)
            episode.reward += own
            r += own
            pseudo = pseudo_of[nxt_outcome]
""")]),
    "root-terminal-not-counted": (
        "the dialogue reward leaves out the root's own terminal reward",
        [(LEARNER, "            episode.reward += pseudo[1]\n", "            pass\n")]),
    "initial-by-decision-key": (
        "S_0 membership is tested with the decision (cache) key instead of the state key",
        [(LEARNER, "initial is not None and state not in initial)",
          "initial is not None and key not in initial)")]),
    "end-not-rechecked": (
        "the subtask's end is not looked at again after a flexible transition",
        [(LEARNER, "self._observe(m, kb)\n                    nxt_outcome = task.outcome(kb)\n",
          "self._observe(m, kb)\n")]),
    "time-limit-terminal": (
        "no bootstrap at the step limit (a time limit treated as a terminal state)",
        [(LEARNER, "future = qf.best(nxt_offsets, nxt_choices) if nxt_choices else 0.0",
          "future = (qf.best(nxt_offsets, nxt_choices)\n"
          "                          if nxt_choices and self.steps < self.max_steps else 0.0)")]),
    "case2-root-only-after-goal": (
        "after a case-2 subtask, control goes to the root only when it reached its goal",
        [(LEARNER, "        if why != INTERRUPTED:", "        if why == GOAL_STATE:")]),
    "cache-key-state-only": (
        "the decision cache is keyed by the subtask's state variables only",
        [(LEARNER, "self._strides(t.decision_vars, kb_radices)",
          "self._strides(t.state_vars, kb_radices)")]),
    "return-per-decision": (
        "the return passed up is discounted once per decision, not per primitive step",
        [(LEARNER, "discount *= gamma if tau == 1 else gamma ** tau",
          "discount *= gamma")]),
    "case2-return-undiscounted": (
        "the case-2 subtask's return is added to r without γ^τ of the triggering action",
        [(LEARNER, "r += self.gamma ** tau * r_flex", "r += r_flex")]),
    "evaluation-grows": (
        "a greedy run with learning off still grows S^m and counts its choices",
        [(LEARNER, "            if learn:  # a greedy run",
          "            if True:  # a greedy run")]),
    "switch-any-new-state": (
        "every state first acted in outside S_0 counts as a switch state",
        [(LEARNER, "                    if self._landing == m and self.decisions == "
                   "self._landing_decision:\n",
          "                    if True:\n")]),
    "landing-never-cleared": (
        "a landing lasts beyond the subtask's first decision after the transition",
        [(LEARNER, "if self._landing == m and self.decisions == self._landing_decision:",
          "if self._landing == m:")]),
    "case1-no-landing": (
        "the target of a case-1 jump is not marked as landing",
        [(LEARNER, "            self._announce(target)\n"
                   "            self._landing, self._landing_decision = target, "
                   "self.decisions + 1\n",
          "            self._announce(target)\n")]),
    "case2-root-no-landing": (
        "the root is not marked as landing when a case 2 gives it control",
        [(LEARNER, "            self._announce(0)\n"
                   "            self._landing, self._landing_decision = 0, self.decisions + 1\n",
          "            self._announce(0)\n")]),
    "switch-not-first-visit": (
        "a landing counts a switch state even when the state was met before without a switch",
        [(LEARNER, """\
                if outside and state not in unseen:
                    unseen.add(state)  # a dynamic space grows by it; a static one counts it
                    if self._landing == m and self.decisions == self._landing_decision:
                        switch.add(state)
""", """\
                if (outside and self._landing == m
                        and self.decisions == self._landing_decision):
                    switch.add(state)
                if outside and state not in unseen:
                    unseen.add(state)
""")]),
}


def apply(folder: Path, changes: list[tuple[str, str, str]]) -> bool:
    """Make the changes in ``folder``; False when an old text is not found exactly once."""
    for rel, old, new in changes:
        path = folder / rel
        text = path.read_text(encoding="utf-8")
        if text.count(old) != 1:
            return False
        path.write_text(text.replace(old, new), encoding="utf-8")
    return True


def run_tests(folder: Path, stop_first: bool) -> tuple[int, list[str]]:
    env = {**os.environ, "PYTHONPATH": str(folder), "PYTHONDONTWRITEBYTECODE": "1"}
    cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rf",
           "tests/engine"] + (["-x"] if stop_first else [])
    out = subprocess.run(cmd, cwd=folder, env=env, capture_output=True, text=True)
    failed = re.findall(r"^FAILED (\S+)", out.stdout, flags=re.M)
    errors = re.findall(r"^ERROR (\S+)", out.stdout, flags=re.M)
    return out.returncode, failed + errors


def copy_tree(dest: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "flexhrl_cli", dest / "flexhrl_cli", ignore=ignore)
    shutil.copytree(ROOT / "tests", dest / "tests", ignore=ignore)
    for name in ("pyproject.toml", "domains", "grammars"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("models", "*.jsonl"))
        elif src.exists():
            shutil.copy2(src, dest / name)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--all", action="store_true", help="run every test, list every failure")
    p.add_argument("--only", default="", help="comma-separated mistake names")
    args = p.parse_args(argv)
    names = [n for n in args.only.split(",") if n] or list(MUTATIONS)
    unknown = [n for n in names if n not in MUTATIONS]
    if unknown:
        p.error(f"unknown mistake(s) {', '.join(unknown)}; known: {', '.join(MUTATIONS)}")
    missed = 0
    with tempfile.TemporaryDirectory(prefix="flexhrl-mutation-") as tmp:
        clean = Path(tmp) / "clean"
        copy_tree(clean)
        where = subprocess.run([sys.executable, "-c",
                                "import flexhrl_cli; print(flexhrl_cli.__file__)"],
                               cwd=clean, env={**os.environ, "PYTHONPATH": str(clean)},
                               capture_output=True, text=True).stdout.strip()
        if not where.startswith(str(clean)):
            print(f"the copy is not the package imported ({where}); is flexhrl installed "
                  "non-editable somewhere first on the path?")
            return 2
        code, failed = run_tests(clean, stop_first=True)
        if code != 0:
            print(f"the unchanged code fails its tests ({', '.join(failed)}): fix that first")
            return 2
        for name in names:
            what, changes = MUTATIONS[name]
            work = Path(tmp) / name
            shutil.copytree(clean, work)
            if not apply(work, changes):
                print(f"stale        {name}: its text is no longer in the source ({what})")
                missed += 1
                continue
            code, failed = run_tests(work, stop_first=not args.all)
            if code == 0:
                print(f"NOT CAUGHT   {name}: {what}")
                missed += 1
            else:
                print(f"caught       {name}: {what}\n             by {', '.join(failed) or '?'}")
            sys.stdout.flush()
            shutil.rmtree(work)
    print(f"{len(names) - missed} of {len(names)} mistakes caught")
    return 0 if missed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
