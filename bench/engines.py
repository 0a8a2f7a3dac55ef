"""The two engines for the bench scripts: which can run here, and training under either.

``FLEXHRL_ENGINE`` chooses the engine inside flexhrl (flexhrl_cli/engine/engines.py); these
helpers set it around one run and check that the engine asked for is the one that ran.
"""

from __future__ import annotations

import contextlib
import os

ENGINES = ("python", "compiled")


def parse(text: str) -> list[str]:
    """``--engines``' value: a comma-separated subset of python,compiled, in that order."""
    wanted = [e.strip() for e in text.split(",") if e.strip()]
    unknown = sorted(set(wanted) - set(ENGINES))
    if unknown or not wanted:
        raise SystemExit(f"--engines: expected python, compiled or both, found {text!r}")
    return [e for e in ENGINES if e in wanted]


def runnable(wanted: list[str]) -> tuple[list[str], dict[str, str]]:
    """The engines of ``wanted`` that run here, and a 'not built: why' for each that does not."""
    from flexhrl_cli.engine import engines

    why = engines.unavailable()
    skipped = {"compiled": f"not built ({why})"} if why and "compiled" in wanted else {}
    return [e for e in wanted if e not in skipped], skipped


@contextlib.contextmanager
def engine(name: str):
    """FLEXHRL_ENGINE=name for the runs inside (and the processes they start)."""
    before = os.environ.get("FLEXHRL_ENGINE")
    os.environ["FLEXHRL_ENGINE"] = name
    try:
        yield
    finally:
        if before is None:
            os.environ.pop("FLEXHRL_ENGINE", None)
        else:
            os.environ["FLEXHRL_ENGINE"] = before


def check_ran(name: str, learner) -> None:
    """Fail loudly when the learner that trained is not the engine the figures are labelled with."""
    from flexhrl_cli.engine import FlexHSMQ

    reference = type(learner) is FlexHSMQ
    if reference != (name == "python"):
        raise SystemExit(f"asked for the {name} engine, but {type(learner).__name__} trained")
