"""Key paths and the lines they came from: how every reader says where a problem is."""

from __future__ import annotations

from dataclasses import dataclass, field

KeyPath = tuple[str | int, ...]


def format_path(path: KeyPath) -> str:
    """``('subtasks', 'root', 'actions', 2)`` → ``subtasks.root.actions[2]``."""
    text = ""
    for part in path:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += ("." if text else "") + str(part)
    return text or "<top>"


@dataclass(frozen=True)
class SourceMap:
    """Lines of key paths in one file."""

    file: str
    lines: dict[KeyPath, int] = field(default_factory=dict)

    def where(self, path: KeyPath) -> str:
        """``file:line key.path`` for the deepest known prefix of ``path``."""
        probe = tuple(path)
        while probe and probe not in self.lines:
            probe = probe[:-1]
        line = self.lines.get(probe)
        location = f"{self.file}:{line}" if line else self.file
        return f"{location} {format_path(path)}" if path else location
