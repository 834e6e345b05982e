"""Lint, types and layout: the same checks CI runs (they can fail), module size and the direction of imports."""

from __future__ import annotations

import ast
import re
import shutil
import subprocess

import pytest

from conftest import REPO


@pytest.mark.parametrize(
    "command",
    [
        ["ruff", "check", "kinfk", "tests", "scripts"],
        ["ruff", "format", "--check", "kinfk", "tests", "scripts"],
        ["mypy", "kinfk"],
    ],
    ids=["ruff-check", "ruff-format", "mypy"],
)
def test_clean(command: list[str]) -> None:
    if shutil.which(command[0]) is None:
        pytest.fail(f"{command[0]} is not installed; it is part of the test extra")
    result = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr


MAX_LINES = 400  # issue 12's ceiling (aim for 300)


def test_modules_stay_small() -> None:
    modules = sorted(p for p in (REPO / "kinfk").rglob("*") if p.suffix in (".py", ".pyx", ".pyi"))
    assert len(modules) > 30, "the kinfk/ tree was not found"
    too_long = [f"{p.relative_to(REPO)}: {n} lines" for p in modules if (n := len(p.read_text().splitlines())) > MAX_LINES]
    assert not too_long, f"over the {MAX_LINES}-line ceiling: " + "; ".join(too_long)


# The layers, lowest first (issue 12): a module may import its own layer or a lower one, never a
# higher one, nor another group of its own layer (check and view stay apart). The public surface
# kinfk/__init__.py sits above every library layer and may load the view only lazily (inside a
# function, its __getattr__); only kinfk/__main__.py imports the command line.
LAYERS: dict[str, tuple[int, str]] = {
    "kinfk.errors": (0, "core"),
    "kinfk.numbers": (0, "core"),
    "kinfk.typing": (0, "core"),
    "kinfk.catalogue": (0, "core"),
    "kinfk.model": (0, "core"),
    "kinfk.transforms": (0, "core"),
    "kinfk.poses": (0, "core"),
    "kinfk.urdf": (1, "urdf"),
    "kinfk.solver": (2, "solver"),  # program, run, kernel choice, protocol, the NumPy and compiled kernels
    "kinfk.configuration": (2, "solver"),
    "kinfk.robot_base": (2, "solver"),
    "kinfk.robot_compiled": (2, "solver"),
    "kinfk.robot": (2, "solver"),
    "kinfk.ik": (2, "solver"),  # inverse kinematics (issue 27): Robot.ik runs it on the robot's kernel
    "kinfk.parts": (2, "solver"),  # drawn parts (issue 24 item 4): Robot.scene builds them, the view and export read them
    "kinfk.loading": (2, "solver"),
    "kinfk.check": (3, "check"),
    "kinfk.view": (3, "view"),
    "kinfk.data": (3, "data"),
    "kinfk.dask": (3, "data"),
    "kinfk": (4, "public API"),  # kinfk/__init__.py itself, not the modules below it
    "kinfk.lsp": (4, "lsp"),  # the language server (kinfk lsp), over check; only cli imports it
    "kinfk.cli": (5, "cli"),
    "kinfk.__main__": (6, "python -m kinfk"),
}
# importer -> what it may import inside functions only (an upward import allowed only so): kinfk/__init__
# imports the view lazily, so `import kinfk` and fk load no view, trimesh or meshcat (tests/project/test_api.py).
LAZY_ONLY = {"kinfk": ("kinfk.view",)}


def layer(module: str) -> tuple[int, str] | None:
    """The layer of a kinfk module (its package's for a module of a subpackage), None if unlisted."""
    if module in LAYERS:
        return LAYERS[module]
    parts = module.split(".")
    for end in range(len(parts) - 1, 1, -1):
        if ".".join(parts[:end]) in LAYERS:
            return LAYERS[".".join(parts[:end])]
    return None


def module_name(relative: str) -> str:
    """``check/engine.py`` -> ``kinfk.check.engine``; ``urdf/__init__.py`` -> ``kinfk.urdf``."""
    parts = ["kinfk", *relative.rsplit(".", 1)[0].split("/")]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(relative: str, text: str, modules: set[str]) -> list[tuple[int, str, str, bool]]:
    """``(line, statement, kinfk module imported, at import time)`` for every kinfk import in one
    module: module level, inside functions and under TYPE_CHECKING alike (the last two are not
    "at import time"), relative imports resolved. ``from X import name`` imports module X.name when
    ``modules`` has it, else X; ``importlib.import_module`` with a constant name counts too."""
    name = module_name(relative)
    package = name if relative.endswith("__init__.py") else name.rsplit(".", 1)[0]
    found: list[tuple[int, str, str, bool]] = []
    if relative.endswith(".pyx"):  # Cython: ast cannot read it, but its one-line (c)imports are Python
        plain = re.compile(r"\s*(from\s+\S+\s+)?c?import\s")
        lines = [re.sub(r"\bcimport\b", "import", line) if plain.match(line) else "" for line in text.splitlines()]
        tree = ast.parse("\n".join(lines))
    else:
        tree = ast.parse(text)

    def absolute(target: str, level: int, anchor: str = package) -> str:
        if level == 0:
            return target
        base = anchor.split(".")[: len(anchor.split(".")) - (level - 1)]
        return ".".join([*base, target] if target else base)

    def visit(node: ast.AST, at_import_time: bool) -> None:
        for child in ast.iter_child_nodes(node):
            runtime = at_import_time
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                runtime = False
            test = ast.unparse(child.test) if isinstance(child, ast.If) else ""
            if isinstance(child, ast.If) and test.removeprefix("not ").removeprefix("typing.") == "TYPE_CHECKING":
                typed, run = (child.orelse, child.body) if test.startswith("not ") else (child.body, child.orelse)
                for inner in typed:
                    visit_one(inner, False)
                for inner in run:
                    visit_one(inner, at_import_time)
                continue
            visit_one(child, runtime)

    def visit_one(child: ast.AST, runtime: bool) -> None:
        statement = ast.unparse(child) if isinstance(child, (ast.Import, ast.ImportFrom)) else ""
        targets: list[str] = []
        if isinstance(child, ast.Import):
            targets = [alias.name for alias in child.names]
        elif isinstance(child, ast.ImportFrom):
            source = absolute(child.module or "", child.level)
            targets = [f"{source}.{a.name}" if f"{source}.{a.name}" in modules else source for a in child.names]
        elif (
            isinstance(child, ast.Call)
            and ast.unparse(child.func) in ("importlib.import_module", "_importlib.import_module", "import_module")
            and child.args
            and isinstance(child.args[0], ast.Constant)
            and isinstance(child.args[0].value, str)
        ):
            statement = ast.unparse(child)
            target = child.args[0].value
            dots = len(target) - len(target.lstrip("."))
            anchor = name if len(child.args) > 1 and ast.unparse(child.args[1]) == "__name__" else package
            targets = [absolute(target[dots:], dots, anchor) if dots else target]
        for target in dict.fromkeys(targets):  # `from .x import a, b` is one import of x
            if target == "kinfk" or target.startswith("kinfk."):
                found.append((getattr(child, "lineno", 0), statement, target, runtime))
        visit(child, runtime)

    visit(tree, True)
    return found


def upward_imports(sources: dict[str, str]) -> list[str]:
    """Every import in ``sources`` (path below kinfk/ -> text) that runs against :data:`LAYERS`,
    as ``kinfk/PATH:LINE: STATEMENT: why``."""
    modules = {module_name(relative) for relative in sources} | set(LAYERS)
    problems = []
    for relative, text in sorted(sources.items()):
        importer = module_name(relative)
        own = layer(importer)
        if own is None:
            problems.append(f"kinfk/{relative}: {importer} is in no layer; add it to LAYERS in tests/project/test_style.py")
            continue
        for line, statement, target, at_import_time in imports(relative, text, modules):
            theirs = layer(target)
            where = f"kinfk/{relative}:{line}: {statement}"
            if theirs is None:
                problems.append(f"{where}: {target} is in no layer; add it to LAYERS in tests/project/test_style.py")
            elif theirs[0] > own[0] and (at_import_time or not lazy(importer, target)):
                problems.append(f"{where}: {own[1]} (layer {own[0]}) imports {target}, {theirs[1]} (layer {theirs[0]}): upward")
            elif theirs[0] == own[0] and theirs[1] != own[1]:
                problems.append(f"{where}: {own[1]} imports {target}, {theirs[1]}: the two stay apart")
            elif at_import_time and lazy(importer, target):
                problems.append(f"{where}: {importer} may import {target} only lazily (inside a function)")
    return problems


def lazy(importer: str, target: str) -> bool:
    """Whether :data:`LAZY_ONLY` lets ``importer`` import ``target`` inside functions (and only there)."""
    return any(target == m or target.startswith(m + ".") for m in LAZY_ONLY.get(importer, ()))


def kinfk_sources() -> dict[str, str]:
    root = REPO / "kinfk"
    return {p.relative_to(root).as_posix(): p.read_text() for p in sorted(root.rglob("*")) if p.suffix in (".py", ".pyx", ".pyi")}


def test_imports_run_one_way() -> None:
    sources = kinfk_sources()
    assert {"model.py", "robot.py", "urdf/reader.py", "check/engine.py", "view/viewer.py", "cli/main.py"} <= set(sources)
    problems = upward_imports(sources)
    assert not problems, "imports against the layers:\n" + "\n".join(problems)


# (module, its text, how the report starts): each a way an import runs upward, or is allowed ("").
PLANTED = [
    (
        "model.py",
        "import kinfk.cli\n",
        "kinfk/model.py:1: import kinfk.cli: core (layer 0) imports kinfk.cli, cli (layer 5): upward",
    ),
    (
        "model.py",
        "if TYPE_CHECKING:\n    from .robot import Robot\n",
        "kinfk/model.py:2: from .robot import Robot: core (layer 0)",
    ),
    (
        "urdf/tree.py",
        "def f():\n    from .. import view\n",
        "kinfk/urdf/tree.py:2: from .. import view: urdf (layer 1) imports kinfk.view",
    ),
    (
        "robot.py",
        "from . import load\n",
        "kinfk/robot.py:1: from . import load: solver (layer 2) imports kinfk, public API (layer 4)",
    ),
    (
        "check/engine.py",
        "from ..view.scene import x\n",
        "kinfk/check/engine.py:1: from ..view.scene import x: check imports kinfk.view.scene",
    ),
    (
        "view/scene.py",
        "from ..cli.args import fmt\n",
        "kinfk/view/scene.py:1: from ..cli.args import fmt: view (layer 3) imports kinfk.cli.args",
    ),
    (
        "__init__.py",
        "from .view import Viewer\n",
        "kinfk/__init__.py:1: from .view import Viewer: kinfk may import kinfk.view only lazily",
    ),
    (
        "__init__.py",
        "if not TYPE_CHECKING:\n    from . import view\n",
        "kinfk/__init__.py:2: from . import view: kinfk may import",
    ),
    ("__init__.py", "import kinfk.cli\n", "kinfk/__init__.py:1: import kinfk.cli: public API (layer 4) imports kinfk.cli"),
    (
        "solver/_kernel.pyx",
        "from ..cli import main\n",
        "kinfk/solver/_kernel.pyx:1: from ..cli import main: solver (layer 2) imports kinfk.cli",
    ),
    (
        "solver/_kernel.pyx",
        "from ..cli.x cimport y\n",
        "kinfk/solver/_kernel.pyx:1: from ..cli.x import y: solver (layer 2) imports kinfk.cli.x",
    ),
    (
        "catalogue.py",
        "importlib.import_module('kinfk.view')\n",
        "kinfk/catalogue.py:1: importlib.import_module('kinfk.view'): core",
    ),
    (
        "loading.py",
        "import_module('..view', __name__)\n",
        "kinfk/loading.py:1: import_module('..view', __name__): solver (layer 2)",
    ),
    (
        "robot.py",
        "from .view.export import posed_scene\n",
        "kinfk/robot.py:1: from .view.export import posed_scene: solver (layer 2) imports kinfk.view.export",
    ),
    (
        "robot.py",
        "def scene():\n    from .view.export import posed_scene\n",
        "kinfk/robot.py:2: from .view.export import posed_scene",
    ),
    (
        "loading.py",
        "def scene():\n    from .view.export import posed_scene\n",
        "kinfk/loading.py:2: from .view.export import posed_scene",
    ),
    ("helpers.py", "", "kinfk/helpers.py: kinfk.helpers is in no layer"),
    ("solver/_kernel.pyx", "from cython.parallel cimport prange\nfrom libc.math cimport cos\nfrom ..model import Joint\n", ""),
    ("__init__.py", "if TYPE_CHECKING:\n    from . import view\nelse:\n    from .robot import Robot\n", ""),
]


@pytest.mark.parametrize(("relative", "text", "expected"), PLANTED)
def test_the_import_check_finds_an_upward_import(relative: str, text: str, expected: str) -> None:
    problems = upward_imports({"cli/__init__.py": "", "view/__init__.py": "", "view/scene.py": "", relative: text})
    if expected:
        assert any(p.startswith(expected) for p in problems), problems
    else:
        assert not [p for p in problems if p.startswith(f"kinfk/{relative}")], problems


def test_the_import_check_allows_what_the_layers_allow() -> None:
    sources = {
        "__init__.py": "from .robot import Robot\ndef __getattr__(name):\n    import kinfk.view\n",
        "__main__.py": "from .cli.main import main\n",
        "cli/main.py": "from .. import __version__\nfrom ..view import Viewer\nfrom ..check import check_file\n",
        "check/engine.py": "from .. import urdf\nfrom ..urdf import meshes\nfrom ..robot import Robot\n",
        "view/viewer.py": "from ..robot import Robot\nfrom .scene import Part\n",
        "robot.py": "from . import transforms, urdf\nfrom .solver import run\n",
        "urdf/reader.py": "from ..model import Link\nfrom .tree import build_model\n",
        "model.py": "from .errors import Finding\n",
    }
    assert upward_imports(sources) == []
