"""The bundled domains' corpus generators (``domains/NAME/make_corpus.py``), each loaded once
for the engine tests that fit small corpora."""

from __future__ import annotations

import functools
import importlib.util
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[2]


@functools.cache
def make_corpus(name: str) -> ModuleType:
    """``domains/NAME/make_corpus.py`` as a module (its ``generate`` makes the dialogues)."""
    spec = importlib.util.spec_from_file_location(f"make_corpus_{name}",
                                                  ROOT / "domains" / name / "make_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
