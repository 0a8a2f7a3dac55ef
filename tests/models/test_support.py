"""The support (issue 19): the corpus's evidence per context, and the declared step off it."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.domain import load_domain  # noqa: E402
from flexhrl_cli.models.corpus import write_corpus  # noqa: E402
from flexhrl_cli.models.fit import (fit_models, read_fitted, support_counts,  # noqa: E402
                                    t_inputs, user_triples)
from flexhrl_cli.world.declared import DeclaredWorld  # noqa: E402
from flexhrl_cli.world.stateuser import StateUser  # noqa: E402
from flexhrl_cli.world.usersim import ContextUser, WittenBellBigram  # noqa: E402
from flexhrl_cli.world.world import build  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"


# ------------------------------------------------------------------------- counts, by hand


def test_support_counts_per_parent_configuration_by_hand():
    """Parents (a, b) with 2 and 3 values: row index 3·a + b (the compiled table's order)."""
    tokens = {"a": ["x", "y"], "b": ["p", "q", "r"], "c": ["u"]}
    rows = [{"a": "x", "b": "p"}, {"a": "x", "b": "p"}, {"a": "y", "b": "r"},
            {"a": "x", "b": "q"}]
    assert support_counts(rows, ["a", "b"], tokens).tolist() == [2, 1, 0, 0, 0, 1]
    assert support_counts(rows, [], tokens).tolist() == [4]  # no parent: every row


def test_the_user_models_evidence_by_hand():
    """c(a) for the bigram, c(a, m) for the context model, c(a, x) for the state model."""
    systems, acts = ["Ask", "Tell"], ["None", "Yes", "No"]
    triples = [("Ask", "None", "Yes"), ("Ask", "None", "No"), ("Ask", "Yes", "Yes"),
               ("Tell", "Yes", "None")]
    bigram = WittenBellBigram.fit(((a, w) for a, _, w in triples), systems, acts)
    assert [bigram.evidence(0), bigram.evidence(1)] == [3, 1]
    user = ContextUser.fit(triples, systems, acts)
    assert user.evidence(0, 0) == 2 and user.evidence(0, 1) == 1
    assert user.evidence(1, 1) == 1 and user.evidence(1, 0) == 0 and user.evidence(0, 2) == 0
    quads = [(a, m, w, {"Round": r}) for (a, m, w), r in zip(triples, ["0", "1", "1", "0"])]
    state = StateUser.fit(quads, systems, acts, {"Ask": "Round"})
    state.bind({"Round": 0}, [("0", "1", "2")])
    assert [state.evidence(0, 0, [r]) for r in range(3)] == [1, 2, 0]
    assert state.evidence(1, 1, [0]) == 1  # no variable for Tell: the context model's count


def _fit_tiny(tmp_path_factory, user: str):
    directory = tmp_path_factory.mktemp(f"quiz-support-{user}")
    spec = importlib.util.spec_from_file_location("mc", ROOT / "domains/quiz/make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    header, turns = module.generate(6, 5, 0.2, 0.3)
    overrides = [f"models.corpus={directory / 'corpus.jsonl'}",
                 f"models.output={directory / 'models'}", "models.support.min_count=5",
                 f"models.user={user}", "models.support.keep_act=false",
                 "models.support.insist_declared=false"]
    domain = load_domain(QUIZ, overrides=overrides)
    write_corpus(directory / "corpus.jsonl", header, turns, domain=domain)
    manifest = fit_models(domain)
    return domain, manifest, read_fitted(domain)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A corpus of 6 dialogues, fitted with the rule at min_count 5 (in-degree 3, so that some
    of T's targets have an earlier target as a parent), the user model ``context``: the tests
    of a (system act, memory) context's support. ``keep_act`` is off (the rule as first
    written: a drawn act is undone with T's draw); test_support_keep_act.py turns it on."""
    return _fit_tiny(tmp_path_factory, "context")


@pytest.fixture(scope="module", params=["context", "state"])
def tiny_each(request, tmp_path_factory):
    """The same corpus with each user model that has a support of its own."""
    return _fit_tiny(tmp_path_factory, request.param)


def test_the_fitted_counts_are_the_corpus_turns_per_configuration(tiny):
    """Recount from the corpus's turns, without the network rows: T's parent configurations
    (state before, a_sys, recognised a_usr, earlier targets after) and G's."""
    from flexhrl_cli.models.corpus import load_corpus

    domain, manifest, fitted = tiny
    corpus = load_corpus(domain.models.corpus, domain)
    states = manifest["states"]
    for name, part in manifest["parts"].items():
        if name not in ("transitions", "subtasks"):
            continue
        for target in part["targets"]:
            parents = sorted(part["parents"][target])
            expected: dict[tuple, int] = {}
            for turn in corpus.turns:
                before, after = turn.before_dict(), dict(turn.after)
                values = {"a_sys": turn.system_act, "a_usr": turn.recognised_act,
                          "m": turn.subtask}
                for p in parents:
                    if p.startswith("next_"):
                        values[p] = after[p[len("next_"):]]
                    elif p not in values:  # G sees the state after T, the focus before
                        values[p] = before[p] if name == "transitions" or \
                            p == domain.focus_variable else after[p]
                key = tuple(states[p].index(values[p]) for p in parents)
                expected[key] = expected.get(key, 0) + 1
            counts = fitted.arrays[f"support/{name}/{target}"]
            sizes = [len(states[p]) for p in parents]
            got = {tuple(int(i) for i in np.unravel_index(r, sizes)): int(c)
                   for r, c in enumerate(counts) if c} if parents else {(): int(counts[0])}
            assert got == expected, (name, target)
            assert counts.sum() == len(corpus.turns)


# ------------------------------------------------------------------------------ the fallback


def _constant(value=0.37):
    return lambda: value


def _worlds(domain, fitted):
    _, learnt, compiler = build(domain, learnt=True, fitted=fitted)
    declared = DeclaredWorld(domain, compiler, {s.name: i for i, s in enumerate(domain.subtasks)})
    return learnt, declared


def _start(world, domain):
    kb = [0] * len(domain.variables)
    world.reset(kb, _constant())
    return kb


def test_an_unsupported_user_context_runs_the_declared_step(tiny):
    """A (system act, memory) the corpus shows fewer than 5 times: the step is the declared
    world's, to the value, and the tally counts it off the support; a supported one is not."""
    domain, _, fitted = tiny
    learnt, declared = _worlds(domain, fitted)
    user = learnt.user
    assert isinstance(user, ContextUser)
    seen = sorted(user.counts, key=lambda k: -sum(user.counts[k].values()))
    rare = next(a for a in range(len(learnt.action_names)) if a not in learnt.declared_only
                and user.evidence(a, 0) < 5)
    kb = _start(learnt, domain)
    expected = list(kb)
    declared.execute(rare, expected, _constant(), None)
    learnt.reset_support_tally()
    learnt.execute(rare, kb, _constant(), None)
    assert kb == expected
    assert learnt.support_tally() == (1, 1) and learnt._declared_step
    # a well-supported context, on T's support too with this draw: the fitted step
    a, m = seen[0]
    assert user.evidence(a, m) >= 5
    learnt.t.step = lambda kb, *rest: None  # T changes nothing ...
    learnt._t_evidence = type("E", (), {"least": staticmethod(lambda *args: 99)})()
    kb2 = _start(learnt, domain)
    learnt._memory = m
    before = list(kb2)
    learnt.execute(a, kb2, _constant(), None)
    assert kb2 == before and learnt.support_tally() == (2, 1) and not learnt._declared_step
    learnt.reset_support_tally()
    assert learnt.support_tally() == (0, 0)


def test_an_unsupported_t_configuration_undoes_t_and_runs_the_declared_step(tiny):
    domain, _, fitted = tiny
    learnt, declared = _worlds(domain, fitted)
    user = learnt.user
    a, m = max(user.counts, key=lambda k: sum(user.counts[k].values()))

    def scribble(kb, *rest):
        kb[:] = [len(v.values) - 1 for v in domain.variables]
    learnt.t.step = scribble
    learnt._t_evidence = type("E", (), {"least": staticmethod(lambda *args: 4)})()
    kb = _start(learnt, domain)
    learnt._memory = m
    expected = list(kb)
    declared.execute(a, expected, _constant(), None)
    learnt.execute(a, kb, _constant(), None)
    assert kb == expected and learnt.support_tally() == (1, 1)
    # at min_count 4 the same evidence is enough: T's draw stands
    learnt.min_support = 4
    kb = _start(learnt, domain)
    learnt._memory = m
    learnt.execute(a, kb, _constant(), None)
    assert kb == [len(v.values) - 1 for v in domain.variables]
    assert learnt.support_tally() == (2, 1)


def test_off_the_support_the_events_and_g_are_declared_and_the_memory_follows(tiny):
    domain, _, fitted = tiny
    learnt, declared = _worlds(domain, fitted)
    said: list = []
    rare = next(a for a in range(len(learnt.action_names)) if a not in learnt.declared_only
                and learnt.user.evidence(a, 0) < 5)
    kb = _start(learnt, domain)
    learnt.execute(rare, kb, _constant(0.0), said)
    spoken = [act for role, _, act in said if role == "user" and act]
    if spoken and spoken[-1] in learnt._act_index and \
            learnt._act_index[spoken[-1]] not in learnt._repeats:
        assert learnt.acts[learnt._memory] == spoken[-1]
    # react runs the declared events in a declared step (probability 1 with u = 0.0), in
    # states drawn at random, and the memory follows what the person said in them
    rng = np.random.default_rng(0)
    fired = 0
    for _ in range(50):
        state = [int(rng.integers(len(v.values))) for v in domain.variables]
        for task in range(len(domain.subtasks)):
            kb_l, kb_d, said_d = list(state), list(state), []
            learnt._declared_step = True
            learnt.react(task, kb_l, _constant(0.0), None)
            declared.react(task, kb_d, _constant(0.0), said_d)
            assert kb_l == kb_d
            acts = [learnt._act_index[act] for role, _, act in said_d if role == "user" and act
                    and act in learnt._act_index and learnt._act_index[act] not in
                    learnt._repeats]
            if acts:
                fired += 1
                assert learnt._memory == acts[-1]
    assert fired  # some event did fire
    # and G asks the declared rules
    task = 0
    assert learnt.focus(task, kb_l, _constant(0.0)) == declared.focus(task, kb_d, _constant(0.0))


def test_an_unsupported_g_configuration_asks_the_declared_rules(tiny):
    domain, _, fitted = tiny
    learnt, declared = _worlds(domain, fitted)
    assert learnt.g is not None
    learnt.g = type("G", (), {"draw": staticmethod(lambda *args: [-7])})()  # would say -7
    learnt._g_evidence = type("E", (), {"least": staticmethod(lambda *args: 0)})()
    kb = _start(learnt, domain)
    learnt._last, learnt._fresh, learnt._declared_step = (0, 0), True, False
    learnt.reset_support_tally()
    got = learnt.focus(1, list(kb), _constant(0.0))
    assert got == declared.focus(1, list(kb), _constant(0.0)) and got != -7
    assert learnt.support_tally() == (0, 1)
    learnt._g_evidence = type("E", (), {"least": staticmethod(lambda *args: 5)})()
    learnt._fresh = True
    assert learnt.focus(1, list(kb), _constant(0.0)) == -7


def test_without_the_rule_nothing_is_off_the_support_but_unknown_acts(tiny):
    domain, _, fitted = tiny
    plain = load_domain(QUIZ, overrides=[f"models.corpus={domain.models.corpus}",
                                         f"models.output={domain.models.output}",
                                         "models.support.min_count=0"])
    from flexhrl_cli.experiment.train import TrainConfig, train

    result = train(plain, TrainConfig(control="flexible", world="learnt", episodes=20, seed=0),
                   fitted=fitted)
    steps, off = result.world.support_tally()
    assert steps == result.primitive_steps
    with_rule = train(domain, TrainConfig(control="flexible", world="learnt", episodes=20,
                                          seed=0), fitted=fitted)
    steps5, off5 = with_rule.world.support_tally()
    assert steps5 == with_rule.primitive_steps and off5 > off
    assert t_inputs(domain) and user_triples  # the fit's helpers stay importable


def test_every_corpus_turn_is_on_its_own_support(tiny_each):
    """Each turn of the corpus is evidence for the configurations it shows: replayed in the
    fitted world (state before, its act, what was heard, the state after), T's and G's least
    count is at least 1, and the user context's count at least 1."""
    from flexhrl_cli.models.corpus import load_corpus

    domain, manifest, fitted = tiny_each
    parents = manifest["parts"]["transitions"]["parents"]
    assert any(p.startswith("next_") for ps in parents.values() for p in ps)
    learnt, _ = _worlds(domain, fitted)
    corpus = load_corpus(domain.models.corpus, domain)
    index = {v.name: i for i, v in enumerate(domain.variables)}
    values = [v.values for v in domain.variables]
    actions = {name: i for i, name in enumerate(learnt.action_names)}
    tasks = {s.name: i for i, s in enumerate(domain.subtasks)}
    memory, dialogue = 0, None
    for turn in corpus.turns:
        if turn.dialogue != dialogue:
            memory, dialogue = 0, turn.dialogue
        before, after = [0] * len(values), [0] * len(values)
        for name, value in turn.before_dict().items():
            before[index[name]] = values[index[name]].index(value)
        for name, value in dict(turn.after).items():
            after[index[name]] = values[index[name]].index(value)
        a, h = actions[turn.system_act], learnt._act_index[turn.recognised_act]
        assert learnt._t_evidence.least(before, after, a, h, 0) >= 1
        g_state = list(after)
        focus = index[domain.focus_variable]
        g_state[focus] = before[focus]  # G sees the focus before the turn moved it
        assert learnt._g_evidence.least(g_state, g_state, a, h, tasks[turn.subtask]) >= 1
        assert learnt.user.evidence(a, memory, before) >= 1  # state: its x before the turn
        spoken = learnt._act_index[turn.user_act]
        if spoken and spoken not in learnt._repeats:
            memory = spoken


def test_the_declared_persons_own_state_follows_the_fitted_person(tiny):
    """The hidden variables no fitted model sees (the quiz's ``wants``, ``insist``): a request
    the fitted person makes sets them as the declared effects that say it do, and the declared
    events that only keep them (a request met) run after fitted steps; without the rule
    (min_count 0) neither happens."""
    domain, _, fitted = tiny
    learnt, _ = _worlds(domain, fitted)
    acts, index = learnt.acts, {v.name: i for i, v in enumerate(domain.variables)}
    wants = domain.variable("wants").values
    switch = acts.index("SwitchRole(Asker=user)")
    assert dict(learnt._person[switch])[index["wants"]] == wants.index("userAsks")
    user = learnt.user
    a, m = max(user.counts, key=lambda k: sum(user.counts[k].values()))
    learnt.user.draw = lambda *args: switch
    learnt.t.step = lambda kb, *rest: None
    learnt._t_evidence = type("E", (), {"least": staticmethod(lambda *args: 99)})()
    kb = _start(learnt, domain)
    learnt._memory = m
    assert kb[index["wants"]] == wants.index("none")
    learnt.execute(a, kb, _constant(), None)
    assert not learnt._declared_step and kb[index["wants"]] == wants.index("userAsks")
    # in UserAsks the declared "request met" forgets it, after a fitted step too
    user_asks = [s.name for s in domain.subtasks].index("UserAsks")
    learnt.react(user_asks, kb, _constant(0.0), None)
    assert kb[index["wants"]] == wants.index("none")
    plain = load_domain(QUIZ, overrides=[f"models.corpus={domain.models.corpus}",
                                         f"models.output={domain.models.output}",
                                         "models.support.min_count=0"])
    off, _ = _worlds(plain, fitted)
    assert off._person == {} and not any(off._bookkeeping)


def test_train_and_evaluate_print_the_share_off_the_support(tiny, tmp_path):
    import json

    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app

    domain, _, _ = tiny
    sets = ["--set", f"models.corpus={domain.models.corpus}",
            "--set", f"models.output={domain.models.output}", "--set", "models.support.min_count=5"]
    out = tmp_path / "run"
    result = CliRunner().invoke(app, ["train", str(QUIZ), "--world", "learnt", "--episodes", "5",
                                      "--evaluate", "3", "-q", "--out", str(out), *sets])
    assert result.exit_code == 0, result.output
    assert "off the corpus's support" in result.output.replace("\n", " ")
    result = CliRunner().invoke(app, ["evaluate", str(QUIZ), "--policy", str(out / "policy.npz"),
                                      "--dialogues", "4", "--json", *sets])
    assert result.exit_code == 0, result.output
    support = json.loads(result.stdout)["support"]
    assert support["steps"] > 0 and 0 < support["off_support"] <= support["steps"]
    assert support["share"] == pytest.approx(support["off_support"] / support["steps"], abs=1e-6)


def test_fit_prints_the_random_policys_share_and_warns_above_ten_percent(tiny, tmp_path):
    """``flexhrl fit`` on the 6-dialogue corpus: both controls' shares, and the warning that off
    the support the rewards are the YAML's person's; with the rule off, neither line."""
    from typer.testing import CliRunner

    from flexhrl_cli.cli.main import app

    domain, _, _ = tiny
    sets = ["--set", f"models.corpus={domain.models.corpus}",
            "--set", f"models.output={tmp_path / 'models'}"]
    result = CliRunner().invoke(app, ["fit", str(QUIZ), *sets])
    assert result.exit_code == 0, result.output
    text = " ".join(result.output.split())
    assert "the uniformly random policy spends strict " in text and ", flexible " in text
    assert "warning: the corpus leaves much of what a policy may do unsupported" in text
    assert "the YAML's person at event rates fitted to the corpus, still not the people" in text
    declared = CliRunner().invoke(app, ["fit", str(QUIZ), *sets, "--set",
                                        "models.fallback=declared"])
    assert "the YAML's person rather than the people who made the corpus" in \
        " ".join(declared.output.split())
    # the six dialogues leave rates of the fitted person on few firings; the declared person
    # has no fitted rate, so no such warning
    assert "fitted rates of the person rest on fewer than 10 firings in the corpus" in text
    assert "--bootstrap 20` says by how much" in text and "--against OTHER" in text
    assert "fewer than 10 firings" not in " ".join(declared.output.split())
    off = CliRunner().invoke(app, ["fit", str(QUIZ), *sets, "--set", "models.support.min_count=0"])
    assert off.exit_code == 0, off.output
    assert "uniformly random" not in off.output and "unsupported" not in off.output


@pytest.mark.parametrize(("strict", "flexible", "warned"), [
    (0.10, 0.02, None), (0.101, 0.02, "strict"), (0.03, 0.25, "flexible")])
def test_the_support_warning_fires_above_ten_percent_and_names_the_worse_control(
        tiny, monkeypatch, capsys, strict, flexible, warned):
    from flexhrl_cli.cli.fit import _warn_support
    from flexhrl_cli.experiment import ladder

    domain, _, _ = tiny
    monkeypatch.setattr(ladder, "support_check", lambda spec: {
        "strict": {"steps": 1000, "off_support": int(strict * 1000), "share": strict},
        "flexible": {"steps": 1000, "off_support": int(flexible * 1000), "share": flexible}})
    _warn_support(domain)
    text = " ".join(capsys.readouterr().err.split())
    assert f"strict {strict:.1%}, flexible {flexible:.1%}" in text
    if warned is None:
        assert "warning" not in text
    else:
        share = strict if warned == "strict" else flexible
        assert f"a random {warned} policy spends {share:.1%} of its steps off the support" in text
        assert "so its rewards for such policies may be far from theirs" in text
