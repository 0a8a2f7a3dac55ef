"""Every file the tool writes goes through here (the counterpart of ``readers/``).

``files.py``: one file written to a temporary and renamed, a set of files swapped in whole, and
what this process put in place (for an honest Ctrl-C message). It imports nothing of the
package but ``errors``, so every room may use it.
"""
