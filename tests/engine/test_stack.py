"""SubtaskStack: the stack of SMDPs of Algorithm 1 with interruption (focus)."""

from __future__ import annotations

from flexhrl_cli.engine.stack import SubtaskStack


def test_empty_stack():
    s = SubtaskStack()
    assert len(s) == 0
    assert s.items == []
    assert s.focus == -1
    assert s.depth_of(0) == -1
    assert 0 not in s
    assert not s.is_active(0)


def test_push_returns_depth_and_takes_focus():
    s = SubtaskStack()
    assert s.push(0) == 0
    assert s.focus == 0
    assert s.push(3) == 1
    assert s.focus == 1
    assert s.push(5) == 2
    assert s.focus == 2
    assert s.items == [0, 3, 5]
    assert len(s) == 3
    assert 3 in s and 5 in s and 4 not in s


def test_pop_returns_top_and_keeps_focus_in_range():
    s = SubtaskStack()
    for t in (0, 3, 5):
        s.push(t)
    assert s.pop() == 5
    assert s.items == [0, 3]
    assert s.focus == 1
    assert s.pop() == 3
    assert s.focus == 0
    assert s.pop() == 0
    assert s.focus == -1
    assert len(s) == 0


def test_depth_of():
    s = SubtaskStack()
    for t in (0, 3, 5):
        s.push(t)
    assert [s.depth_of(t) for t in (0, 3, 5)] == [0, 1, 2]
    assert s.depth_of(7) == -1


def test_depth_of_returns_first_occurrence():
    s = SubtaskStack()
    for t in (0, 2, 0):
        s.push(t)
    assert s.depth_of(0) == 0


def test_interrupt_to_returns_interrupted_top_first():
    s = SubtaskStack()
    for t in (0, 1, 2, 3):
        s.push(t)
    assert s.interrupt_to(1) == [3, 2]
    assert s.focus == 1
    # interrupting does not remove anything: each interrupted subtask pops itself
    assert s.items == [0, 1, 2, 3]
    assert s.is_active(0) and s.is_active(1)
    assert not s.is_active(2) and not s.is_active(3)


def test_interrupt_to_top_interrupts_nothing():
    s = SubtaskStack()
    for t in (0, 1):
        s.push(t)
    assert s.interrupt_to(1) == []
    assert s.focus == 1
    assert s.is_active(1)


def test_interrupt_to_root():
    s = SubtaskStack()
    for t in (0, 1, 2):
        s.push(t)
    assert s.interrupt_to(0) == [2, 1]
    assert s.focus == 0
    assert [s.is_active(d) for d in range(3)] == [True, False, False]


def test_interrupted_subtasks_pop_themselves_and_focus_stays():
    s = SubtaskStack()
    for t in (0, 1, 2, 3):
        s.push(t)
    s.interrupt_to(1)
    assert s.pop() == 3
    assert s.focus == 1
    assert s.pop() == 2
    assert s.focus == 1  # the target is now on top and in focus
    assert s.items == [0, 1]
    assert s.is_active(1)


def test_push_after_interrupt_takes_focus():
    # case 2 of Algorithm 1: push the new subtask on top of the current one
    s = SubtaskStack()
    for t in (0, 1, 2):
        s.push(t)
    s.interrupt_to(0)
    assert s.push(4) == 3
    assert s.focus == 3
    assert all(s.is_active(d) for d in range(4))


def test_is_active():
    s = SubtaskStack()
    for t in (0, 1, 2):
        s.push(t)
    assert all(s.is_active(d) for d in range(3))
    s.interrupt_to(1)
    assert s.is_active(1) and not s.is_active(2)
