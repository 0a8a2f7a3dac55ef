"""models/classifier.py: the naive-Bayes network of the recogniser, checked by hand."""

from __future__ import annotations

import numpy as np
import pytest

from flexhrl_cli.models.bayesnet import inference_engine
from flexhrl_cli.models.classifier import class_prior, class_query, fit_naive_bayes, state_tokens

ROWS = [{"c": "a", "f": "1", "g": "x"}, {"c": "a", "f": "1", "g": "y"},
        {"c": "a", "f": "0", "g": "x"}, {"c": "b", "f": "0", "g": "x"}]
STATES = {"c": ["a", "b"], "f": ["0", "1"], "g": ["x", "y"]}


@pytest.fixture(scope="module")
def network():
    # BDeu with a sample size per variable: a cell gets ess / (parent configurations · states)
    return fit_naive_bayes(ROWS, STATES, "c", ("f", "g"), {"c": 2.0, "f": 4.0, "g": 8.0})


def test_parameters_are_bdeu_with_each_variables_own_sample_size(network):
    # P(c): (N_k + 2/2) / (4 + 2) with N_a = 3, N_b = 1
    assert np.allclose(class_prior(network, "c"), [4 / 6, 2 / 6])
    # P(f | c): one pseudo-count a cell (4 / (2 · 2)); P(g | c): two (8 / (2 · 2))
    f = network["f"].table  # rows: the parent's states (a, b); columns: f's states (0, 1)
    assert np.allclose(f, [[(1 + 1) / (3 + 2), (2 + 1) / (3 + 2)],
                           [(1 + 1) / (1 + 2), (0 + 1) / (1 + 2)]])
    g = network["g"].table
    assert np.allclose(g, [[(2 + 2) / (3 + 4), (1 + 2) / (3 + 4)],
                           [(1 + 2) / (1 + 4), (0 + 2) / (1 + 4)]])
    assert network.targets == ("f", "g") and network["f"].parents == ("c",)


def test_the_class_posterior_by_inference_is_bayes_rule(network):
    # P(c | f = 1, g = y) ∝ P(c) P(f = 1 | c) P(g = y | c)
    a, b = 4 / 6 * 3 / 5 * 3 / 7, 2 / 6 * 1 / 3 * 2 / 5
    got = class_query(inference_engine(network.model, "ve"), "c", {"f": "1", "g": "y"})
    assert got == pytest.approx({"a": a / (a + b), "b": b / (a + b)})


def test_class_prior_refuses_a_variable_that_is_not_the_root(network):
    with pytest.raises(ValueError, match="root"):
        class_prior(network, "f")


def test_state_tokens_are_bif_safe_distinct_and_in_order():
    assert state_tokens(["Confirm(no)", "Confirm_no_", "1st"]) == [
        "Confirm_no_", "Confirm_no__2", "v1st"]
