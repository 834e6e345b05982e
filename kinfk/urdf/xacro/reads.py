"""Which files xacro expansions read: the file itself, its ``xacro:include`` files and yaml loads
(``$(find)`` folders included), and the folders a glob include looked in; and, for a sandboxed
expansion, how it reads them (:func:`confined`: within its folders and its budget).

``kinfk view --watch`` re-reads a xacro file when one of them changes. Recording is opt-in and
per thread (an expansion runs in the thread that asked for it): outside :func:`recording` the
expansion is exactly as without it.

>>> with recording() as read:
...     robot = kinfk.load("arm.urdf.xacro")
>>> read   # [Path('/abs/arm.urdf.xacro'), Path('/abs/materials.xacro'), ...]
"""

from __future__ import annotations

import builtins
import contextlib
import os
import re
import stat
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Protocol

from .budget import YAML_BYTES_PER_BYTE, Budget, Refused

_LOCAL = threading.local()
_WILDCARD = re.compile(r"[*?[]")


class Confinement(Protocol):
    def check(self, filename: str, by: str | None = None) -> None: ...


@contextlib.contextmanager
def recording() -> Iterator[list[Path]]:
    """A list that collects, while inside, the absolute path of every file a xacro expansion in this
    thread opened or tried to open (a missing include is listed: creating it changes the result),
    in the order read, and of every folder a glob include searched. Files the sandbox refused are
    not listed. Nested recordings each see the reads made inside them."""
    outer: list[Path] | None = getattr(_LOCAL, "reads", None)
    reads: list[Path] = []
    _LOCAL.reads = reads
    try:
        yield reads
    finally:
        _LOCAL.reads = outer
        if outer is not None:
            outer.extend(reads)


def noting(xacro: Any) -> dict[str, object]:
    """Replacements for the ``open`` and ``glob`` that the ``xacro`` module uses (whatever they are
    now: the sandbox's or the built-in ones), which also note what they read into the current
    :func:`recording`; none when no recording is active."""
    active: list[Path] | None = getattr(_LOCAL, "reads", None)
    if active is None:
        return {}
    reads = active
    opener = vars(xacro).get("open", builtins.open)
    globber = vars(xacro)["glob"]

    def open_(file: Any, *args: Any, **kwargs: Any) -> Any:
        path = Path(os.path.abspath(os.fspath(file)))
        try:
            handle = opener(file, *args, **kwargs)
        except OSError:  # missing or unreadable: listed all the same (not a refusal, which is no OSError)
            reads.append(path)
            raise
        reads.append(path)
        return handle

    class Glob:
        @staticmethod
        def glob(pattern: str) -> list[str]:
            matches: list[str] = globber.glob(pattern)  # the sandbox's refuses a folder outside first
            folder = os.path.dirname(pattern.split("*")[0].split("?")[0].split("[")[0]) or "."
            reads.append(Path(os.path.abspath(folder)))  # a file added there changes the matches
            return matches

    return {"open": open_, "glob": Glob}


def confined(xacro: Any, budget: Budget, confinement: Confinement, check: Callable[[object], object]) -> dict[str, object]:
    """Replacements for xacro's ``open`` and ``glob`` and for its ``load_yaml``, for a sandboxed
    expansion: every file opened is inside ``confinement`` (``..`` and symlinks resolved) and a
    regular file, its size charged to ``budget``; a glob include's pattern holds no ``..`` after a
    wildcard and its matches outside are dropped (so that whether a file outside exists makes no
    difference); a yaml file's objects are charged before it is parsed, the parse keeps to the
    deadline, and its value passes ``check``."""

    def open_(file: Any, *args: Any, **kwargs: Any) -> Any:
        filename = os.fspath(file)
        stack = [f for f in xacro.filestack or () if f]
        if stack and os.path.normpath(stack[-1]) == os.path.normpath(filename):
            stack.pop()  # an include: xacro names the file before opening it; the includer asked
        confinement.check(filename, stack[-1] if stack else None)
        with contextlib.suppress(OSError):  # a missing file: open says so
            info = os.stat(filename)
            if not stat.S_ISREG(info.st_mode):  # a FIFO would block open() for ever, /dev/zero never end
                raise Refused(f"{filename} is not a regular file")
            budget.spend(info.st_size)
        return builtins.open(file, *args, **kwargs)

    def inside(filename: str) -> bool:
        try:
            confinement.check(filename)
        except Refused:
            return False
        return True

    class Glob:
        @staticmethod
        def glob(pattern: str) -> list[str]:
            confinement.check(os.path.dirname(_WILDCARD.split(pattern)[0]) or ".")
            parts = Path(pattern).parts
            first = next((i for i, part in enumerate(parts) if _WILDCARD.search(part)), len(parts))
            if ".." in parts[first:]:
                raise Refused(f"include '{pattern}': a '..' after a wildcard could leave the folder; name the folder instead")
            import glob

            return [match for match in glob.glob(pattern) if inside(match)]

    def load_yaml(filename: str) -> object:
        """``xacro.load_yaml``, bounded: the file's text read first, its objects charged, then parsed."""
        path = xacro.abs_filename_spec(filename)
        with vars(xacro).get("open", open_)(os.path.join(xacro.root_dir, path)) as handle:
            text = handle.read()
        budget.spend(YAML_BYTES_PER_BYTE * len(text))  # yaml aliases can also nest a billion items: check
        xacro.filestack.append(path)
        try:
            import yaml

            return check(xacro.YamlListWrapper.wrap(yaml.load(text, Loader=_yaml_loader(xacro, budget))))
        finally:
            xacro.filestack.pop()
            xacro.all_includes.append(path)

    return {"open": open_, "glob": Glob, "load_yaml": load_yaml}


def _yaml_loader(xacro: Any, budget: Budget) -> Any:
    """PyYAML's safe loader with xacro's units (``!degrees``, ...) and the deadline checked at
    every node (PyYAML reads about 20 kB a second: a 1 MB file would not stop for a minute)."""
    import yaml

    class Loader(yaml.SafeLoader):
        def compose_node(self, parent: Any, index: Any) -> Any:
            budget.tick()
            return super().compose_node(parent, index)

        def construct_object(self, node: Any, deep: bool = False) -> Any:
            budget.tick()
            return super().construct_object(node, deep)

    for unit in xacro.ConstructUnits:
        Loader.add_constructor(unit.value.tag, unit.constructor)
    return Loader
