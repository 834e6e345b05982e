"""No import circle among kinfk's modules (issue 24 item 5), inside a layer or across one.

tests/project/test_style.py holds the layers: an import against them is upward, so a circle through two
layers is already one of its failures. A circle inside a layer (``cli.args`` importing
``cli.config_source``, which imports ``cli.args``) breaks no layer rule and is found here. Every
import that runs counts, at import time or inside a function alike, so that no module needs
another one half-initialised and the modules of a layer read one after the other; an import
under ``TYPE_CHECKING`` never runs (a type named for its annotations) and does not count, nor does
an upward import :data:`test_style.LAZY_ONLY` allows (its own test keeps it lazy)."""

from __future__ import annotations

import ast

import pytest
from test_style import LAYERS, imports, kinfk_sources, lazy, module_name


def import_graph(sources: dict[str, str]) -> dict[str, set[str]]:
    """kinfk module -> the kinfk modules it imports (``from pkg import name`` of a name that is not
    a module is an import of ``pkg``), from ``sources`` (path below kinfk/ -> text)."""
    modules = {module_name(relative) for relative in sources} | set(LAYERS)
    graph: dict[str, set[str]] = {module_name(relative): set() for relative in sources}
    for relative, text in sources.items():
        importer = module_name(relative)
        typing_only = type_checking_lines(relative, text)
        for line, _, target, at_import_time in imports(relative, text, modules):
            if line in typing_only:
                continue
            while target not in modules and "." in target:  # kinfk.errors.KinfkError -> kinfk.errors
                target = target.rsplit(".", 1)[0]
            if target != importer and not (not at_import_time and lazy(importer, target)):
                graph[importer].add(target)
    return graph


def type_checking_lines(relative: str, text: str) -> set[int]:
    """The lines of the imports under ``if TYPE_CHECKING:`` (or the ``else`` of ``if not
    TYPE_CHECKING:``) in one module, as test_style's reader finds them (Cython has none)."""
    if relative.endswith(".pyx"):
        return set()
    found: set[int] = set()
    for node in ast.walk(ast.parse(text)):
        if not isinstance(node, ast.If):
            continue
        test = ast.unparse(node.test)
        if test.removeprefix("not ").removeprefix("typing.") != "TYPE_CHECKING":
            continue
        for typed in node.orelse if test.startswith("not ") else node.body:
            found |= {n.lineno for n in ast.walk(typed) if isinstance(n, (ast.Import, ast.ImportFrom))}
    return found


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles of ``graph``: each strongly connected set of two or more modules, as one
    cycle through it (``a -> b -> a``), sorted; found without recursion (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph.get(start, ()))))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, targets = work[-1]
            target = next(targets, None)
            if target is not None:
                if target not in index:
                    index[target] = low[target] = len(index)
                    stack.append(target)
                    on_stack.add(target)
                    work.append((target, iter(sorted(graph.get(target, ())))))
                elif target in on_stack:
                    low[node] = min(low[node], index[target])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                members = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    members.append(member)
                    if member == node:
                        break
                if len(members) > 1:
                    found.append(_cycle(graph, set(members)))
    return sorted(found)


def _cycle(graph: dict[str, set[str]], members: set[str]) -> list[str]:
    """One cycle through the first of ``members``, staying inside them (breadth first: a shortest one)."""
    first = min(members)
    came_from: dict[str, str] = {}
    frontier = [first]
    while frontier:
        following = []
        for node in frontier:
            for target in sorted(graph.get(node, ())):
                if target == first:
                    path = [node]
                    while path[-1] != first:
                        path.append(came_from[path[-1]])
                    return [*reversed(path), first]
                if target in members and target not in came_from:
                    came_from[target] = node
                    following.append(target)
        frontier = following
    raise AssertionError(f"{sorted(members)} hold no cycle")  # a strongly connected set always does


def test_no_module_imports_itself_through_others() -> None:
    sources = kinfk_sources()
    assert {"cli/main.py", "data/__init__.py", "urdf/reader.py"} <= set(sources)
    found = circles(import_graph(sources))
    assert not found, "import circles:\n" + "\n".join(" -> ".join(cycle) for cycle in found)


# (modules and their texts, the circles expected): planted circles, and what is none.
PLANTED = [
    (
        {"cli/args.py": "from .configs import read\n", "cli/configs.py": "from .args import note\n"},
        [["kinfk.cli.args", "kinfk.cli.configs", "kinfk.cli.args"]],
    ),
    (  # an import inside a function runs too
        {
            "data/a.py": "def f():\n    from . import b\n",
            "data/b.py": "import kinfk.data.c\n",
            "data/c.py": "from .a import f\n",
        },
        [["kinfk.data.a", "kinfk.data.b", "kinfk.data.c", "kinfk.data.a"]],
    ),
    (  # one under TYPE_CHECKING never runs: no circle
        {
            "robot.py": "def scene():\n    from .parts.export import posed_scene\n",
            "parts/export.py": "if TYPE_CHECKING:\n    from ..robot import Robot\nelse:\n    from ..model import Link\n",
            "model.py": "if not TYPE_CHECKING:\n    pass\nelse:\n    from .robot import Robot\n",
        },
        [],
    ),
    (  # a package's __init__ and a module of it that imports a name of the package
        {"urdf/__init__.py": "from .tree import build\n", "urdf/tree.py": "from . import helper_value\n"},
        [["kinfk.urdf", "kinfk.urdf.tree", "kinfk.urdf"]],
    ),
    (  # two circles, reported apart; a module importing a name of its own is none
        {
            "check/a.py": "from .b import x\n",
            "check/b.py": "from .a import y\nfrom kinfk.check.b import z\n",
            "view/p.py": "import kinfk.view.q\n",
            "view/q.py": "from ..view import p\n",
        },
        [["kinfk.check.a", "kinfk.check.b", "kinfk.check.a"], ["kinfk.view.p", "kinfk.view.q", "kinfk.view.p"]],
    ),
    (  # a chain without a way back; the lazy upward import LAZY_ONLY allows
        {
            "urdf/tree.py": "from ..model import Link\n",
            "model.py": "from .errors import Finding\n",
            "__init__.py": "def __getattr__(name):\n    from . import view\n",
            "view/viewer.py": "from .. import __version__\n",
            "view/__init__.py": "from .viewer import Viewer\n",
        },
        [],
    ),
]


@pytest.mark.parametrize(("sources", "expected"), PLANTED)
def test_the_circle_check_finds_planted_circles(sources: dict[str, str], expected: list[list[str]]) -> None:
    assert circles(import_graph(sources)) == expected
