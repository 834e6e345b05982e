"""Which files xacro expansions read: the file itself, its ``xacro:include`` files and yaml loads
(``$(find)`` folders included), and the folders a glob include looked in.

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
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

_LOCAL = threading.local()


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
