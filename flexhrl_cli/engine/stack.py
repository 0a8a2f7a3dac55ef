"""The stack of subtasks of Algorithm 1, with interruption.

The subtask in focus is the one at depth ``focus``; every subtask deeper than it is interrupted
and ends its loop at its next check (``is_active``).  Pushing puts the new subtask in focus.
"""

from __future__ import annotations


class SubtaskStack:
    """Subtask indices from the root (depth 0) to the top, and the depth in focus."""

    __slots__ = ("items", "focus")

    def __init__(self) -> None:
        self.items: list[int] = []
        self.focus = -1

    def push(self, task: int) -> int:
        """Push ``task``, put it in focus and return its depth."""
        self.items.append(task)
        self.focus = len(self.items) - 1
        return self.focus

    def pop(self) -> int:
        task = self.items.pop()
        if self.focus >= len(self.items):
            self.focus = len(self.items) - 1
        return task

    def depth_of(self, task: int) -> int:
        """Depth of ``task`` on the stack, or -1 if it is not on it."""
        for depth, item in enumerate(self.items):
            if item == task:
                return depth
        return -1

    def interrupt_to(self, depth: int) -> list[int]:
        """Put the subtask at ``depth`` in focus; return the subtasks it interrupts (top
        first)."""
        interrupted = self.items[depth + 1:][::-1]
        self.focus = depth
        return interrupted

    def is_active(self, depth: int) -> bool:
        return self.focus >= depth

    def __contains__(self, task: int) -> bool:
        return task in self.items

    def __len__(self) -> int:
        return len(self.items)
