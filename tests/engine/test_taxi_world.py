"""The compiled taxi world, exhaustively (in the spirit of Gymnasium's test_taxi.py).

Grid cells are the values "x,y" of taxiLoc on the 10x5 grid; north is y+1, east is x+1, and a
move off the grid stays in place.  Each move goes where intended with p = 0.8, otherwise to a
uniformly drawn other in-grid neighbour.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from flexhrl_cli.engine import RandomStream
from flexhrl_cli.domain.loader import load_domain
from flexhrl_cli.world.compile import Compiler, run_effects
from flexhrl_cli.world.world import build

TAXI = Path(__file__).resolve().parents[2] / "domains" / "taxi.yaml"
WIDTH, HEIGHT = 10, 5
DELTAS = {"north": (0, 1), "south": (0, -1), "east": (1, 0), "west": (-1, 0)}
LANDMARKS = {"R": (0, 4), "B": (3, 0), "G": (4, 4), "Y": (8, 0)}
CELLS = [(x, y) for x in range(WIDTH) for y in range(HEIGHT)]


@pytest.fixture(scope="module")
def domain():
    return load_domain(TAXI)


@pytest.fixture(scope="module")
def compiler(domain):
    return Compiler(domain)


class Scripted:
    """A fake uniform stream returning the given values in order."""

    def __init__(self, *values: float) -> None:
        self.values = list(values)

    def __call__(self) -> float:
        return self.values.pop(0)


def cell_index(domain, x, y):
    return domain.variable("taxiLoc").values.index(f"{x},{y}")


def cell_of(domain, i):
    x, y = domain.variable("taxiLoc").values[i].split(",")
    return int(x), int(y)


def in_grid(x, y):
    return 0 <= x < WIDTH and 0 <= y < HEIGHT


def fresh_kb(domain, **values):
    kb = [0] * len(domain.variables)
    for name, value in values.items():
        i = [v.name for v in domain.variables].index(name)
        kb[i] = domain.variables[i].values.index(value)
    return kb


def test_grid_values(domain):
    var = domain.variable("taxiLoc")
    assert var.grid == (WIDTH, HEIGHT)
    assert len(var.values) == 50
    assert sorted(cell_of(domain, i) for i in range(50)) == sorted(CELLS)


def _move(domain, compiler, effects, cell, *draws):
    kb = fresh_kb(domain)
    t = compiler.index["taxiLoc"]
    kb[t] = cell_index(domain, *cell)
    u = Scripted(*draws)
    run_effects(effects, kb, u)
    assert u.values == []  # every scripted draw was used, no more
    return cell_of(domain, kb[t])


@pytest.mark.parametrize("direction", list(DELTAS))
def test_intended_move_every_cell(domain, compiler, direction):
    dx, dy = DELTAS[direction]
    effects = compiler.effects(domain.action(direction).effects)
    for x, y in CELLS:
        aim = (x + dx, y + dy) if in_grid(x + dx, y + dy) else (x, y)
        assert _move(domain, compiler, effects, (x, y), 0.0) == aim, (direction, x, y)
        assert _move(domain, compiler, effects, (x, y), 0.7999) == aim, (direction, x, y)


@pytest.mark.parametrize("direction", list(DELTAS))
def test_noisy_move_every_cell(domain, compiler, direction):
    dx, dy = DELTAS[direction]
    effects = compiler.effects(domain.action(direction).effects)
    n_draws = 120  # a multiple of 1, 2, 3 and 4: equal counts for uniform choices
    for x, y in CELLS:
        aim = (x + dx, y + dy) if in_grid(x + dx, y + dy) else (x, y)
        expected = {(x + a, y + b) for a, b in DELTAS.values() if in_grid(x + a, y + b)} - {aim}
        counts = Counter(_move(domain, compiler, effects, (x, y), 0.8, (k + 0.5) / n_draws)
                         for k in range(n_draws))
        assert set(counts) == expected, (direction, x, y)
        assert len(set(counts.values())) == 1, (direction, x, y, counts)  # uniform


def test_move_probability_with_seeded_stream(domain, compiler):
    effects = compiler.effects(domain.action("east").effects)
    t = compiler.index["taxiLoc"]
    u = RandomStream(np.random.default_rng(3))
    start = cell_index(domain, 4, 2)
    hits, n = 0, 20_000
    for _ in range(n):
        kb = fresh_kb(domain)
        kb[t] = start
        run_effects(effects, kb, u)
        hits += cell_of(domain, kb[t]) == (5, 2)
    assert abs(hits / n - 0.8) < 0.01


def test_pickup_available_exactly_at_passenger_landmark(domain, compiler):
    pre = compiler.predicate(domain.action("pickup").precondition)
    for passenger in ("R", "G", "B", "Y", "Taxi"):
        for x, y in CELLS:
            kb = fresh_kb(domain, passengerLoc=passenger, taxiLoc=f"{x},{y}")
            expected = passenger != "Taxi" and LANDMARKS[passenger] == (x, y)
            assert pre(kb) is expected, (passenger, x, y)


def test_get_offers_pickup_exactly_at_passenger_landmark(domain):
    hierarchy, _, compiler = build(domain)
    get = next(t for t in hierarchy.tasks if t.name == "get")
    pickup = get.actions.index("pickup")
    for passenger in ("R", "G", "B", "Y"):
        for x, y in CELLS:
            kb = fresh_kb(domain, passengerLoc=passenger, taxiLoc=f"{x},{y}",
                          passengerDest="unknown")
            available = get.available(kb)
            assert (pickup in available) is (LANDMARKS[passenger] == (x, y)), (passenger, x, y)
            # nav(L) is never invoked in its own goal state
            for name, (lx, ly) in LANDMARKS.items():
                nav = get.actions.index(f"nav({name})")
                assert (nav in available) is ((lx, ly) != (x, y)), (passenger, name, x, y)


def test_putdown_sets_passenger_at_landmark(domain, compiler):
    effects = compiler.effects(domain.action("putdown").effects)
    pre = compiler.predicate(domain.action("putdown").precondition)
    for x, y in CELLS:
        kb = fresh_kb(domain, passengerLoc="Taxi", taxiLoc=f"{x},{y}")
        at = [name for name, cell in LANDMARKS.items() if cell == (x, y)]
        assert pre(kb) is bool(at)
        if at:
            run_effects(effects, kb, Scripted())
            assert domain.variable("passengerLoc").values[kb[compiler.index["passengerLoc"]]] \
                == at[0]


def test_nav_goals_are_the_landmarks(domain):
    hierarchy, _, _ = build(domain)
    for name, cell in LANDMARKS.items():
        nav = next(t for t in hierarchy.tasks if t.name == f"nav({name})")
        for x, y in CELLS:
            outcome = nav.outcome(fresh_kb(domain, taxiLoc=f"{x},{y}"))
            assert outcome == (2 if (x, y) == cell else 0), (name, x, y)


def test_ask_destination_recognition(domain, compiler):
    effects = compiler.effects(domain.action("askDestination").effects)
    heard_i, wanted_i = compiler.index["heardDest"], compiler.index["wantedDest"]
    dest_i = compiler.index["destination"]
    values = domain.variable("wantedDest").values
    n = 20_000
    for w, wanted in enumerate(values):
        u = RandomStream(np.random.default_rng(100 + w))
        counts = Counter()
        for _ in range(n):
            kb = fresh_kb(domain, wantedDest=wanted)
            run_effects(effects, kb, u)
            assert kb[wanted_i] == w
            assert domain.variable("destination").values[kb[dest_i]] == "requested"
            counts[values[kb[heard_i]]] += 1
        assert abs(counts[wanted] / n - 0.8) < 0.01, (wanted, counts)
        wrong = [v for v in values if v != wanted]
        assert set(counts) <= set(values)
        for v in wrong:  # uniform over the other three landmarks
            assert abs(counts[v] / n - 0.2 / 3) < 0.01, (wanted, v, counts)
        wrong_total = sum(counts[v] for v in wrong)
        for v in wrong:
            assert abs(counts[v] / wrong_total - 1 / 3) < 0.05, (wanted, v, counts)


def test_ask_destination_wrong_values_exactly(domain, compiler):
    # draw 1 >= 0.8: wrong; draw 2 picks among the other three in order
    effects = compiler.effects(domain.action("askDestination").effects)
    heard_i = compiler.index["heardDest"]
    values = domain.variable("wantedDest").values
    for wanted in values:
        seen = []
        for k in range(3):
            kb = fresh_kb(domain, wantedDest=wanted)
            run_effects(effects, kb, Scripted(0.9, (k + 0.5) / 3, 0.5))  # 3rd: confScore
            seen.append(values[kb[heard_i]])
        assert sorted(seen) == sorted(v for v in values if v != wanted)
        kb = fresh_kb(domain, wantedDest=wanted)
        run_effects(effects, kb, Scripted(0.79, 0.5))
        assert values[kb[heard_i]] == wanted


def test_start_state(domain):
    _, world, compiler = build(domain)
    u = RandomStream(np.random.default_rng(11))
    p_i, w_i, t_i = (compiler.index[v] for v in ("passengerLoc", "wantedDest", "taxiLoc"))
    seen_cells, seen_p = set(), Counter()
    for _ in range(3000):
        kb = [0] * world.n_vars
        world.reset(kb, u)
        p = domain.variable("passengerLoc").values[kb[p_i]]
        w = domain.variable("wantedDest").values[kb[w_i]]
        assert p in LANDMARKS and w in LANDMARKS and p != w
        seen_cells.add(kb[t_i])
        seen_p[p] += 1
    assert len(seen_cells) == 50
    assert set(seen_p) == set(LANDMARKS)
