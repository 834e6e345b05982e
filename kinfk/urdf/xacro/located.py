"""Findings on the URDF xacro made, moved to the xacro source that wrote it (issue 26).

An expansion (:func:`kinfk.urdf.xacro.files.expand_located`) returns a
:class:`~kinfk.urdf.robot_text.RobotText`: the URDF bytes, with the :class:`SourceMap` of the
lines it wrote (made by :mod:`kinfk.urdf.xacro.sources`).
:meth:`SourceMap.locate` gives each finding on those lines the file and line of the xacro source
that wrote the element (an attribute on a line of its own: that line), the chain of macro calls
that instantiated it, and its line in the expanded text; findings of one rule on one source line
that several calls instantiated become one, listing the calls.
"""

from __future__ import annotations

import bisect
import dataclasses
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ...errors import Call, Finding, Location
from ..findings import Repeats, repeated

MAX_CALLS = 20  # call chains one finding keeps; the rest are counted


@dataclass(frozen=True)
class Origin:
    """Where the source wrote an element: file (as findings name it), line (of the ``>`` ending
    its start tag), and the attributes written on other lines (name, line)."""

    file: str
    line: int
    attributes: tuple[tuple[str, int], ...] = ()

    def line_for(self, message: str) -> int:
        """The line a finding with ``message`` is at: that of an attribute it names which sits on a
        line of its own, else the element's."""
        for name, line in self.attributes:
            if re.search(rf"(?<![\w:.-]){re.escape(name)}(?![\w:.-])", message):
                return line
        return self.line


@dataclass(frozen=True)
class SourceMap:
    """Output lines -> where the source wrote them. ``lines[i]`` is the output line element ``i``'s
    start tag begins on (ascending), ``origins[i]`` its origin (None: not known) and ``calls[i]``
    the macro calls that made it (outermost first);
    ``label`` is how findings name the output (``FILE#expanded``), ``top`` the top file; ``texts``
    the source files holding a ``kinfk:`` comment, file -> bytes."""

    label: str
    top: str
    lines: tuple[int, ...]
    origins: tuple[Origin | None, ...]
    calls: tuple[tuple[Call, ...], ...]
    texts: dict[str, bytes]

    def at(self, line: int) -> tuple[Origin, tuple[Call, ...]] | None:
        """The origin of the element whose start tag holds output ``line`` (None: none)."""
        i = bisect.bisect_right(self.lines, line) - 1
        origin = self.origins[i] if line > 0 and i >= 0 else None
        return None if origin is None else (origin, self.calls[i])

    def made(self) -> dict[str, set[int]]:
        """file -> the lines of its elements and macro calls this expansion made something of."""
        lines: dict[str, set[int]] = {}
        for origin in self.origins:
            if origin is not None:
                lines.setdefault(origin.file, set()).add(origin.line)
        for chain in {id(c): c for c in self.calls if c}.values():  # chains are shared by the elements they made
            for call in chain:
                lines.setdefault(call.file, set()).add(call.line)
        return lines

    def locate(self, findings: Iterable[Finding]) -> list[Finding]:
        """``findings`` on the output at their source, merged across calls, in file order (the
        top file first), then line order."""
        kept: list[Finding] = []
        index: dict[tuple[str, bool, str, int], int] = {}
        for f in findings:
            moved = self._moved(f)
            where = moved.location
            key = (moved.code, moved.blocking, where.file, where.line)
            at = index.get(key) if where.calls else None
            if at is not None and not set(where.calls) & set(kept[at].location.calls):
                kept[at] = _with_calls(kept[at], where.calls, where.more_calls)
                continue
            if where.calls and at is None:
                index[key] = len(kept)
            kept.append(moved)
        return sorted(kept, key=self.order)

    def order(self, f: Finding) -> tuple[bool, str, int]:
        """Sort key: the top file's findings first, then by file and line."""
        return (f.location.file != self.top, f.location.file, f.location.line)

    def _moved(self, f: Finding) -> Finding:
        expanded = f.location.line
        found = self.at(expanded)
        if found is None:
            return dataclasses.replace(f, location=dataclasses.replace(f.location, file=self.top)) if not expanded else f
        origin, calls = found
        line = origin.line_for(f.message)
        chains: list[tuple[Call, ...]] = [calls] if calls else []
        message = self._repeats(f.message, origin.file, line, chains)
        chains.sort(key=_placed)
        location = Location(
            origin.file, line, f.location.element, tuple(chains[:MAX_CALLS]), expanded, max(0, len(chains) - MAX_CALLS)
        )
        return dataclasses.replace(f, location=location, message=message)

    def _repeats(self, message: str, file: str, line: int, chains: list[tuple[Call, ...]]) -> str:
        """``message`` whose "(and N more like it, lines ...)" names source lines: the repeats on
        ``file``'s ``line`` itself (other calls of it) go to ``chains`` instead."""
        said = repeated(message)
        if said is None:
            return message
        base, count, lines, more = said
        others: list[tuple[str, int]] = []
        for expanded in lines:
            found = self.at(expanded)
            if found is None:
                others.append((self.label, expanded))
                continue
            origin, calls = found
            at = origin.line_for(base)
            if (origin.file, at) == (file, line) and calls:
                count -= 1
                if calls not in chains:
                    chains.append(calls)
            elif (origin.file, at) not in others:
                others.append((origin.file, at))
        if count <= 0:
            return base
        shown = [str(n) if f == file else f"{f}:{n}" for f, n in others[: Repeats.SHOWN]]
        tail = ", ..." if more or len(others) > Repeats.SHOWN else ""
        return f"{base} (and {count} more like it" + (f", lines {', '.join(shown)}{tail}" if shown else "") + ")"


def _with_calls(f: Finding, calls: Sequence[tuple[Call, ...]], more: int) -> Finding:
    """``f`` also instantiated by the chains ``calls``."""
    where = f.location
    new = [c for c in calls if c not in where.calls]
    merged = tuple(sorted((*where.calls, *new), key=_placed))
    extra = where.more_calls + more + max(0, len(merged) - MAX_CALLS)
    return dataclasses.replace(f, location=dataclasses.replace(where, calls=merged[:MAX_CALLS], more_calls=extra))


def _placed(chain: tuple[Call, ...]) -> list[tuple[str, int]]:
    """Sort key of a call chain: where its calls are, outermost first."""
    return [(call.file, call.line) for call in chain]
