"""The compiled loop over a learnt world with ``models.support.keep_choice``: a quiet declared
step (``KEPT_QUIET``: the fitted user drew an act of no initiative, T lacked the evidence) runs
in C (``_cloop_learnt_step.h``'s lw_react_kept), and trains and evaluates byte-identically to
the reference over a few hundred dialogues in the quiz, under both controls; and the option
matters (keep_act alone trains otherwise)."""

from __future__ import annotations

import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain.loader import load_domain  # noqa: E402
from flexhrl_cli.engine import FlexHSMQ  # noqa: E402
from flexhrl_cli.engine import compiled  # noqa: E402
from flexhrl_cli.world.learnt import QUIET, LearntWorld  # noqa: E402

from .test_compiled_equal import needs_cloop  # noqa: E402
from .test_compiled_keep_act import _run, quiz  # noqa: E402,F401
from .test_compiled_learnt import make  # noqa: E402

pytestmark = needs_cloop


@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_keep_choice_trains_identically_in_the_loop_and_the_reference(quiz, control,
                                                                      monkeypatch):
    plain, kept, fitted = quiz
    chosen = load_domain(kept.source, overrides=[
        f"models.corpus={kept.models.corpus}", f"models.output={kept.models.output}",
        "models.support.min_count=5", "models.user=context", "models.fallback=fitted",
        "models.support.keep_act=true", "models.support.keep_choice=true",
        "models.support.insist_declared=false", "models.initiative=user"])
    loop = make(compiled.CompiledLearner, chosen, fitted, control, seed=4)
    assert loop._learnt is not None and loop._calls is False  # the quiet step runs in C
    quiet = []
    plain_react = LearntWorld._react_kept

    def counted(self, task, kb, u, said):
        quiet.append(self._kept == QUIET)
        plain_react(self, task, kb, u, said)
    monkeypatch.setattr(LearntWorld, "_react_kept", counted)
    reference = _run(FlexHSMQ, chosen, fitted, control)
    monkeypatch.setattr(LearntWorld, "_react_kept", plain_react)
    assert sum(quiet) > 50  # quiet steps happen: what is compared is their step
    assert reference == _run(compiled.CompiledLearner, chosen, fitted, control)
    assert _run(compiled.CompiledLearner, kept, fitted, control)[1] != reference[1]


@pytest.mark.parametrize("option", ["repeat_declared", "insist_declared"])
@pytest.mark.parametrize("control", ["strict", "flexible"])
def test_the_steps_never_quiet_train_identically_in_the_loop_and_the_reference(quiz, control,
                                                                                option):
    """models.support.repeat_declared (a drawn repeat T lacks the evidence for runs the declared
    events; C packs which acts those are, the "loud" section) and insist_declared (an undone
    step that starts with the `unresponsive` rule holding is never quiet; the scalar
    insist_declared, C judging the rule as Python does); each matters (keep_choice alone
    trains otherwise)."""
    plain, kept, fitted = quiz
    base = [f"models.corpus={kept.models.corpus}", f"models.output={kept.models.output}",
            "models.support.min_count=5", "models.user=context", "models.fallback=fitted",
            "models.memory=pending", "models.support.keep_choice=true",
            "models.support.insist_declared=false", "models.initiative=user"]
    chosen = load_domain(kept.source, overrides=base + [f"models.support.{option}=true"])
    quiet = load_domain(kept.source, overrides=base)
    loop = make(compiled.CompiledLearner, chosen, fitted, control, seed=4)
    assert loop._learnt is not None and loop._calls is False
    assert loop.env._loud if option == "repeat_declared" else loop.env._insisting is not None
    reference = _run(FlexHSMQ, chosen, fitted, control)
    assert reference == _run(compiled.CompiledLearner, chosen, fitted, control)
    assert _run(compiled.CompiledLearner, quiet, fitted, control)[1] != reference[1]
