"""Fitting the quiz's learnt models (flexhrl_cli.models.fit) and training in the learnt world.

One small synthetic corpus (domains/quiz/make_corpus.py, 8 dialogues) is written to a temporary
directory and the quiz domain is loaded with ``models.corpus`` and ``models.output`` pointing
there, so nothing under domains/ is touched.

Runtime: with the quiz's own ``max_indegree: 4`` the fitted T network has a 22,692-row table
(next_QuestionState <- QuestionState, a_sys, a_usr) and a 10 MB BIF file, which pgmpy takes
~20 s to write, read back (``save_network`` verifies) and read again.  To keep this module within
a few seconds the domain is loaded with ``models.structure.max_indegree=2``: every target then
has exactly its required parents (f_i and a_sys, resp. m and a_usr), which exercises the same
code paths (structure search, Dirichlet persistence prior, BIF, compiled tables, manifest).
"""

from __future__ import annotations

import importlib.util
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.experiment.train import TrainConfig, train  # noqa: E402
from flexhrl_cli.models.bayesnet import inference_engine, load_network  # noqa: E402
from flexhrl_cli.models.corpus import load_corpus, write_corpus  # noqa: E402
from flexhrl_cli.models.fit import (fit_models, inputs_hash, models_status,  # noqa: E402
                                    t_inputs, t_targets)
from flexhrl_cli.domain import load_domain  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
QUIZ = ROOT / "domains" / "quiz.yaml"
MAKE_CORPUS = ROOT / "domains" / "quiz" / "make_corpus.py"
FILES = ("user.json", "transitions.bif", "subtasks.bif", "compiled.npz", "manifest.json")
INDEGREE = 2
ROWS = 20


def load_quiz(directory: Path, **extra: object):
    overrides = [f"models.corpus={directory / 'corpus.jsonl'}",
                 f"models.output={directory / 'models'}",
                 f"models.structure.max_indegree={INDEGREE}"]
    overrides += [f"{k}={v}" for k, v in extra.items()]
    return load_domain(QUIZ, overrides=overrides)


def import_make_corpus():
    spec = importlib.util.spec_from_file_location("quiz_make_corpus", MAKE_CORPUS)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    """(domain, directory, manifest, status before fitting, header, turns)."""
    directory = tmp_path_factory.mktemp("quiz-fit")
    header, turns = import_make_corpus().generate(8, 3, 0.2, 0.3)
    domain = load_quiz(directory)
    write_corpus(directory / "corpus.jsonl", header, turns, domain=domain)
    before = models_status(domain)
    manifest = fit_models(domain)
    return domain, directory, manifest, before, header, turns


@pytest.fixture(scope="module")
def networks(fitted):
    _, directory, _, _, _, _ = fitted
    return {name: load_network(directory / "models" / f"{name}.bif")
            for name in ("transitions", "subtasks")}


# ------------------------------------------------------------------------------ status, files


def test_overrides_point_into_the_temporary_directory(fitted):
    domain, directory, _, _, _, _ = fitted
    assert Path(domain.models.corpus) == directory / "corpus.jsonl"
    assert Path(domain.models.output) == directory / "models"


def test_models_are_missing_before_fitting(fitted):
    _, _, _, before, _, _ = fitted
    assert before is not None and "no fitted models" in before


def test_fit_writes_every_file_and_is_then_up_to_date(fitted):
    domain, directory, manifest, _, _, _ = fitted
    out = directory / "models"
    for name in FILES:
        assert (out / name).is_file(), name
    assert models_status(domain) is None
    on_disk = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    assert on_disk == json.loads(json.dumps(manifest))
    assert on_disk["inputs_hash"] == inputs_hash(domain)
    assert on_disk["parts"]["user"] == "user.json"
    assert on_disk["parts"]["compiled"] == "compiled.npz"
    assert on_disk["corpus_summary"]["dialogues"] == 8


def test_changing_the_corpus_makes_the_models_stale(fitted, tmp_path):
    _, directory, _, _, header, turns = fitted
    shutil.copytree(directory, tmp_path, dirs_exist_ok=True)
    domain = load_quiz(tmp_path)
    assert models_status(domain) is None  # a faithful copy is up to date
    last = turns[-1]["dialogue"]
    write_corpus(tmp_path / "corpus.jsonl", header, [t for t in turns if t["dialogue"] != last],
                 domain=domain)
    status = models_status(domain)
    assert status is not None and "corpus changed" in status


def test_changing_the_models_spec_makes_the_models_stale(fitted):
    _, directory, _, _, _, _ = fitted
    domain = load_quiz(directory, **{"models.structure.equivalent_sample_size": 7})
    status = models_status(domain)
    assert status is not None and "changed" in status


# ------------------------------------------------------------------------------ networks


def test_required_edges_are_present(fitted, networks):
    domain, _, manifest, _, _, _ = fitted
    t_targets = manifest["parts"]["transitions"]["targets"]
    assert t_targets, "T predicts nothing"
    # every observed variable but the focus one (ConfScore included), and the logged counters
    assert t_targets == [f"next_{v.name}" for v in domain.observed_variables
                         if v.name != domain.focus_variable] + [
                             f"next_{v}" for v in domain.models.logged]
    assert "next_ConfScore" in t_targets and "next_asked" in t_targets
    t_edges = set(networks["transitions"].edges)
    for target in t_targets:
        variable = target[len("next_"):]
        assert (variable, target) in t_edges
        assert ("a_sys", target) in t_edges
        assert {variable, "a_sys"} <= set(manifest["parts"]["transitions"]["parents"][target])
    g_edges = set(networks["subtasks"].edges)
    assert ("m", "next_m") in g_edges and ("a_usr", "next_m") in g_edges
    assert manifest["parts"]["subtasks"]["targets"] == ["next_m"]
    # an edge out of a class label only goes into a later one
    for name, net in networks.items():
        targets = manifest["parts"][name]["targets"]
        rank = {t: i for i, t in enumerate(targets)}
        assert not [e for e in net.edges if e[0] in rank and not rank.get(e[1], -1) > rank[e[0]]]
        for target in targets:
            assert len(net.parents(target)) <= INDEGREE


def test_bif_networks_agree_with_the_manifest(fitted, networks):
    _, _, manifest, _, _, _ = fitted
    for name, net in networks.items():
        part = manifest["parts"][name]
        assert sorted(net.targets) == sorted(part["targets"])
        for target in part["targets"]:
            assert list(net.parents(target)) == sorted(part["parents"][target])
        for variable, states in net.states.items():
            assert list(states) == manifest["tokens"][variable], variable


def evidence_rows(domain, directory, manifest):
    """~20 T rows and ~20 G rows of the corpus as network evidence (tokens), as fit builds them."""
    corpus = load_corpus(directory / "corpus.jsonl", domain)
    states, tokens = manifest["states"], manifest["tokens"]

    def tok(variable, value):
        return tokens[variable][states[variable].index(value)]

    observed = [v.name for v in domain.observed_variables]
    inputs = t_inputs(domain)
    picks = np.linspace(0, len(corpus.turns) - 1, ROWS).round().astype(int)
    t_rows, g_rows = [], []
    for i in dict.fromkeys(int(k) for k in picks):
        turn = corpus.turns[i]
        before, after = turn.before_dict(), turn.after_dict()
        acts = {"a_sys": tok("a_sys", turn.system_act),
                "a_usr": tok("a_usr", turn.recognised_act)}
        t_rows.append({**{v: tok(v, before[v]) for v in inputs}, **acts,
                       **{f"next_{v}": tok(f"next_{v}", after[v]) for v in t_targets(domain)}})
        g_rows.append({**{v: tok(v, after[v]) for v in observed}, **acts,
                       "m": tok("m", turn.subtask)})
    return {"transitions": t_rows, "subtasks": g_rows}


def compiled_row(manifest, part, target, evidence):
    """The compiled table's row of ``evidence``: parents sorted, the first most significant."""
    tokens = manifest["tokens"]
    row = 0
    for parent in sorted(manifest["parts"][part]["parents"][target]):
        row = row * len(tokens[parent]) + tokens[parent].index(evidence[parent])
    return row


def test_compiled_tables_equal_variable_elimination(fitted, networks):
    domain, directory, manifest, _, _, _ = fitted
    rows = evidence_rows(domain, directory, manifest)
    assert len(rows["transitions"]) >= ROWS - 2
    checked = 0
    with np.load(directory / "models" / "compiled.npz", allow_pickle=False) as data:
        for name, net in networks.items():
            ve = inference_engine(net.model, "ve")
            for target in manifest["parts"][name]["targets"]:
                table = data[f"{name}/{target}"]
                assert table.shape[1] == len(manifest["tokens"][target])
                np.testing.assert_allclose(table.sum(axis=1), 1.0, rtol=0, atol=1e-9)
                np.testing.assert_array_equal(table, net[target].table)
                for row in rows[name]:
                    evidence = {k: v for k, v in row.items() if k not in
                                manifest["parts"][name]["targets"][
                                    manifest["parts"][name]["targets"].index(target):]}
                    factor = ve.query([target], evidence=evidence, show_progress=False)
                    names = [str(s) for s in factor.state_names[target]]
                    answer = np.zeros(len(names))
                    for s, p in zip(names, np.asarray(factor.values, dtype=float)):
                        answer[manifest["tokens"][target].index(s)] = p
                    expected = table[compiled_row(manifest, name, target, evidence)]
                    np.testing.assert_allclose(expected, answer, rtol=0, atol=1e-9,
                                               err_msg=f"{name}/{target} given {evidence}")
                    checked += 1
    assert checked >= (len(manifest["parts"]["transitions"]["targets"]) + 1) * (ROWS - 2)


def test_unseen_parent_configurations_predict_no_change(fitted):
    """The Dirichlet persistence prior: where the corpus is silent, next_X = X is most likely."""
    domain, directory, manifest, _, _, _ = fitted
    corpus = load_corpus(directory / "corpus.jsonl", domain)
    states = manifest["states"]
    seen = {(t.before_dict()["QuestionState"], t.system_act) for t in corpus.turns}
    target = "next_QuestionState"
    assert sorted(manifest["parts"]["transitions"]["parents"][target]) == ["QuestionState",
                                                                          "a_sys"]
    unseen = [(q, a) for q in states["QuestionState"] for a in states["a_sys"]
              if (q, a) not in seen]
    assert unseen
    with np.load(directory / "models" / "compiled.npz", allow_pickle=False) as data:
        table = data[f"transitions/{target}"]
    n_acts = len(states["a_sys"])
    for q, a in unseen[:: max(1, len(unseen) // 50)]:
        row = states["QuestionState"].index(q) * n_acts + states["a_sys"].index(a)
        assert int(np.argmax(table[row])) == states[target].index(q), (q, a)


# ------------------------------------------------------------------------------ learnt world


def test_learnt_world_reads_the_rows_variable_elimination_checked(fitted):
    """LearntWorld's own indexing of compiled.npz (KB, a_sys, a_usr, m, earlier draws) picks
    the same rows as the manifest's parents do."""
    from flexhrl_cli.models.fit import read_fitted
    from flexhrl_cli.world.world import build

    domain, directory, manifest, _, _, _ = fitted
    _, world, compiler = build(domain, learnt=True, fitted=read_fitted(domain))
    corpus = load_corpus(directory / "corpus.jsonl", domain)
    states = manifest["states"]
    targets = manifest["parts"]["transitions"]["targets"]
    network = world.t.network
    assert [compiler.index[t[len("next_"):]] for t in targets] == network.targets
    with np.load(directory / "models" / "compiled.npz", allow_pickle=False) as data:
        for i in np.linspace(0, len(corpus.turns) - 1, ROWS).round().astype(int):
            turn = corpus.turns[int(i)]
            action = states["a_sys"].index(turn.system_act)
            heard = states["a_usr"].index(turn.recognised_act)
            task = states["m"].index(turn.subtask)
            for when, sampler, part in (("before", network, "transitions"),
                                        ("after", world.g, "subtasks")):
                values = turn.before_dict() if when == "before" else turn.after_dict()
                after = turn.after_dict()
                kb = [0] * len(domain.variables)
                for name, value in values.items():
                    kb[compiler.index[name]] = compiler.value_index(name, value)
                evidence = {v: manifest["tokens"][v][states[v].index(values[v])]
                            for v in values}
                evidence.update(a_sys=manifest["tokens"]["a_sys"][action],
                                a_usr=manifest["tokens"]["a_usr"][heard],
                                m=manifest["tokens"]["m"][states["m"].index(turn.subtask)])
                part_targets = manifest["parts"][part]["targets"]
                drawn = [states[t].index(after[t[len("next_"):]]) if t != "next_m" else 0
                         for t in part_targets]
                for t, k in zip(part_targets, drawn):
                    evidence[t] = manifest["tokens"][t][k]
                for (sources, rows), target in zip(sampler.tables, part_targets):
                    row = 0
                    for kind, index, stride in sources:
                        row += (kb[index] if kind == 0 else action if kind == 1 else
                                heard if kind == 2 else task if kind == 3 else
                                drawn[index]) * stride
                    expected = np.cumsum(data[f"{part}/{target}"][
                        compiled_row(manifest, part, target, evidence)])
                    np.testing.assert_allclose(rows[row][:-1], expected[:-1],
                                               rtol=0, atol=1e-12)
                    assert rows[row][-1] == 1.0


EPISODES = 50


@pytest.mark.parametrize("control", ["flexible", "strict"])
def test_learnt_world_training_is_deterministic(fitted, control):
    domain = fitted[0]
    config = TrainConfig(control=control, world="learnt", episodes=EPISODES, seed=3)
    first, second = train(domain, config), train(domain, config)
    assert len(first.curve) == EPISODES
    assert first.curve_dicts() == second.curve_dicts()
    assert first.primitive_steps > 0
    assert type(first.world).__name__ == "LearntWorld"
    other = train(domain, TrainConfig(control=control, world="learnt", episodes=EPISODES,
                                      seed=4))
    assert other.curve_dicts() != first.curve_dicts()
    if control == "strict":
        assert all(r.case1 == 0 and r.case2 == 0 for r in first.curve)


def test_learnt_world_makes_flexible_transitions_only_under_flexible_control(fitted):
    domain = fitted[0]
    flexible = train(domain, TrainConfig(control="flexible", world="learnt", episodes=EPISODES,
                                         seed=1))
    assert sum(r.case1 + r.case2 for r in flexible.curve) > 0


def test_an_act_the_corpus_never_shows_runs_its_declared_effects(fitted):
    """The fitted T and user have no evidence for such an act: the learnt world runs the YAML's
    effects for it (the same draws as the declared world), and the fitted models for the rest."""
    from flexhrl_cli.engine.randomness import RandomStream
    from flexhrl_cli.world.world import build
    from flexhrl_cli.models.fit import read_fitted

    domain, directory, _, _, _, _ = fitted
    _, learnt, compiler = build(domain, learnt=True, fitted=read_fitted(domain))
    _, declared, _ = build(domain)
    shown = set(load_corpus(directory / "corpus.jsonl", domain).system_acts)
    names = [a.name for a in domain.actions]
    assert learnt.declared_only == {i for i, n in enumerate(names) if n not in shown}
    assert learnt.declared_only and len(learnt.declared_only) < len(names)
    initial = [0] * len(domain.variables)
    for name, value in (("ConfScore", "0.2"), ("QuestionState", "askedWithAnswers"),
                        ("AnswerState", "unanswered")):
        initial[compiler.index[name]] = compiler.value_index(name, value)
    for action in sorted(learnt.declared_only):
        runs = []
        for world in (learnt, declared):
            kb, said = list(initial), []
            world.execute(action, kb, RandomStream(np.random.default_rng(7)), said)
            runs.append((kb, said))
        assert runs[0] == runs[1], names[action]
    fitted_act = min(set(range(len(names))) - learnt.declared_only)
    u = RandomStream(np.random.default_rng(7))
    learnt.execute(fitted_act, list(initial), u, [])
    assert learnt._fresh  # a fitted act: G is drawn next


def test_g_sees_the_focus_variable_as_the_world_has_it_when_g_is_drawn(fitted):
    """On a turn where the corpus's wizard moved to another subtask, the turn's "after" state
    already names the new subtask in the focus variable; G's row must hold the subtask the turn
    was in (the world draws G before the focus changes), or G would read its answer off it."""
    from flexhrl_cli.models.fit import _rows, vocabulary

    domain, directory, _, _, _, _ = fitted
    corpus = load_corpus(directory / "corpus.jsonl", domain)
    vocab = vocabulary(domain, corpus)
    tokens = vocab.tokens()
    focus = domain.focus_variable
    _, g_rows = _rows(domain, list(corpus.turns), tokens, vocab)
    moved = [(turn, row) for turn, row in zip(corpus.turns, g_rows)
             if turn.subtask != turn.next_subtask and turn.before_dict()[focus] != dict(turn.after)[focus]]
    assert moved  # the fixture's corpus has switches
    for turn, row in moved:
        assert row[focus] == tokens[focus][vocab.states[focus].index(turn.before_dict()[focus])]
        other = [v.name for v in domain.observed_variables if v.name != focus][0]
        assert row[other] == tokens[other][vocab.states[other].index(dict(turn.after)[other])]


def test_the_user_model_that_sees_the_state_is_fitted_saved_and_drawn(fitted, tmp_path):
    """models.user: state: BIC's variables in the manifest, a StateUser in user.json, and the
    learnt world drawing the user's acts from the state (a few greedy dialogues run)."""
    from flexhrl_cli.models.fit import read_fitted
    from flexhrl_cli.world.stateuser import StateUser
    from flexhrl_cli.world.world import build

    _, directory, _, _, _, _ = fitted
    shutil.copy(directory / "corpus.jsonl", tmp_path / "corpus.jsonl")
    domain = load_quiz(tmp_path, **{"models.user": "state"})
    manifest = fit_models(domain)
    figures = manifest["fidelity"]["user"]
    assert figures["model"] == "state" and figures["state_variables"]
    names = {v.name for v in domain.variables}
    assert set(figures["state_variables"].values()) <= names
    _, world, _ = build(domain, learnt=True, fitted=read_fitted(domain))
    assert isinstance(world.user, StateUser) and world._sees_state
    seen, draw = [], world.user.draw
    world.user.draw = lambda a, m, u, kb=(): (seen.append(list(kb)), draw(a, m, u, kb))[1]
    kb = [len(v.values) - 1 for v in domain.variables]  # a state the user's draw must see
    act = next(a for a in world.user.variables)
    from flexhrl_cli.engine.randomness import RandomStream
    world.execute(act, list(kb), RandomStream(np.random.default_rng(0)), None)
    assert seen == [kb]
    result = train(domain, TrainConfig(world="learnt", episodes=20, seed=0))
    assert len(result.curve) == 20 and result.primitive_steps > 0
    assert isinstance(result.world.user, StateUser)  # trained in the learnt world


def test_the_learnt_worlds_user_memory_skips_the_repeats(fitted, tmp_path):
    """models.memory: pending (the quiz's): an act the fit found to change nothing in most of
    its turns (insisting) leaves the user's memory at what they said before, in the world as in
    the fit; with memory last there are no repeats."""
    from flexhrl_cli.engine.randomness import RandomStream
    from flexhrl_cli.models.fit import read_fitted
    from flexhrl_cli.world.world import build

    _, directory, _, _, _, _ = fitted
    shutil.copy(directory / "corpus.jsonl", tmp_path / "corpus.jsonl")
    last = fit_models(load_quiz(tmp_path, **{"models.memory": "last"}))
    assert last["fidelity"]["user"]["repeats"] == []
    # the support rule off: every context is the fitted user's, as the memory test needs
    domain = load_quiz(tmp_path, **{"models.memory": "pending", "models.support.min_count": 0})
    manifest = fit_models(domain)
    repeats = manifest["fidelity"]["user"]["repeats"]
    assert repeats  # the fixture's corpus has people who insist
    _, world, _ = build(domain, learnt=True, fitted=read_fitted(domain))
    acts = world.acts
    assert world._repeats == {acts.index(w) for w in repeats}
    said = iter([acts.index("SwitchRole(Asker=user)"), acts.index(repeats[0]),
                 acts.index("Provide(Answer)")])
    world.user.draw = lambda a, m, u, *rest: next(said)
    u = RandomStream(np.random.default_rng(0))
    kb = [0] * len(domain.variables)
    act = min(set(range(len(domain.actions))) - world.declared_only)
    memories = []
    for _ in range(3):
        world.execute(act, list(kb), u, None)
        memories.append(acts[world._memory])
    assert memories == ["SwitchRole(Asker=user)", "SwitchRole(Asker=user)", "Provide(Answer)"]
