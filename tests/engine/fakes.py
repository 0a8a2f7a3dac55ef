"""A stand-in for ``engine/compiled.py``, for the tests of the engine's choice alone."""

from __future__ import annotations

import sys
import types

import flexhrl_cli.engine as engine_pkg
from flexhrl_cli.engine import FlexHSMQ, engines


class FakeCompiled(FlexHSMQ):
    """Runs as the reference; only its type says it came from the (fake) compiled engine."""


def fake_adaptor(monkeypatch, *, available=True, unsupported=None):
    """A stand-in ``engine.compiled`` module, found and imported as the real one would be;
    ``unsupported``: its answer, or a function of (hierarchy, env) giving it."""
    mod = types.ModuleType(f"{engine_pkg.__name__}.compiled")
    mod.available = lambda: available
    mod.unsupported = lambda hierarchy, env, *, trace=False: (
        unsupported(hierarchy, env) if callable(unsupported) else unsupported)
    mod.CompiledLearner = FakeCompiled
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    monkeypatch.setattr(engine_pkg, "compiled", mod, raising=False)
    real = engines.find_spec
    monkeypatch.setattr(engines, "find_spec", lambda name: (
        object() if name == mod.__name__ else None if name.endswith("._cloop") else real(name)))
    return mod
