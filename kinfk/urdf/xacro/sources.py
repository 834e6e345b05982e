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
        # node -> its origin, and its calls when it has any (two tables, so that a copy allocates
        # nothing: a tuple per copied element made the garbage collector run measurably more)
        self.origins: dict[Any, Origin] = {}
        self.calls: dict[Any, tuple[Call, ...]] = {}
        self.texts: dict[str, bytes] = {}  # file -> text, for the files holding a kinfk: comment
        self._names: dict[str, str] = {}
        self._pending: tuple[Call, ...] | None = None  # the calls of the next macro body copied
        self._lines: list[int] = []
        self._origins: list[Origin | None] = []
        self._calls: list[tuple[Call, ...]] = []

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
        origins = self.origins

        def element(node: Any, line: int, offset: int) -> None:
            tag = START_TAG.match(raw, offset) if raw is not None and offset >= 0 else None
            if tag is None or b"\n" not in tag.group():
                origins[node] = Origin(shown, line)
                return
            text = tag.group()
            end = line + text.count(b"\n")
            attributes = {}
            for match in _ATTRIBUTE.finditer(text):
                at = line + text.count(b"\n", 0, match.start())
                if at != end:
                    attributes[match.group(1).decode("utf-8", "replace")] = at
            origins[node] = Origin(shown, end, tuple(attributes.items()))

        return element

    def cloned(self, original: Any, clone: Any) -> None:
        """``clone`` is a deep copy of ``original``: each copied element gets its original's origin;
        the copy of a macro body (the first copy after :meth:`calling`) also that call's chain."""
        pending, self._pending = self._pending, None
        origins, calls = self.origins, self.calls

        def copy(old: Any, new: Any) -> None:  # as deep as minidom's copy, which just returned
            origin = origins.get(old)
            if origin is not None:
                origins[new] = origin
                chain = calls.get(old) if pending is None else pending
                if chain:
                    calls[new] = chain
            for a, b in zip(old.childNodes, new.childNodes, strict=False):
                if a.nodeType == 1:
                    copy(a, b)

        copy(original, clone)

    def calling(self, macro_call: Callable[..., bool]) -> Callable[..., bool]:
        """xacro's ``handle_macro_call(node, macros, symbols)``, noting the call for the copy of the
        macro's body it makes first."""

        def handle_macro_call(node: Any, *rest: Any) -> bool:
            if not node.tagName.startswith("xacro:"):
                return macro_call(node, *rest)
            origin, outer = self.origins.get(node), self.calls.get(node, ())
            args = ", ".join(f"{k}={v}" for k, v in node.attributes.items())
            if len(args) > MAX_ARGS_SHOWN:
                args = args[:MAX_ARGS_SHOWN] + "..."
            site = Call(node.tagName[6:], origin.file if origin else self.top, origin.line if origin else 0, args)
            self._pending = (*outer, site)
            try:
                return macro_call(node, *rest)
            finally:
                self._pending = None
                self.origins.pop(node, None)  # the call is replaced by what it made
                self.calls.pop(node, None)

        return handle_macro_call

    def written(self, nodes: list[Any], offsets: list[int], data: bytes) -> None:
        """The writer wrote the output ``data``, the start tag of ``nodes[i]`` from byte ``offsets[i]``
        (ascending)."""
        line, at = 1, 0
        for offset in offsets:
            line += data.count(b"\n", at, offset)
            at = offset
            self._lines.append(line)
        origins, calls = self.origins, self.calls
        self._origins = [origins.get(node) for node in nodes]
        self._calls = [calls.get(node, ()) for node in nodes]

    def map(self, label: str) -> SourceMap:
        """The map of the output written, whose findings name it ``label``."""
        return SourceMap(label, self.top, tuple(self._lines), tuple(self._origins), tuple(self._calls), dict(self.texts))
