"""The bounds every file the tool reads is held to (documented in docs/input-limits.md).

They are generous for hand-written and generated files alike: the bundled quiz, the largest
domain, uses a few per cent of each. A file beyond a bound is refused in one line before the
work (or the memory) it would take is spent.
"""

from __future__ import annotations

MAX_DEPTH = 64                  # nested mappings/lists in one YAML or JSON document
MAX_NODES = 500_000             # values in one YAML document, counted after aliases expand
MAX_NUMBER_CHARS = 40           # characters of one number (digits, sign, point, exponent)
MAX_TEXT_BYTES = 16 * 2**20     # one YAML, JSON or grammar file
MAX_BIF_BYTES = 64 * 2**20      # one BIF file (the quiz's fitted T is about 18 MB)
MAX_CORPUS_BYTES = 512 * 2**20  # one corpus (JSON lines)
MAX_LINE_BYTES = 16 * 2**20     # one line of a file read line by line (a corpus turn)
MAX_NPZ_ENTRIES = 10_000        # arrays in one .npz
MAX_NPZ_BYTES = 256 * 2**20    # all arrays of one .npz, as declared by their headers
MAX_GRID_CELLS = 10_000         # cells of one grid variable
MAX_GRAMMAR_RULES = 5_000       # rules ("::=") in one initial-state grammar
MAX_GRAMMAR_CHARS = 2_000_000   # characters of one grammar
MAX_NAME_CHARS = 100            # a name that becomes part of a file or folder name
MAX_CURVE_BYTES = 128 * 2**20   # one learning curve (a million-dialogue curve is about 60 MB)
MAX_CURVE_ROWS = 1_000_000      # rows of one learning curve: the most dialogues a run trains
MAX_CURVE_LINE = 4096           # bytes of one row of a learning curve
MAX_POLICY_META_BYTES = 16 * 2**20  # the JSON metadata of one policy (its unseen states)
