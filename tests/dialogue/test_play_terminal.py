"""Issue 21: at a terminal, Ctrl-C or Ctrl-D at the prompt ends the line, so the robot's closing
words do not run on after "you> ^C" ("you> ^CTAXI: Alright, I'll stop here.")."""

from __future__ import annotations

import builtins

import pytest

from flexhrl_cli.cli import play as cli_play


class _Tty:
    closed = False

    def isatty(self) -> bool:
        return True

    def reconfigure(self, **kw) -> None:
        pass


@pytest.mark.parametrize("stop", [KeyboardInterrupt, EOFError])
def test_ctrl_c_or_ctrl_d_at_the_prompt_ends_the_line(monkeypatch, capsys, stop):
    def typed(prompt: str = "") -> str:
        print(prompt, end="")
        raise stop

    monkeypatch.setattr(cli_play.sys, "stdin", _Tty())
    monkeypatch.setattr(builtins, "input", typed)
    read, write = cli_play._terminal("TAXI")
    if stop is KeyboardInterrupt:
        with pytest.raises(KeyboardInterrupt):
            read()
    else:
        assert read() is None
    write("robot", "Alright, I'll stop here. Goodbye!")
    printed = capsys.readouterr().out
    assert "you> \nTAXI: Alright" in printed, repr(printed)
