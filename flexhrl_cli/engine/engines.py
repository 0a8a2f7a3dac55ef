"""Which engine trains: the compiled loop or the pure-Python reference, ``FlexHSMQ``.

``FLEXHRL_ENGINE`` chooses: ``auto`` (the default) runs the compiled loop where it is built and
runs the case exactly like ``FlexHSMQ`` (``compiled.unsupported`` says where it does not), else
the reference; ``python`` always runs the reference; ``compiled`` insists, and where it cannot
run that is a usage error (one line, exit status 2), never a silent fallback.  Both give the same
curves and policies for the same seed; the reference stays the readable form of Algorithm 1.

Traces (``simulate``'s Table III rows), play and the Gymnasium view, which drive the learner a
step at a time, always take the reference (``reference=True``).  The extension and its adaptor
(``engine/compiled.py``) are imported here, on first use, and never by ``flexhrl --help``.
"""

from __future__ import annotations

import os
from importlib.util import find_spec
from typing import Any

from ..errors import UsageError

VARIABLE = "FLEXHRL_ENGINE"
CHOICES = ("auto", "python", "compiled")
PYTHON = "pure Python"


def requested() -> str:
    """``FLEXHRL_ENGINE``'s value: auto (unset or empty), python or compiled."""
    raw = os.environ.get(VARIABLE, "")
    value = raw.strip().lower() or "auto"
    if value not in CHOICES:
        raise UsageError("unknown engine", where=VARIABLE, found=raw,
                         expected="auto, python or compiled")
    return value


def _adaptor() -> tuple[Any, str]:
    """The adaptor module when the extension loads, else ``(None, why not)``."""
    from . import compiled  # pure Python: it imports the extension only when asked

    if compiled.available():
        return compiled, ""
    return None, _why_not_built()


def unavailable() -> str | None:
    """None when the compiled loop is built and loads here, else why not (whatever is asked)."""
    compiled, why = _adaptor()
    return None if compiled is not None else why


def _why_not_built() -> str:
    """Why ``_cloop`` does not import: never built (no compiler?), or built and not loading."""
    if find_spec(f"{__package__}._cloop") is not None:
        try:
            from . import _cloop  # noqa: F401
        except ImportError as exc:  # built, but it does not load (another Python, a symbol)
            return f"the extension does not load: {' '.join(str(exc).split())[:120]}"
        return "the extension loads but the adaptor refused it"
    if find_spec(f"{__package__}._cloop_probe") is None:
        return ("the extension is not built: no working C compiler when the package was "
                "installed (install again with one: pip install .)")
    return "the extension is not built: its compilation failed when the package was installed"


def build_info() -> str:
    """What the extension was built with, e.g. ``C, gcc 12.2.0`` (the build probe's record)."""
    try:
        from . import _cloop_probe
    except ImportError:
        return "C"
    cc = _cloop_probe.compiler()
    return f"C, gcc {cc}" if cc[:1].isdigit() else f"C, {cc}"  # gcc's __VERSION__: digits


def choose(hierarchy=None, env=None, *, reference: bool = False) -> tuple[str, str]:
    """``("compiled" | "python", why)`` for this hierarchy and world (None: in general).

    Raises ``UsageError`` when ``FLEXHRL_ENGINE=compiled`` and the compiled loop cannot run it.
    """
    wanted = requested()
    if reference:
        return "python", "the reference engine records traces and runs step by step"
    if wanted == "python":
        return "python", f"{VARIABLE}=python"
    compiled, why = _adaptor()
    if compiled is not None and hierarchy is not None:
        reason = compiled.unsupported(hierarchy, env)
        why = reason or ""
        compiled = None if reason else compiled
    if compiled is not None:
        return "compiled", build_info()
    if wanted == "compiled":
        raise UsageError(f"the compiled engine cannot run here: {why}", where=VARIABLE,
                         found="compiled", expected="auto or python")
    return "python", why


def engine_name(hierarchy=None, env=None) -> str:
    """One phrase for the engine training would use: ``compiled (C, gcc 12.2.0)`` (the C
    extension ``_cloop``, hand-written, and the compiler that built it) or ``pure Python (why)``."""
    kind, why = choose(hierarchy, env)
    return f"compiled ({why})" if kind == "compiled" else f"{PYTHON} ({why})"


def make_learner(hierarchy, env, *, reference: bool = False, **kw):
    """``CompiledLearner`` or ``FlexHSMQ`` over ``hierarchy`` and ``env``; ``kw`` as FlexHSMQ's."""
    kind, _ = choose(hierarchy, env, reference=reference)
    if kind == "compiled":
        from .compiled import CompiledLearner

        return CompiledLearner(hierarchy, env, **kw)
    from .learner import FlexHSMQ

    return FlexHSMQ(hierarchy, env, **kw)
