"""The optional compiled engine (flexhrl_cli.engine._cloop) and its build probe.

Everything else about the package is in pyproject.toml.  Where no C compiler works, or the
build fails for any other reason, the package still installs and runs on the pure-Python
engine, and the build prints one warning line saying so (pip shows it with ``-v``; `flexhrl
info` says which engine runs).  ``FLEXHRL_REQUIRE_COMPILED=1`` makes such a failure an error.
"""

from __future__ import annotations

import glob
import os
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.errors import BaseError, CCompilerError

ENGINE = "flexhrl_cli/engine"
# Floating point exactly as Python does it: no fused multiply-add, no fast-math reordering,
# so that the compiled loop's sums and products are bit for bit the reference's.
UNIX_FLAGS = ["-O2", "-ffp-contract=off", "-fno-fast-math"]


def extensions() -> list[Extension]:
    """The probe (was any C build possible?) and the compiled loop, a C API extension."""
    found = [Extension("flexhrl_cli.engine._cloop_probe", [f"{ENGINE}/_cloop_probe.c"],
                       optional=True)]
    if os.path.exists(f"{ENGINE}/_cloop.c"):  # one translation unit and the headers it includes
        found.append(Extension("flexhrl_cli.engine._cloop", [f"{ENGINE}/_cloop.c"],
                               depends=sorted(glob.glob(f"{ENGINE}/_cloop_*.h")),
                               libraries=["m"] if os.name == "posix" else [], optional=True))
    return found


def _reason(exc: BaseException) -> str:
    """A short why: the command that failed and its status, not its whole command line."""
    for cause in (exc, exc.__cause__, exc.__context__):
        if isinstance(cause, subprocess.CalledProcessError):
            command = cause.cmd[0] if isinstance(cause.cmd, (list, tuple)) else cause.cmd
            return f"'{command}' exited with status {cause.returncode}"
        if isinstance(cause, FileNotFoundError) and cause.filename:
            return f"no '{cause.filename}' to run"
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 120 else text[:100] + " ..."


class OptionalBuildExt(build_ext):
    """build_ext that turns any failure into one warning line and a pure-Python install."""

    failed = False

    def run(self) -> None:
        try:
            super().run()
        except (BaseError, CCompilerError, OSError) as exc:  # e.g. no compiler configured
            self._skip("the extensions", exc)

    def build_extension(self, ext: Extension) -> None:
        if self.compiler.compiler_type == "unix":
            ext.extra_compile_args = [*ext.extra_compile_args, *UNIX_FLAGS]
        try:
            super().build_extension(ext)
        except (BaseError, CCompilerError, OSError) as exc:
            self._skip(ext.name, exc)

    def _skip(self, what: str, exc: Exception) -> None:
        if os.environ.get("FLEXHRL_REQUIRE_COMPILED") == "1":
            raise exc
        if OptionalBuildExt.failed:  # one line, however many extensions failed
            return
        OptionalBuildExt.failed = True
        reason = _reason(exc)
        print(f"WARNING: flexhrl: {what} could not be built ({reason}); flexhrl installs "
              "and runs on the pure-Python engine", file=sys.stderr, flush=True)


setup(ext_modules=extensions(), cmdclass={"build_ext": OptionalBuildExt})
