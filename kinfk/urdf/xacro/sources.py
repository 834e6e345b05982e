"""Where each element xacro writes came from: the file and line that wrote it, and the macro calls
that instantiated it (issue 26).

Positions are kept out of band, never in the document, so a file cannot forge one: kinfk's own
parser (:mod:`kinfk.urdf.xacro.document`) gives every element it builds its file and line in a
:class:`Sources` table keyed by the node object; a copy xacro makes of a macro body or a block
(``cloneNode``) gets its original's, and a macro body's copy also the call that asked for it
(:meth:`Sources.calling`, around xacro's ``handle_macro_call``); the writer notes the output line of
each element as it writes it (:meth:`Sources.written`). The result is a
:class:`~kinfk.urdf.xacro.located.SourceMap`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from typing import Any

from ...errors import Call
from .located import Origin, SourceMap

# A start tag from its '<' (quoted values may hold '>'), and an attribute in it.
START_TAG = re.compile(rb"""<[^\s/!?>][^>"']*(?:(?:"[^"]*"|'[^']*')[^>"']*)*>""")
_ATTRIBUTE = re.compile(rb"""([^\s=/>]+)\s*=\s*(?:"[^"]*"|'[^']*')""")
MARKER = b"kinfk:"  # a file holding it keeps its text, for its suppression comments
MAX_ARGS_SHOWN = 60  # characters of a call's arguments kept


class Sources:
    """One expansion's positions: ``top`` is the top file's name as the caller gave it (findings
    name it so), ``root`` the folder xacro opens relative names from."""

    def __init__(self, top: str, root: str = os.curdir) -> None:
        self.top, self.root = top, root
        self.where: dict[Any, tuple[Origin, tuple[Call, ...]]] = {}  # node -> (its origin, its calls)
        self.texts: dict[str, bytes] = {}  # file -> text, for the files holding a kinfk: comment
        self._names: dict[str, str] = {}
        self._pending: tuple[Call, ...] | None = None  # the calls of the next macro body copied
        self._lines: list[int] = []
        self._written: list[tuple[Origin, tuple[Call, ...]] | None] = []

    def name(self, filename: str) -> str:
        """How findings name the file xacro opened as ``filename``: the top file as given; another
        relative to the working directory when inside it (and the top file's name is relative),
        else absolute."""
        known = self._names.get(filename)
        if known is not None:
            return known
        if filename == self.top:
            shown = filename
        else:
            real = os.path.abspath(os.path.join(self.root, filename))
            here = os.path.abspath(os.curdir)
            relative = not os.path.isabs(self.top) and (real == here or real.startswith(here + os.sep))
            shown = os.path.relpath(real, here) if relative else real
        self._names[filename] = shown
        return shown

    def parsed(self, file: str, raw: bytes | None) -> Callable[[Any, int, int], None]:
        """What kinfk's builder calls for each element it makes of ``file`` (``raw``: its bytes, as
        expat counts offsets; None when they are not UTF-8 or bytes it was given): the element, the
        line and byte offset of its ``<``. An element's line is that of the ``>`` ending its start
        tag (libxml2's, which the reader and the suppression comments use); an attribute on
        another line keeps its own."""
        shown = self.name(file)
        if raw is not None and MARKER in raw:
            self.texts[shown] = raw
        where = self.where

        def element(node: Any, line: int, offset: int) -> None:
            tag = START_TAG.match(raw, offset) if raw is not None and offset >= 0 else None
            if tag is None or b"\n" not in tag.group():
                where[node] = (Origin(shown, line), ())
                return
            text = tag.group()
            end = line + text.count(b"\n")
            attributes = {}
            for match in _ATTRIBUTE.finditer(text):
                at = line + text.count(b"\n", 0, match.start())
                if at != end:
                    attributes[match.group(1).decode("utf-8", "replace")] = at
            where[node] = (Origin(shown, end, tuple(attributes.items())), ())

        return element

    def cloned(self, original: Any, clone: Any) -> None:
        """``clone`` is a deep copy of ``original``: each copied element gets its original's origin;
        the copy of a macro body (the first copy after :meth:`calling`) also that call's chain."""
        calls, self._pending = self._pending, None
        where = self.where
        stack = [(original, clone)]
        while stack:
            old, new = stack.pop()
            known = where.get(old)
            if known is not None:
                where[new] = known if calls is None else (known[0], calls)
            stack.extend((a, b) for a, b in zip(old.childNodes, new.childNodes, strict=False) if a.nodeType == 1)

    def calling(self, macro_call: Callable[..., bool]) -> Callable[..., bool]:
        """xacro's ``handle_macro_call(node, macros, symbols)``, noting the call for the copy of the
        macro's body it makes first."""

        def handle_macro_call(node: Any, *rest: Any) -> bool:
            if not node.tagName.startswith("xacro:"):
                return macro_call(node, *rest)
            origin, outer = self.where.get(node, (None, ()))
            args = ", ".join(f"{k}={v}" for k, v in node.attributes.items())
            if len(args) > MAX_ARGS_SHOWN:
                args = args[:MAX_ARGS_SHOWN] + "..."
            site = Call(node.tagName[6:], origin.file if origin else self.top, origin.line if origin else 0, args)
            self._pending = (*outer, site)
            try:
                return macro_call(node, *rest)
            finally:
                self._pending = None

        return handle_macro_call

    def written(self, node: Any, line: int) -> None:
        """The writer wrote ``node``'s start tag from output line ``line``."""
        self._lines.append(line)
        self._written.append(self.where.get(node))

    def map(self, label: str) -> SourceMap:
        """The map of the output written, whose findings name it ``label``."""
        return SourceMap(label, self.top, tuple(self._lines), tuple(self._written), dict(self.texts))
