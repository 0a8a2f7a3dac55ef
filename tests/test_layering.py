"""The package's rooms form layers without circles (docs/architecture.md, "Layers").

Every import of every module of ``flexhrl_cli/`` is read with ``ast``, those inside functions
and ``if TYPE_CHECKING:`` blocks included (a lazy import hides a circle from Python, not from
this test). A room may import only rooms below it in the order that docs/architecture.md
lists, and no module may reach itself through imports, within a room or across rooms.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "flexhrl_cli"
DOC = ROOT / "docs" / "architecture.md"


def documented_layers(doc: Path = DOC) -> list[str]:
    """The rooms of the "## Layers" section of the architecture page, lowest first."""
    text = doc.read_text(encoding="utf-8")
    section = text.split("\n## Layers\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^\d+\. `([a-z_]+)(?:/|\.py)?`", section, flags=re.M)


def module_name(path: Path, package: Path) -> str:
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(package: Path) -> list[tuple[str, str, int]]:
    """(importing module, imported module, line) for every import of the package's own code.

    ``from X import name`` names the submodule ``X.name`` when there is one, else ``X``.
    """
    modules = {module_name(p, package) for p in package.rglob("*.py")}
    top = package.name
    out = []
    for path in sorted(package.rglob("*.py")):
        source = module_name(path, package)
        here = source.split(".") if path.name == "__init__.py" else source.split(".")[:-1]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = here[:len(here) - node.level + 1] if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                targets = [f"{target}.{a.name}" if f"{target}.{a.name}" in modules else target
                           for a in node.names]
            else:
                continue
            for target in targets:
                if target == top or target.startswith(top + "."):
                    out.append((source, target, node.lineno))
    return out


def room(module: str) -> str:
    """The room of a module: ``flexhrl_cli.world.learnt`` -> ``world``; the package itself is
    ``""`` (its ``__init__`` holds only the version, which every room may read)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def layering_errors(package: Path, layers: list[str]) -> list[str]:
    """Every import that goes up or sideways between rooms, and every room not in ``layers``."""
    rank = {name: i for i, name in enumerate(layers)}
    errors = []
    rooms = {p.stem if p.suffix == ".py" else p.name for p in package.iterdir()
             if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").exists()}
    errors += [f"room {r!r} is not in the layers of docs/architecture.md" for r in sorted(rooms)
               if r not in rank]
    for source, target, line in imports(package):
        a, b = room(source), room(target)
        if a == b or b == "" or a not in rank or b not in rank:
            if a == "" and b != "":
                errors.append(f"{source}:{line}: the package's __init__ imports {target}")
            continue
        if rank[b] > rank[a]:
            errors.append(f"{source}:{line}: {a} imports {target}, a room above it "
                          f"({' < '.join(layers)})")
    return list(dict.fromkeys(errors))


def circles(package: Path) -> list[list[str]]:
    """Every module that reaches itself through imports, as one cycle each (depth-first)."""
    graph: dict[str, set[str]] = {}
    for source, target, _ in imports(package):
        if source != target:
            graph.setdefault(source, set()).add(target)
    found, state, path = [], {}, []

    def visit(node: str) -> None:
        state[node] = "open"
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                found.append(path[path.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt)
        path.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node)
    return found


#: third-party libraries kept in one room (or two): docs/architecture.md, "Rooms" and "Contracts"
CONFINED = {"pgmpy": {"models"}, "matplotlib": {"render"}, "gymnasium": {"gym"},
            "rich": {"render", "cli"}}


def confinement_errors(package: Path, confined: dict[str, set[str]] = CONFINED) -> list[str]:
    """Every import of a confined library outside its rooms, lazy ones included."""
    errors = []
    for path in sorted(package.rglob("*.py")):
        where = room(module_name(path, package))
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                library = name.split(".")[0]
                if library in confined and where not in confined[library]:
                    errors.append(f"{path.relative_to(package.parent)}:{node.lineno}: "
                                  f"{library} outside {sorted(confined[library])}")
    return errors


def test_the_documented_layers_name_every_room_once():
    layers = documented_layers()
    assert len(layers) == len(set(layers)) and len(layers) >= 10, layers
    assert layers[0] == "errors" and layers[-1] == "cli"


def test_every_import_goes_down_the_documented_layers():
    assert layering_errors(PACKAGE, documented_layers()) == []


def test_no_module_imports_itself_through_others():
    assert circles(PACKAGE) == []


def test_pgmpy_matplotlib_gymnasium_and_rich_stay_in_their_rooms():
    assert confinement_errors(PACKAGE) == []


def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    package = tmp_path / "flexhrl_cli"
    for name, text in files.items():
        path = package / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return package


def test_the_checks_catch_an_upward_import_a_lazy_circle_and_an_unplaced_room(tmp_path):
    """Negative controls: the same functions on a small package that breaks each rule."""
    package = _package(tmp_path, {
        "__init__.py": "",
        "low/__init__.py": "",
        "low/a.py": "def f():\n    from ..high.b import g\n",  # lazy, upward, and a circle
        "high/__init__.py": "",
        "high/b.py": "from ..low import a\nfrom .. import __version__\n",
        "stray/__init__.py": "from ..low.a import f\n",
        "high/c.py": "def draw():\n    import pgmpy.models\n",
    })
    assert confinement_errors(package) == ["flexhrl_cli/high/c.py:2: pgmpy outside ['models']"]
    errors = layering_errors(package, ["low", "high"])
    assert any("low imports flexhrl_cli.high.b" in e and "low/a" not in e for e in errors)
    assert any("'stray' is not in the layers" in e for e in errors)
    assert not any("high imports" in e for e in errors)  # downward, and the version: allowed
    assert circles(package) == [["flexhrl_cli.high.b", "flexhrl_cli.low.a",
                                 "flexhrl_cli.high.b"]]
    within = _package(tmp_path / "w", {"__init__.py": "", "r/__init__.py": "",
                                       "r/x.py": "from .y import z\n", "r/y.py": "from . import x\n"})
    assert circles(within) == [["flexhrl_cli.r.x", "flexhrl_cli.r.y", "flexhrl_cli.r.x"]]


# -- the house: small modules, short lines (issue 23, item 9) ------------------------------------

MAX_LINES = 500   # lines per module
MAX_WIDTH = 100   # characters per line


def size_errors(package: Path) -> list[str]:
    """Every module over MAX_LINES lines and every line over MAX_WIDTH characters."""
    errors = []
    for path in sorted(package.rglob("*.py")):
        lines = path.read_text(encoding="utf-8").splitlines()
        where = path.relative_to(package.parent).as_posix()
        if len(lines) > MAX_LINES:
            errors.append(f"{where}: {len(lines)} lines (at most {MAX_LINES}; split the module)")
        errors += [f"{where}:{n}: {len(line)} characters (at most {MAX_WIDTH})"
                   for n, line in enumerate(lines, 1) if len(line) > MAX_WIDTH]
    return errors


def test_every_module_is_at_most_500_lines_of_at_most_100_characters():
    errors = size_errors(PACKAGE)
    assert errors == [], "\n".join(errors)


def test_the_size_check_catches_a_long_module_and_a_long_line(tmp_path):
    package = _package(tmp_path, {
        "__init__.py": "",
        "ok.py": "x = 1\n" * (MAX_LINES - 1) + "# " + "é" * (MAX_WIDTH - 2) + "\n",
        "long.py": "x = 1\n" * (MAX_LINES + 1),
        "r/wide.py": "a = 1\nwords = '" + "w" * MAX_WIDTH + "'\n",
    })
    assert size_errors(package) == [
        "flexhrl_cli/long.py: 501 lines (at most 500; split the module)",
        "flexhrl_cli/r/wide.py:2: 110 characters (at most 100)"]
