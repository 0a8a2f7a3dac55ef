"""The pgmpy-backed Bayesian networks and their compiled numpy tables (flexhrl_cli.models.bayesnet).

One synthetic data set, made here with a seeded generator: five features f0..f4, an action a
and two class labels whose true parents are known (t1 <- f0, a; t2 <- f1, f2).  f0 and t1 each
have a state that never occurs in the data, to check BDeu smoothing.
"""

from __future__ import annotations

import itertools
import math
import re

import numpy as np
import pytest

pytest.importorskip("pgmpy")

from flexhrl_cli.engine.randomness import RandomStream  # noqa: E402
from flexhrl_cli.errors import OutputError, SpecError  # noqa: E402
from flexhrl_cli.models.bayesnet import (  # noqa: E402
    CompiledConditional,
    compile_network,
    fit_network,
    load_network,
    save_network,
)

STATES = {
    "f0": ["0", "1", "2", "3"],          # "3" never occurs
    "f1": ["0", "1", "2"],
    "f2": ["0", "1", "2"],
    "f3": ["0", "1", "2"],
    "f4": ["lo", "hi"],
    "a": ["stay", "up", "down"],
    "t1": ["0", "1", "2", "never"],      # "never" never occurs
    "t2": ["lo", "hi"],
}
TARGETS = ["t1", "t2"]
TRUE_PARENTS = {"t1": {"f0", "a"}, "t2": {"f1", "f2"}}
INPUTS = [v for v in STATES if v not in TARGETS]
N_ROWS = 1500


def make_rows(n: int = N_ROWS, seed: int = 20140701) -> list[dict[str, str]]:
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        f = [int(rng.integers(3)) for _ in range(4)]
        a = rng.choice(["stay", "up", "down"], p=[0.6, 0.25, 0.15])
        shift = {"stay": 0, "up": 1, "down": 2}[a]
        t1 = (f[0] + shift) % 3 if rng.random() < 0.85 else int(rng.integers(3))
        t2 = ("hi" if f[1] + f[2] >= 3 else "lo") if rng.random() < 0.9 else rng.choice(["lo", "hi"])
        rows.append({"f0": str(f[0]), "f1": str(f[1]), "f2": str(f[2]), "f3": str(f[3]),
                     "f4": rng.choice(["lo", "hi"]), "a": str(a), "t1": str(t1), "t2": str(t2)})
    return rows


@pytest.fixture(scope="module")
def rows() -> list[dict[str, str]]:
    return make_rows()


@pytest.fixture(scope="module")
def net(rows):
    return fit_network(rows, STATES, TARGETS)


def random_evidence(rng: np.random.Generator) -> dict[str, str]:
    return {v: STATES[v][int(rng.integers(len(STATES[v])))] for v in INPUTS}


# (a) structure ----------------------------------------------------------------------------


def test_targets_are_leaves_with_their_true_parents(net):
    for t in TARGETS:
        assert list(net.model.successors(t)) == []
        parents = set(net.model.get_parents(t))
        assert TRUE_PARENTS[t] <= parents, (t, parents)
        assert not parents & set(TARGETS)
        assert set(net.parents(t)) == parents and list(net.parents(t)) == sorted(parents)
    assert net.forced_parents == {}
    # white list: only edges from non-targets into targets
    assert all(a in INPUTS and b in TARGETS for a, b in net.edges)
    # the search's time is recorded (its speed is bench/'s business, never a test's)
    assert net.structure_seconds is not None and net.structure_seconds >= 0


def test_fixed_structure_skips_the_search(rows):
    fixed = fit_network(rows, STATES, TARGETS, structure="fixed",
                        parents={"t1": ["f0", "a"], "t2": ["f2", "f1"]})
    assert fixed.edges == [("a", "t1"), ("f0", "t1"), ("f1", "t2"), ("f2", "t2")]
    assert fixed["t2"].parents == ("f1", "f2") and fixed["t2"].parent_cards == (3, 3)
    assert fixed["t1"].table.shape == (3 * 4, 4)
    with pytest.raises(ValueError, match="later targets"):
        fit_network(rows, STATES, TARGETS, structure="fixed", parents={"f3": ["t1"]})


def test_isolated_target_gets_the_best_single_parent(rows):
    rng = np.random.default_rng(5)
    noisy = [dict(r, t2=("lo", "hi")[int(rng.integers(2))]) for r in rows]  # t2 is pure noise
    fitted = fit_network(noisy, STATES, TARGETS)
    assert set(fitted.forced_parents) == {"t2"}
    assert fitted.parents("t2") == (fitted.forced_parents["t2"],)
    assert fitted.forced_parents["t2"] in INPUTS


def test_bad_data_is_refused():
    with pytest.raises(ValueError, match="not one of"):
        fit_network([dict(make_rows(3)[0], f1="7")] * 3, STATES, TARGETS)
    with pytest.raises(ValueError, match="no value for 'a'"):
        fit_network([{k: v for k, v in make_rows(1)[0].items() if k != "a"}], STATES, TARGETS)
    with pytest.raises(ValueError, match="not variables"):
        fit_network(make_rows(3), STATES, ["nope"])


def test_numpy_bdeu_score_matches_pgmpy_when_every_state_occurs(rows):
    from pgmpy.structure_score import BDeu

    from flexhrl_cli.models.bayesnet import _bdeu_score_class, _frame

    seen = {k: v for k, v in STATES.items() if k not in ("f0", "t1")}  # all states observed
    frame = _frame(rows, list(seen), seen)
    ours = _bdeu_score_class()(frame, equivalent_sample_size=5.0, state_names=seen)
    theirs = BDeu(frame, equivalent_sample_size=5.0, state_names=seen)
    for child, parents in [("t2", ()), ("t2", ("f1",)), ("t2", ("f1", "f2")),
                           ("t2", ("a", "f1", "f4")), ("f3", ("a",))]:
        assert ours.local_score(child, parents) == pytest.approx(
            theirs.local_score(child, parents), rel=1e-12, abs=1e-9)


# (b) compiled tables = pgmpy's answers ----------------------------------------------------


def test_compiled_probabilities_equal_variable_elimination(net):
    rng = np.random.default_rng(11)
    for _ in range(50):
        evidence = random_evidence(rng)
        row = net.encode(evidence)
        for t in TARGETS:
            exact = net.query(t, evidence)
            compiled = net[t].probabilities(row)
            assert list(exact) == list(net[t].states)
            np.testing.assert_allclose(compiled, list(exact.values()), rtol=0, atol=1e-9)


def test_index_is_mixed_radix_first_parent_most_significant(net):
    c = net["t1"]
    assert c.parents == ("a", "f0") and c.parent_cards == (3, 4)
    assert c.index({"a": 2, "f0": 1}) == 2 * 4 + 1
    rows = [dict(zip(c.parents, combo)) for combo in
            itertools.product(*(range(k) for k in c.parent_cards))]
    assert [c.index(r) for r in rows] == list(range(math.prod(c.parent_cards)))
    cpd = net.model.get_cpds("t1")  # the CPD itself, in pgmpy's own layout
    assert list(cpd.variables[1:]) == ["a", "f0"]
    np.testing.assert_array_equal(c.table, cpd.get_values().T)


# (c) BDeu: unseen values keep probability -------------------------------------------------


def test_unseen_values_have_nonzero_probability(net):
    t1 = net["t1"]
    never = t1.states.index("never")
    assert (t1.table[:, never] > 0).all()
    assert (net["t2"].table > 0).all()
    # a parent configuration with the unseen f0 = "3": no data, so the BDeu prior alone: uniform
    row = net.encode({"f0": "3", "a": "up"})
    np.testing.assert_allclose(t1.probabilities(row), np.full(4, 0.25), rtol=0, atol=1e-12)
    assert net.query("t1", {"f0": "3", "a": "up"})["never"] == pytest.approx(0.25, abs=1e-12)
    f0 = net.model.get_cpds("f0")
    assert f0.get_values()[STATES["f0"].index("3"), 0] > 0


# (d) sampling ---------------------------------------------------------------------------


def test_sampling_frequencies_match_the_table(net):
    u = RandomStream(np.random.default_rng(3))
    for t, evidence in [("t1", {"f0": "1", "a": "down"}), ("t2", {"f1": "2", "f2": "1"})]:
        c = net[t]
        row = net.encode({k: evidence.get(k, STATES[k][0]) for k in INPUTS})
        draws = np.array([c.sample(row, u) for _ in range(50_000)])
        freq = np.bincount(draws, minlength=c.card) / draws.size
        np.testing.assert_allclose(freq, c.probabilities(row), rtol=0, atol=0.01)


def test_sampler_never_draws_a_zero_probability_state():
    table = np.array([[0.0, 0.3, 0.7, 0.0], [1.0, 0.0, 0.0, 0.0], [0.1, 0.2, 0.3, 0.4]])
    c = CompiledConditional("y", ("x",), (3,), table, states=("a", "b", "c", "d"))
    for u in (0.0, 0.3 - 1e-12, 0.3, 0.999999999999, np.nextafter(1.0, 0.0)):
        assert c.sample({"x": 0}, lambda u=u: u) in (1, 2)
        assert c.sample({"x": 1}, lambda u=u: u) == 0
    assert c.sample({"x": 2}, lambda: np.nextafter(1.0, 0.0)) == 3
    assert c.sample_state({"x": 0}, lambda: 0.5) == "c"


# (e) BIF round trip ---------------------------------------------------------------------


def test_bif_round_trip_gives_the_same_tables(net, tmp_path):
    path = tmp_path / "sub" / "transitions.bif"
    path.parent.mkdir()
    save_network(net, path)
    assert [p.name for p in path.parent.iterdir()] == ["transitions.bif"]  # no temporary left
    text = path.read_text(encoding="utf-8")
    # BIF precision: str(numpy.float64), the shortest repr that round-trips (up to 17 digits)
    value = float(net["t1"].table[0, 0])
    assert repr(value) in text
    assert text.count("property flexhrl_role = target ;") == 2
    back = load_network(path)
    assert back.targets == ("t1", "t2")
    assert back.states == net.states
    again = compile_network(back.model, TARGETS)
    for t in TARGETS:
        for c in (back[t], again[t]):
            assert c.parents == net[t].parents and c.states == net[t].states
            np.testing.assert_allclose(c.table, net[t].table, rtol=0, atol=1e-6)
            np.testing.assert_array_equal(c.table, net[t].table)  # in fact bit for bit
    evidence = random_evidence(np.random.default_rng(2))
    assert back.query("t1", evidence) == pytest.approx(net.query("t1", evidence), abs=1e-12)


def test_names_bif_cannot_hold_are_refused_on_save(rows, tmp_path):
    states = dict(STATES, f4=["lo,w", "hi"])
    data = [dict(r, f4="lo,w" if r["f4"] == "lo" else "hi") for r in rows[:200]]
    fitted = fit_network(data, states, TARGETS, structure="fixed", parents={"t1": ["f4"]})
    path = tmp_path / "bad.bif"
    with pytest.raises(OutputError, match="cannot be written to BIF"):
        save_network(fitted, path)
    assert not path.exists()


# (f) corrupt files ----------------------------------------------------------------------


@pytest.mark.parametrize("damage", ["truncate", "garbage", "letters", "sum", "states", "empty"])
def test_corrupt_bif_gives_a_one_line_spec_error(net, tmp_path, damage):
    good = tmp_path / "good.bif"
    save_network(net, good)
    text = good.read_text(encoding="utf-8")
    first = re.search(r"table ([0-9.e-]+)", text).group(1)
    broken = {
        "truncate": text[: len(text) // 2],
        "garbage": "\x00\x01 not a network {{{",
        "letters": text.replace(first, "abc", 1),
        "sum": text.replace(first, "0.999", 1),
        "states": text.replace("{ stay, up, down }", "{ stay, up }", 1),
        "empty": "",
    }[damage]
    path = tmp_path / "broken.bif"
    path.write_text(broken, encoding="utf-8")
    with pytest.raises(SpecError) as info:
        load_network(path)
    line = str(info.value)
    assert "\n" not in line and line.startswith(f"{path}: ")
    assert info.value.where == str(path)


def test_missing_file_and_unmarked_targets(net, tmp_path):
    with pytest.raises(SpecError, match="cannot read"):
        load_network(tmp_path / "absent.bif")
    path = tmp_path / "plain.bif"
    save_network(net, path)
    path.write_text(path.read_text().replace("    property flexhrl_role = target ;\n", ""))
    with pytest.raises(SpecError, match="no variable is marked"):
        load_network(path)
    assert load_network(path, targets=["t2"]).targets == ("t2",)
    with pytest.raises(SpecError, match="later targets"):
        load_network(path, targets=["a"])  # a is t1's parent


def test_fast_bif_reader_reads_what_pgmpys_reader_reads(net, tmp_path):
    """load_network's reader (grammars built once, ASCII) = pgmpy's stock BIFReader."""
    from pgmpy.readwrite import BIFReader

    from flexhrl_cli.models.bayesnet import _bif_reader

    path = tmp_path / "n.bif"
    save_network(net, path)
    text = path.read_text(encoding="utf-8")
    stock = BIFReader(string=text, include_properties=True)
    fast = _bif_reader(text)
    assert fast.variable_states == stock.variable_states
    assert fast.variable_parents == stock.variable_parents
    assert fast.variable_properties == stock.variable_properties
    assert fast.variable_cpds.keys() == stock.variable_cpds.keys()
    for var, values in stock.variable_cpds.items():
        np.testing.assert_array_equal(fast.variable_cpds[var], values)


# (g) targets in order: joint sampling, determinism ------------------------------------------


def make_joint_rows(n: int = 1200, seed: int = 7) -> list[dict[str, str]]:
    """t2 copies t1 (mostly), t1 follows f0: only an edge t1 -> t2 makes the pair coherent."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        f0 = int(rng.integers(3))
        t1 = f0 if rng.random() < 0.6 else int(rng.integers(3))
        t2 = t1 if rng.random() < 0.95 else int(rng.integers(3))
        rows.append({"f0": str(f0), "f1": str(int(rng.integers(3))), "t1": str(t1),
                     "t2": str(t2)})
    return rows


JOINT_STATES = {"f0": ["0", "1", "2"], "f1": ["0", "1", "2"], "t1": ["0", "1", "2"],
                "t2": ["0", "1", "2"]}


@pytest.fixture(scope="module")
def ordered():
    return fit_network(make_joint_rows(), JOINT_STATES, ["t1", "t2"], target_order=True,
                       max_indegree=2)


def test_an_earlier_target_becomes_a_parent_and_never_the_reverse(ordered):
    assert ("t1", "t2") in ordered.edges and ("t2", "t1") not in ordered.edges
    with pytest.raises(ValueError, match="later targets"):
        fit_network(make_joint_rows(200), JOINT_STATES, ["t1", "t2"], structure="fixed",
                    parents={"t1": ["t2"]})


def test_joint_sampler_matches_pgmpys_joint_distribution(ordered):
    """P(t1, t2 | f0, f1) by ancestral sampling from compiled tables = pgmpy's joint query."""
    from flexhrl_cli.models.bayesnet import inference_engine

    ve = inference_engine(ordered.model, "ve")
    u = RandomStream(np.random.default_rng(3))
    for f0, f1 in (("0", "1"), ("2", "0")):
        factor = ve.query(["t1", "t2"], evidence={"f0": f0, "f1": f1}, show_progress=False)
        joint = np.asarray(factor.values, dtype=float)
        order = [factor.state_names[v] for v in factor.variables]
        row = ordered.encode({"f0": f0, "f1": f1})
        n = 20_000
        counts = np.zeros((3, 3))
        for _ in range(n):
            draw = ordered.sample_joint(row, u)
            counts[draw["t1"], draw["t2"]] += 1
        for i, a in enumerate(order[0]):
            for j, b in enumerate(order[1]):
                values = {factor.variables[0]: JOINT_STATES["t1"].index(a),
                          factor.variables[1]: JOINT_STATES["t2"].index(b)}
                p = ordered.joint_probability(row, values)
                assert p == pytest.approx(joint[i, j], abs=1e-9)
                k1, k2 = values["t1"], values["t2"]
                assert counts[k1, k2] / n == pytest.approx(joint[i, j], abs=0.012)


def tied_rows(n: int = 400, seed: int = 2) -> list[dict[str, str]]:
    """Two identical inputs: adding either as t's parent scores the same (a tie)."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        x = int(rng.integers(3))
        t = x if rng.random() < 0.9 else int(rng.integers(3))
        rows.append({"a": "0", "zeta": str(x), "alpha": str(x), "mid": str(x), "t": str(t)})
    return rows


def test_ties_are_broken_in_the_order_of_states_whatever_the_string_hashing():
    import json
    import os
    import subprocess
    import sys

    script = (
        "import json, sys\n"
        "sys.path.insert(0, 'tests/models')\n"
        "from test_bayesnet import tied_rows\n"
        "from flexhrl_cli.models.bayesnet import fit_network\n"
        "states = {v: ['0', '1', '2'] for v in ('zeta', 'alpha', 'mid', 't')}\n"
        "states = {'a': ['0'], **states}\n"
        "net = fit_network(tied_rows(), states, ['t'], max_indegree=1)\n"
        "print(json.dumps(net.edges))\n")
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    outputs = set()
    for seed in ("0", "1", "2", "3"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        done = subprocess.run([sys.executable, "-c", script], cwd=root, env=env,
                              capture_output=True, text=True, check=True)
        outputs.add(done.stdout.strip())
    assert len(outputs) == 1
    # the first of the tied inputs in the order of ``states`` wins
    assert json.loads(outputs.pop()) == [["zeta", "t"]]


def test_the_fast_bif_text_is_pgmpys_byte_for_byte(net, ordered):
    from pgmpy.readwrite import BIFWriter

    from flexhrl_cli.models.bayesnet import _bif_text

    for network in (net, ordered):
        assert _bif_text(network.model) == str(BIFWriter(network.model))
