#!/usr/bin/env python
"""Deliberate mistakes in the compiled loop, one at a time: do its equality tests catch each?

    python tests/mutation/compiled_mutations.py              # every mistake
    python tests/mutation/compiled_mutations.py --only tie-last,gamma-tau-plus-one
    python tests/mutation/compiled_mutations.py --only user-stride --tests learnt

As tests/mutation/engine_mutations.py does for the reference: for each mistake the script copies
``flexhrl_cli``, ``tests``, ``domains``, ``grammars`` and ``docs`` to a temporary folder, makes
the one textual change there (the checkout is never touched), builds ``_cloop`` in the copy
with the C compiler (``CC``, default ``cc``; the flags of a real build), runs
tests/engine/test_compiled_*.py with the copy first on the path, and reports "caught" with the
first failing test, or "NOT CAUGHT" (a test that errors instead of failing catches nothing).
Exit status: 0 when every mistake was caught, 1 otherwise.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
E = "flexhrl_cli/engine/"
LEARNER, WORLD, SPARSE = E + "_cloop_learner.h", E + "_cloop_world.h", E + "_cloop_sparse.h"
LEARNT, STEP, JOINT = E + "_cloop_learnt.h", E + "_cloop_learnt_step.h", E + "_cloop_joint.h"
MIXTURE, PACK = E + "_cloop_mixture.h", E + "compiled_learnt.py"
USER = E + "compiled_user.py"
FLAGS = ["-O2", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math"]

# name: (what the mistake is, file, exact old text, new text)
MUTATIONS = {
    "tie-last": ("greedy ties go to the last action", LEARNER,
                 "        if (q > best_q) {", "        if (q >= best_q) {"),
    "event-draw": ("an event's draw is taken even when its condition fails", WORLD,
                   "if (pred(L, ev[0]) && draw(L) < L->d_event[k])",
                   "if (draw(L) < L->d_event[k] && pred(L, ev[0]))"),
    "case2-gamma": ("a case-2 return is discounted by γ^(τ+1)", LEARNER,
                    "*r += pow(L->gamma, (double)*tau) * flex.total;",
                    "*r += pow(L->gamma, (double)(*tau + 1)) * flex.total;"),
    "target-gamma": ("the target bootstraps with γ^(τ-1)", LEARNER,
                     "(r + pseudo) + pow(L->gamma, (double)tau) * future",
                     "(r + pseudo) + pow(L->gamma, (double)(tau - 1)) * future"),
    "no-switch": ("switch states are never recorded", LEARNER,
                  "if (L->landing == m && L->decisions == L->landing_decision)",
                  "if (0 && L->landing == m)"),
    "block-end": ("the last float of every block is skipped", WORLD,
                  "    if (L->pos >= L->buf_n) {", "    if (L->pos >= L->buf_n - 1) {"),
    "bias-max": ("θ0 is left out of the bootstrap max", LEARNER,
                 "return best + (t[T_BIAS] ? w[0] : 0.0);", "return best;"),
    "case2-root": ("after case 2, control stays where it is instead of going to the root",
                   LEARNER, "    if (flex.why != END_INTERRUPTED) {\n        L->focus = 0;",
                   "    if (flex.why != END_INTERRUPTED) {\n        L->focus = L->focus;"),
    "focus-lookahead": ("a child's preconditions are read without its focus value", LEARNER,
                        "    L->kb[slot[0]] = slot[1];\n    int r = any_available(L, c);",
                        "    int r = any_available(L, c);"),
    "step-divisor": ("the Q step is divided by the templates only, θ0 not counted", LEARNER,
                     "(double)(nt + (t[T_BIAS] ? 1 : 0))", "(double)nt"),
    "strides": ("condition tables are indexed with their strides reversed",
                E + "compiled_tables.py", "        strides.reverse()\n", ""),
    "sets-not-synced": ("state spaces loaded from a policy are not handed to the C loop",
                        E + "compiled.py", "            if mark != self._synced[m]:",
                        "            if False:"),
    "switch-dropped": ("switch states the C loop reports are not kept", E + "compiled.py",
                       "(space.switch if log[i + 2] else space.unseen).add(log[i + 1])",
                       "(space.unseen if log[i + 2] else space.unseen).add(log[i + 1])"),
    "rule-draw": ("a rule of G with a probability fires on the other side of its draw", WORLD,
                  "if (r[1] != m && pred(L, r[0]) && (prob >= 1.0 || draw(L) < prob))",
                  "if (r[1] != m && pred(L, r[0]) && (prob >= 1.0 || draw(L) >= prob))"),
    "world-kb-unread": ("the knowledge base is not read back after a world's react()", WORLD,
                        "if (res == NULL || kb_pull(L) < 0) {",
                        "if (res == NULL || (which != W_REACT && kb_pull(L) < 0)) {"),
    "raise-late": ("a world that raised still gets its step's update", LEARNER,
                   "        if (L->err)  /* a world in Python raised: stop here, as the reference "
                   "does */\n            return -1;\n", ""),
    # sparse θ (_cloop_sparse.h, the defaultdict of a subtask with more than DENSE_LIMIT weights)
    "sparse-read-unsaid": ("a weight a read inserted is not written back into the dict", SPARSE,
                           "    s->n++;\n    if (sq_touch(s, j) < 0)\n        goto oom;",
                           "    s->n++;\n    if (0)\n        goto oom;"),
    "sparse-write-unsaid": ("a weight written is not marked for the write-back", SPARSE,
                            "    s->vals[j] += step;\n    if (sq_touch(s, j) < 0) {",
                            "    s->vals[j] += step;\n    if (0) {"),
    "sparse-bias-max": ("θ0 is left out of the sparse bootstrap max", SPARSE,
                        "return best + (t[T_BIAS] ? sq_get(L, s, 0) : 0.0);", "return best;"),
    "sparse-tie-last": ("sparse greedy ties go to the last action", SPARSE,
                        "        if (q > best_q) {", "        if (q >= best_q) {"),
    "sparse-load-zero": ("a dict loaded into the map (a policy) loses its values", SPARSE,
                         "        fresh.vals[j] = x;", "        fresh.vals[j] = 0.0;"),
    "sparse-order": ("the write-back puts new keys into the dict in reverse order", SPARSE,
                     "i64 key = s->order[i], j", "i64 key = s->order[s->order_n - 1 - i], j"),
    "sparse-no-out": ("the runs' sparse θ is never written back", E + "_cloop.c",
                      "    if (sparse_out(L) < 0)", "    if (0)"),
    "sparse-stale": ("after a reference episode the loop keeps its own (stale) map",
                     E + "compiled.py", "                self._weights = [None if not q.dense",
                     "                self._weights = [w if not q.dense"),
    # the learnt world's step in C (compiled_learnt.py, _cloop_learnt*.h)
    "user-stride": ("the user's rows are indexed a·(n-1)+m, not a·n+m", LEARNT,
                    ": SEC(W, LO_KCROW)[b * W->I[LS_N_ACTS] + W->memory];",
                    ": SEC(W, LO_KCROW)[b * (W->I[LS_N_ACTS] - 1) + W->memory];"),
    "confidence-undrawn": ("recognition skips the confidence's draw", LEARNT,
                           "    draw(L);  /* BetaConfidence.sample: one draw */\n", ""),
    "tally-unwritten": ("the steps off the support are not written back to the world", PACK,
                        "env._steps, env._off, env._memory = steps, off, memory",
                        "env._steps, env._memory = steps, memory"),
    "repeats-kept": ("the user's memory keeps the acts it should skip", PACK,
                     "int(j != 0 and j not in env._repeats)", "int(j != 0)"),
    "mixture-unsorted": ("T's mixture is summed in the order found, not by change", MIXTURE,
                         "for (i64 i = 1; i < nk; i++) {  /* sorted(mixture) */",
                         "for (i64 i = nk; i < nk; i++) {"),
    "lambda-left": ("the probability left after a level is multiplied by λ, not 1 − λ",
                    MIXTURE, "left *= 1.0 - lam;", "left *= lam;"),
    "person-skipped": ("the person map is not applied after a fitted step", STEP,
                       "for (i64 q = 0; q < person[1]; q++)", "for (i64 q = 0; q < 0; q++)"),
    "t-evidence-before": ("T's evidence reads the KB before the step for its new values", STEP,
                          "least(L, 0, W->before, L->kb, action, heard, 0)",
                          "least(L, 0, W->before, W->before, action, heard, 0)"),
    "bookkeeping-skipped": ("the declared person's bookkeeping never runs", STEP,
                            "for (i64 j = ix[m]; j < ix[m + 1]; j++) {",
                            "for (i64 j = ix[m]; j < ix[m]; j++) {"),
    "declared-acts-forgotten": ("the acts of a declared step's effects are not remembered",
                                STEP, "            if (acts[k] > 0)", "            if (0)"),
    "g-stays-fresh": ("G is asked again after a step it already followed", STEP,
                      "        return m;\n    W->fresh = 0;", "        return m;"),
    "entry-key-h": ("T's entries are kept without the recognised act in their key", JOINT,
                    "i64 key = (code * W->I[LS_N_ACTS] + h) * W->I[LS_N_SYS] + a;",
                    "i64 key = code * W->I[LS_N_SYS] + a;"),
    "acc-stale": ("a change's share is added to what the last mixture left there", MIXTURE,
                  "                W->acc[k] = 0.0;\n", ""),
    "misheard-reversed": ("a misheard act becomes its family's others in reverse order", LEARNT,
                          "SEC(W, LO_REC)[2 * act] + (k < n ? k : n - 1)];",
                          "SEC(W, LO_REC)[2 * act] + (n - 1 - (k < n ? k : n - 1))];"),
    "state-not-read": ("the world's tallies and memory are not handed to the C step",
                       E + "compiled.py",
                       "            self._learnt.set_state(_learnt().state_in(self.env))",
                       "            pass"),
    # the latent user model (compiled_user.py; LatentUser.start, LearntWorld._kind_events)
    "kind-every-turn": ("the kind of person is drawn again before every user act", STEP,
                        "    i64 act = user_draw(L, W, action);",
                        "    if (W->I[LS_N_KINDS] > 1)\n        W->kind = bisect_clamp(W->kcum, "
                        "W->I[LS_N_KINDS], draw(L));\n    i64 act = user_draw(L, W, action);"),
    "kind-one-drawn": ("the kind is drawn at reset for one kind too (a u() spent)", STEP,
                       "    if (W->I[LS_N_KINDS] > 1)\n        W->kind = bisect_clamp(",
                       "    if (W->I[LS_N_KINDS] >= 1)\n        W->kind = bisect_clamp("),
    "kind-offset": ("the user's rows are the other kind's (the kinds' offsets reversed)",
                    LEARNT, "i64 b = W->kind * W->I[LS_N_SYS] + a,",
                    "i64 b = (W->I[LS_N_KINDS] - 1 - W->kind) * W->I[LS_N_SYS] + a,"),
    "kind-rates-pooled": ("a declared step's events run at the pooled rates, not the kind's",
                          STEP, "W->I[LS_N_KEV] ? W->kev + W->kind * W->I[LS_N_EVENTS] : "
                          "L->d_event;", "L->d_event;"),
    "evidence-of-kind": ("the support's evidence is the first kind's, not the pooled model's",
                         USER, "pooled = model.pooled if latent else model",
                         "pooled = model.kinds[0] if latent else model"),
    "kind-not-written": ("the dialogue's kind is not written back to the world", PACK,
                         "        env.take_kind(kind)\n", "        pass\n"),
    # models.support.keep_act (lw_react_kept; test_compiled_keep_act.py)
    "kept-at-rate": ("the kept act's event fires at its own rate, not for certain", STEP,
                     "        if (kept >= 0 && event_says(W, k, kept)) {",
                     "        if (kept >= 0 && event_says(W, k, kept) && draw(L) < p[k]) {"),
    "kept-twice": ("every event that says the kept act fires, not the first", STEP,
                   "            kept = -1;  /* fired once */", ""),
    "kept-others-fire": ("the events that say another act run at their rates", STEP,
                         "        } else if (ix[k] == ix[k + 1] && draw(L) < p[k]) {",
                         "        } else if (draw(L) < p[k]) {"),
    "kept-unchecked": ("the kept path runs where no event of the task says the act", STEP,
                       "    if (!found && !W->I[LS_KEEP_CHOICE])\n        return 0;", ""),
    "kept-unremembered": ("the kept event's acts are not remembered", STEP,
                          "            said_effects(L, ev[1], ev[2], SEC(W, LO_EFFACT) + "
                          "SEC(W, LO_EEFF)[k]);\n            kept = -1;",
                          "            run_effects(L, ev[1], ev[2]);\n            kept = -1;"),
    "kept-when-unjudged": ("whether an event says the kept act ignores its `when`", STEP,
                           "found = pred(L, L->event[EVENT_W * k]) && event_says(W, k, kept);",
                           "found = event_says(W, k, kept);"),
    # models.support.keep_choice (KEPT_QUIET; test_compiled_keep_choice.py)
    "quiet-never": ("an act of no initiative T undid does not keep the step quiet", STEP,
                    "                W->kept = KEPT_QUIET;", "                W->kept = -1;"),
    "quiet-declared": ("a quiet step runs the declared events", STEP,
                       "    if (!found && !W->I[LS_KEEP_CHOICE])\n        return 0;",
                       "    if (!found)\n        return 0;"),
    "quiet-undispatched": ("react does not see a quiet step", STEP,
                           "    if ((W->kept >= 0 || W->kept == KEPT_QUIET) && lw_react_kept",
                           "    if (W->kept >= 0 && lw_react_kept"),
    "quiet-unpacked": ("keep_choice is not packed", PACK,
                       '"keep_choice": int(bool(getattr(env, "_quiet", False))),',
                       '"keep_choice": 0,'),
    # models.support.repeat_declared (the "loud" section; test_compiled_keep_choice.py)
    "loud-ignored": ("a drawn repeat T undid keeps the step quiet", STEP,
                     "int loud = SEC(W, LO_LOUD)[act] || (W->I[LS_INSIST_DECLARED]",
                     "int loud = 0 || (W->I[LS_INSIST_DECLARED]"),
    "loud-unpacked": ("the repeats that are never quiet are not packed", PACK,
                      'ints["loud"] = [int(j in loud) for j in range(n_acts)]',
                      'ints["loud"] = [0 for j in range(n_acts)]'),
    # models.support.insist_declared (the scalar insist_declared; test_compiled_keep_choice.py)
    "insist-ignored": ("a step that starts with the person insisting can be quiet", STEP,
                       "int loud = SEC(W, LO_LOUD)[act] || (W->I[LS_INSIST_DECLARED]",
                       "int loud = SEC(W, LO_LOUD)[act] || (0"),
    "insist-unpacked": ("insist_declared is not packed", PACK,
                        '"insist_declared": int(getattr(env, "_insisting", None) is not None),',
                        '"insist_declared": 0,'),
}


def copy_tree(dest: Path) -> None:
    ignore = shutil.ignore_patterns("__pycache__", "*.so", "*.pyd", "models", "runs")
    for name in ("flexhrl_cli", "tests", "domains", "docs", "grammars"):
        shutil.copytree(ROOT / name, dest / name, ignore=ignore)


def build(folder: Path) -> subprocess.CompletedProcess:
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    cmd = [os.environ.get("CC", "cc"), *FLAGS, "-I" + sysconfig.get_paths()["include"],
           str(folder / E / "_cloop.c"), "-o", str(folder / E / f"_cloop{suffix}"), "-lm"]
    return subprocess.run(cmd, capture_output=True, text=True)


def run_tests(folder: Path, which: str = "") -> tuple[int, list[str]]:
    env = {**os.environ, "PYTHONPATH": str(folder), "PYTHONDONTWRITEBYTECODE": "1"}
    tests = sorted(str(p) for p in (folder / "tests" / "engine").glob(
        f"test_compiled_{which}*.py"))
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                           *tests], cwd=folder, env=env, capture_output=True, text=True)
    return done.returncode, [line for line in done.stdout.splitlines()
                             if line.startswith(("FAILED", "ERROR"))]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", default="", help="comma-separated mistake names")
    parser.add_argument("--tests", default="", help="only tests/engine/test_compiled_TESTS*.py "
                        "(e.g. learnt; default: every one)")
    args = parser.parse_args(argv)
    names = [n for n in args.only.split(",") if n] or list(MUTATIONS)
    missed = 0
    for name in names:
        what, path, old, new = MUTATIONS[name]
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            copy_tree(folder)
            source = (folder / path).read_text(encoding="utf-8")
            if source.count(old) != 1:
                print(f"{name}: stale (its text is not in {path} once)")
                missed += 1
                continue
            (folder / path).write_text(source.replace(old, new), encoding="utf-8")
            built = build(folder)
            if built.returncode != 0:
                print(f"{name}: the copy does not build\n{built.stderr[-400:]}")
                return 2
            status, failed = run_tests(folder, args.tests)
        if status != 0 and failed and all(f.startswith("FAILED") for f in failed):
            print(f"{name}: caught by {failed[0].split(' ')[1]} ({what})")
        else:
            missed += 1
            print(f"{name}: NOT CAUGHT ({what})")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
