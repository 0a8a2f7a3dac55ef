"""Hostile files, generated: each function writes one into a folder and says where it is."""

from __future__ import annotations

import io
import json
import struct
import zipfile
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[2]
TAXI = ROOT / "domains" / "taxi.yaml"


def taxi_text(**top: object) -> str:
    """The taxi domain's YAML with top-level keys replaced, its grammar path made absolute."""
    data = yaml.safe_load(TAXI.read_text(encoding="utf-8"))
    data["grammar"] = str((TAXI.parent / data["grammar"]).resolve())
    data["learning"]["episodes"] = 20
    data.pop("models", None)  # a copy elsewhere has no corpus: the taxi of the declared world
    data.update(top)
    return yaml.safe_dump(data, sort_keys=False)


def small_taxi(folder: Path) -> Path:
    path = folder / "taxi.yaml"
    path.write_text(taxi_text(), encoding="utf-8")
    return path


def taxi_with(folder: Path, extra: str, **top: object) -> Path:
    """The small taxi with raw YAML text appended (anchors, bombs, odd numbers)."""
    path = folder / "taxi.yaml"
    path.write_text(taxi_text(**top) + extra, encoding="utf-8")
    return path


def taxi_replacing(folder: Path, old: str, new: str) -> Path:
    """The small taxi with one line of its text replaced (the line is kept, for the message)."""
    text = taxi_text()
    assert old in text, old
    path = folder / "taxi.yaml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def list_bomb(levels: int = 9, width: int = 9) -> str:
    """A "billion laughs": each level a list of ``width`` aliases to the level below."""
    lines = ["x-bomb:", "  l0: &l0 [lol]"]
    for level in range(1, levels + 1):
        refs = ", ".join([f"*l{level - 1}"] * width)
        lines.append(f"  l{level}: &l{level} [{refs}]")
    return "\n".join(lines) + "\n"


def map_bomb(levels: int = 9, width: int = 9) -> str:
    lines = ["x-bomb:", "  m0: &m0 {a: lol}"]
    for level in range(1, levels + 1):
        refs = ", ".join(f"k{i}: *m{level - 1}" for i in range(width))
        lines.append(f"  m{level}: &m{level} {{{refs}}}")
    return "\n".join(lines) + "\n"


def deep_json(depth: int) -> str:
    return "[" * depth + "]" * depth


def npy_header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    """A .npy version 1.0 header declaring ``shape`` (the data after it may be missing)."""
    header = repr({"descr": descr, "fortran_order": False, "shape": shape}).encode("latin1")
    pad = 64 - (10 + len(header) + 1) % 64
    header += b" " * pad + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header


def npz(path: Path, members: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name + ".npy", data)
    return path


def npy(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, array, allow_pickle=True)
    return buffer.getvalue()


def meta_bytes(meta: dict | str) -> bytes:
    text = meta if isinstance(meta, str) else json.dumps(meta)
    return npy(np.frombuffer(text.encode("utf-8"), dtype=np.uint8))


def policy_meta(**changes: object) -> dict:
    meta = {"format": "flexhrl-policy", "version": 1, "flexhrl": "0", "domain": "taxi",
            "spec_hash": "x", "control": "flexible", "world": "declared", "seed": 0,
            "episodes": 1, "subtasks": [{"name": "root", "actions": [], "templates": [],
                                         "bias": True, "size": 1, "dense": True,
                                         "states_unseen": []}]}
    meta.update(changes)
    return meta
