"""Equation (7) with SMDP discounting, by hand.

The pure functions first, then one episode on a two-level hand-made hierarchy::

    root: state S in {0, 1}; at S=0 only the composite action X, at S=1 only the primitive fin
    X:    three primitive ticks (tau = 3), the third one sets S = 1 and ends X (terminal)

Both Q-functions are linear with θ0 and one template, so every update moves two weights by
α δ / 2 (α is divided by the number of active features, θ0 included).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexhrl_cli.engine import (CONTINUE, GOAL, TERMINAL, FlexHSMQ, Hierarchy, LinearQ, Task,
                                linear_td_update, smdp_target, td_error)

ALPHA, GAMMA = 0.5, 0.9
S, T, END = 0, 1, 2
RADICES = [2, 4, 2]
TICK, FIN = 0, 1


# -- the pure functions ------------------------------------------------------------------------
@pytest.mark.parametrize("r, gamma, tau, nxt, expected", [
    (1.0, 0.9, 1, 2.0, 1.0 + 0.9 * 2.0),
    (-2.71, 0.9, 3, 1.7, -2.71 + 0.729 * 1.7),
    (0.5, 0.95, 7, -3.0, 0.5 + 0.95 ** 7 * -3.0),
    (4.0, 0.5, 0, 8.0, 12.0),
    (3.0, 0.9, 5, 0.0, 3.0),
])
def test_smdp_target(r, gamma, tau, nxt, expected):
    assert smdp_target(r, gamma, tau, nxt) == pytest.approx(expected, abs=1e-12)
    assert smdp_target(r, gamma, tau, nxt) == pytest.approx(r + gamma ** tau * nxt, abs=1e-12)


def test_td_error():
    assert td_error(5.0, 3.5) == 1.5
    assert td_error(-1.0, 2.0) == -3.0


def test_linear_td_update_divides_alpha_by_active_features():
    theta = [1.0, 2.0, 3.0, 4.0]
    linear_td_update(theta, [0, 2], 0.5, 2.0)  # step = 0.5 * 2 / 2 = 0.5
    assert theta == [1.5, 2.0, 3.5, 4.0]
    linear_td_update(theta, [1, 2, 3], 0.3, -1.0)  # step = -0.1
    assert theta == pytest.approx([1.5, 1.9, 3.4, 3.9], abs=1e-12)


def test_linear_td_update_moves_q_by_alpha_delta():
    theta = [0.25, -1.0, 0.5, 2.0, 0.0]
    active = [0, 1, 3]
    q = sum(theta[i] for i in active)
    linear_td_update(theta, active, 0.2, 3.0)
    assert sum(theta[i] for i in active) == pytest.approx(q + 0.2 * 3.0, abs=1e-12)
    assert theta[2] == 0.5 and theta[4] == 0.0


def _root(reward=lambda a, same, outcome, kb: 0.5 if a == 0 else 0.0, goal=7.0):
    return Task(
        index=0, name="root", state_vars=(S,), radices=(2,), actions=("X", "fin"),
        children=(1, -1), primitives=(-1, FIN),
        available=lambda kb: (0,) if kb[S] == 0 else (1,), decision_vars=(S,),
        outcome=lambda kb: GOAL if kb[END] == 1 else CONTINUE,
        reward=reward, pseudo=(goal, 0.0), templates=((S,),), bias=True)


def _x(step=-1.0, terminal=10.0):
    return Task(
        index=1, name="X", state_vars=(T,), radices=(4,), actions=("tick",),
        children=(-1,), primitives=(TICK,),
        available=lambda kb: (0,) if kb[T] < 3 else (), decision_vars=(T,),
        outcome=lambda kb: TERMINAL if kb[T] == 3 else CONTINUE,
        reward=lambda a, same, outcome, kb: step, pseudo=(0.0, terminal),
        templates=((T,),), bias=True)


class TickEnv:
    n_vars = 3

    def reset(self, kb, u):
        kb[:] = [0, 0, 0]

    def execute(self, action, kb, u, said):
        if action == TICK:
            kb[T] += 1
            if kb[T] == 3:
                kb[S] = 1
        elif action == FIN:
            kb[END] = 1

    def react(self, task, kb, u, said):
        pass

    def focus(self, task, kb, u):
        return task

    def on_focus(self, task, kb):
        pass

    def success(self, kb):
        return kb[END] == 1


def _learner(root, x, flexible):
    learner = FlexHSMQ(Hierarchy([root, x], GAMMA), TickEnv(), flexible=flexible, alpha=ALPHA,
                       rng=np.random.default_rng(0), max_steps=50, kb_radices=RADICES)
    # root weights: θ0, (S=0, X), (S=0, fin), (S=1, X), (S=1, fin); set so that the γ^τ term
    # and the old estimate both matter
    learner.q[0].weights[:] = [0.2, 0.3, 0.0, 0.0, 1.5]
    return learner


def test_weight_layout():
    q = LinearQ(_root(), RADICES)
    assert q.size == 5 and q.bias and q.dense
    assert q.offsets([0, 0, 0]) == (1,)
    assert q.offsets([1, 0, 0]) == (3,)
    assert q.active((3,), 1) == [0, 4]
    q.weights[:] = [0.2, 0.3, 0.0, 0.0, 1.5]
    assert q.value((3,), 1) == pytest.approx(1.7)
    assert q.value((1,), 0) == pytest.approx(0.5)


# Hand computation with α = 0.5, γ = 0.9 (each step moves θ0 and one template weight by α δ / 2).
#
# X (all weights 0; θ0, then T=0..3 for the one action tick):
#   tick T0→T1: q = 0,         target = -1 + .9·(θ0 + θT1 = 0) = -1
#               δ = -1,        step = -.25        → θ0 = -.25,    θT0 = -.25
#   tick T1→T2: q = -.25,      target = -1 + .9·(-.25) = -1.225
#               δ = -.975,     step = -.24375     → θ0 = -.49375, θT1 = -.24375
#   tick T2→T3: terminal,      q = -.49375, target = -1 + 10 (terminal pseudo-reward) = 9
#               δ = 9.49375,   step = 2.3734375   → θ0 = 1.8796875, θT2 = 2.3734375
#   X returns r_X = -1 - .9 - .81 = -2.71 (its pseudo-reward 10 is NOT passed up), τ = 3
#
# root (θ = [.2, .3, 0, 0, 1.5]):
#   X at S=0:   r = -2.71 + .5 (root's own reward for X) = -2.21
#               q = .2 + .3 = .5, max_a' Q(S=1, a') = Q(S=1, fin) = .2 + 1.5 = 1.7
#               target = -2.21 + .9^3 · 1.7 = -.9707, δ = -1.4707, step = -.367675
#               → θ0 = -.167675, θ(S0,X) = -.067675
#   fin at S=1: goal, q = -.167675 + 1.5 = 1.332325, target = 0 + 7 (goal pseudo) = 7
#               δ = 5.667675, step = 1.41691875 → θ0 = 1.24924375, θ(S1,fin) = 2.91691875
ROOT_AFTER = [1.24924375, -0.067675, 0.0, 0.0, 2.91691875]
X_AFTER = [1.8796875, -0.25, -0.24375, 2.3734375, 0.0]


@pytest.mark.parametrize("flexible", [False, True])
def test_one_episode_by_hand(flexible):
    learner = _learner(_root(), _x(), flexible)
    ep = learner.run_episode(0.0)
    assert ep.steps == 4 and ep.success
    assert learner.q[1].weights == pytest.approx(X_AFTER, abs=1e-12)
    assert learner.q[0].weights == pytest.approx(ROOT_AFTER, abs=1e-12)
    # the dialogue reward: X's three -1, the root's 0.5 for X and its goal 7, undiscounted
    assert ep.reward == pytest.approx(-3.0 + 0.5 + 7.0, abs=1e-12)
    # the learner's return, Algorithm 1 lines 22-23 in the root: r_X + γ^3 (0 + goal 7), X
    # having taken three primitive steps (one clock for γ, eq. 3)
    assert ep.discounted_return == pytest.approx(-2.21 + 0.9 ** 3 * 7.0, abs=1e-12)
    assert ep.end == "goal"


def test_one_episode_from_the_formulas():
    """The same numbers, recomputed with the library's pure functions and γ^τ, τ = 3."""
    learner = _learner(_root(), _x(), False)
    learner.run_episode(0.0)
    theta = [0.2, 0.3, 0.0, 0.0, 1.5]
    r_x = -1.0 + GAMMA * -1.0 + GAMMA ** 2 * -1.0
    q = theta[0] + theta[1]
    target = smdp_target(r_x + 0.5, GAMMA, 3, theta[0] + theta[4])
    linear_td_update(theta, [0, 1], ALPHA, td_error(target, q))
    q = theta[0] + theta[4]
    linear_td_update(theta, [0, 4], ALPHA, td_error(smdp_target(7.0, GAMMA, 1, 0.0), q))
    assert learner.q[0].weights == pytest.approx(theta, abs=1e-12)
    # with γ^1 instead of γ^τ the result would differ
    wrong = [0.2, 0.3, 0.0, 0.0, 1.5]
    linear_td_update(wrong, [0, 1], ALPHA,
                     td_error(smdp_target(r_x + 0.5, GAMMA, 1, 1.7), 0.5))
    assert learner.q[0].weights[1] != pytest.approx(wrong[1], abs=1e-6)


def test_child_pseudo_rewards_are_not_passed_up():
    base = _learner(_root(), _x(terminal=10.0), False)
    base.run_episode(0.0)
    other = _learner(_root(), _x(terminal=1000.0), False)
    other.run_episode(0.0)
    assert other.q[0].weights == pytest.approx(base.q[0].weights, abs=1e-12)
    assert other.q[1].weights != pytest.approx(base.q[1].weights, abs=1e-6)  # used by X itself


def test_child_goal_pseudo_reward_is_not_passed_up():
    # the same with X's goal instead of terminal pseudo-reward
    def x_goal(bonus):
        x = _x(terminal=0.0)
        x.outcome = lambda kb: GOAL if kb[T] == 3 else CONTINUE
        x.pseudo = (bonus, 0.0)
        return x
    base = _learner(_root(), x_goal(10.0), False)
    base.run_episode(0.0)
    other = _learner(_root(), x_goal(-500.0), False)
    other.run_episode(0.0)
    assert other.q[0].weights == pytest.approx(base.q[0].weights, abs=1e-12)
    assert base.q[0].weights == pytest.approx(ROOT_AFTER, abs=1e-12)


def test_child_rewards_are_passed_up():
    learner = _learner(_root(), _x(step=-2.0), False)
    learner.run_episode(0.0)
    theta = [0.2, 0.3, 0.0, 0.0, 1.5]
    r = -2.0 * (1 + GAMMA + GAMMA ** 2) + 0.5
    linear_td_update(theta, [0, 1], ALPHA, smdp_target(r, GAMMA, 3, 1.7) - 0.5)
    linear_td_update(theta, [0, 4], ALPHA, 7.0 - (theta[0] + theta[4]))
    assert learner.q[0].weights == pytest.approx(theta, abs=1e-12)
    assert learner.q[0].weights != pytest.approx(ROOT_AFTER, abs=1e-6)


def test_no_learning_leaves_weights():
    learner = _learner(_root(), _x(), False)
    ep = learner.run_episode(0.0, learn=False)
    assert learner.q[0].weights == [0.2, 0.3, 0.0, 0.0, 1.5]
    assert learner.q[1].weights == [0.0] * 5
    assert ep.reward == pytest.approx(4.5, abs=1e-12)
    assert ep.discounted_return == pytest.approx(-2.21 + 0.9 ** 3 * 7.0, abs=1e-12)


def test_child_pseudo_rewards_are_not_in_the_dialogue_reward():
    base = _learner(_root(), _x(terminal=10.0), False).run_episode(0.0, learn=False)
    other = _learner(_root(), _x(terminal=1000.0), False).run_episode(0.0, learn=False)
    assert base.reward == other.reward == pytest.approx(4.5, abs=1e-12)
    # the root's own goal reward is counted
    no_goal = _learner(_root(goal=0.0), _x(), False).run_episode(0.0, learn=False)
    assert no_goal.reward == pytest.approx(-2.5, abs=1e-12)


@pytest.mark.parametrize("bias", [True, False])
def test_in_place_update_is_linear_td_update(bias):
    """LinearQ.update works in place for speed; it must equal equation (7)'s pure functions."""
    task = Task(index=0, name="t", state_vars=(S, T), radices=(2, 4), actions=("a", "b", "c"),
                children=(-1, -1, -1), primitives=(0, 1, 2), available=lambda kb: (0, 1, 2),
                decision_vars=(S, T), outcome=lambda kb: CONTINUE,
                reward=lambda a, same, outcome, kb: 0.0, pseudo=(0.0, 0.0),
                templates=((S,), (T,), (S, T)), bias=bias)
    q = LinearQ(task, RADICES)
    rng = np.random.default_rng(3)
    q.weights[:] = rng.normal(size=q.size).tolist()
    theta = list(q.weights)
    for kb, action, target in (([1, 2, 0], 2, 3.5), ([0, 3, 0], 0, -1.25), ([1, 2, 0], 1, 0.0)):
        offsets = q.offsets(kb)
        old = sum(theta[i] for i in q.active(offsets, action))
        assert q.value(offsets, action) == pytest.approx(old, abs=1e-12)
        q.update(offsets, action, 0.3, target)
        linear_td_update(theta, q.active(offsets, action), 0.3, td_error(target, old))
        assert q.weights == pytest.approx(theta, abs=1e-12)
    # best and greedy agree with value
    offsets = q.offsets([1, 1, 0])
    values = {a: q.value(offsets, a) for a in (0, 2)}
    assert q.best(offsets, (0, 2)) == pytest.approx(max(values.values()), abs=1e-12)
    assert q.greedy(offsets, (0, 2)) == max(values, key=values.get)
