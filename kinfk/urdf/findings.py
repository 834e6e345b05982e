"""A file's findings, gathered in memory that does not grow with how many there are.

A hostile file can hold millions of findings of one kind (3,000,000 unknown ``<x/>`` elements in
18 MB). Repeats of one cause are merged into their first finding as they are reported ("(and N
more like it, lines ...)"), and a file reports at most :data:`MAX_PER_RULE` findings of one rule
one by one; the rest are one finding that counts them. Either way only a count and the first few
lines are kept of what is merged.
"""

from __future__ import annotations

import bisect
import dataclasses
import re
from collections.abc import Hashable, Iterable

from ..errors import Finding, Location


class Repeats:
    """Findings merged into one: how many, and the smallest of their lines (at most one more than
    shown, to know whether to write "..."). Constant memory, however many are added."""

    SHOWN = 5

    def __init__(self) -> None:
        self.count = 0
        self.lines: list[int] = []  # distinct, sorted, non-zero

    def add(self, line: int) -> None:
        """Count one more finding, at ``line`` (0: none)."""
        self.count += 1
        lines = self.lines
        if not line or line in lines or (len(lines) > self.SHOWN and line > lines[-1]):
            return
        bisect.insort(lines, line)
        del lines[self.SHOWN + 1 :]

    def applied(self, f: Finding) -> Finding:
        """``f`` whose message counts the others and names their first lines (``f`` itself when
        none was added)."""
        if not self.count:
            return f
        shown = f", lines {self.shown()}" if self.lines else ""
        return dataclasses.replace(f, message=f"{f.message} (and {self.count} more like it{shown})")

    def shown(self) -> str:
        """The first lines as a message names them: ``"3, 7, 9, ..."`` ("..." when there are more)."""
        lines = self.lines
        return ", ".join(map(str, lines[: self.SHOWN])) + (", ..." if len(lines) > self.SHOWN else "")


_REPEATED = re.compile(r" \(and ([0-9]+) more like it(?:, lines ((?:[0-9]+, )*[0-9]+)(, \.\.\.)?)?\)\Z")


def repeated(message: str) -> tuple[str, int, list[int], bool] | None:
    """What :meth:`Repeats.applied` added to a message: ``(message before it, count, lines shown,
    whether more lines were left out)``; None when it added nothing."""
    match = _REPEATED.search(message)
    if match is None:
        return None
    lines = [int(n) for n in match.group(2).split(", ")] if match.group(2) else []
    return message[: match.start()], int(match.group(1)), lines, bool(match.group(3))


MAX_PER_RULE = 1000  # findings of one rule a file reports one by one (its blocking ones and the rest apart)


class Findings:
    """A file's findings as they are reported, in memory that does not grow with their number: a
    repeat of a cause already reported is merged into its first as it comes (counted, its line
    kept if it is among the first), and past :data:`MAX_PER_RULE` findings of one rule (blocking and
    not apart) the rest are counted in one finding at the end. ``blocking`` says whether any
    finding added blocks loading, merged ones included."""

    def __init__(self) -> None:
        self._kept: list[Finding] = []
        self._repeats: dict[int, Repeats] = {}  # index in _kept -> the repeats merged into it
        self._causes: dict[Hashable, int] = {}  # (code, blocking, cause) -> index in _kept
        self._counts: dict[tuple[str, bool], int] = {}  # (code, blocking) -> findings kept
        self._over: dict[tuple[str, bool], tuple[Finding, Repeats]] = {}  # the first left over, the rest
        self.blocking = False

    def add(self, f: Finding, cause: Hashable = None) -> Repeats | None:
        """Add ``f``; findings with the same ``cause`` (not None) of one rule become one. Returns
        what the repeats of ``f``'s cause are counted in (None without a cause, or when ``f`` was
        past the limit: see :meth:`over`), so that a caller that knows a finding repeats one can
        count its line there instead of building it."""
        self.blocking |= f.blocking
        key = (f.code, f.blocking, cause)
        at = self._causes.get(key) if cause is not None else None
        if at is not None:
            self._repeats[at].add(f.location.line)
            return self._repeats[at]
        rule = (f.code, f.blocking)
        count = self._counts.get(rule, 0)
        if count >= MAX_PER_RULE:
            over = self._over.get(rule)
            if over is None:
                self._over[rule] = (f, Repeats())
            else:
                over[1].add(f.location.line)
            return None
        self._counts[rule] = count + 1
        self._kept.append(f)
        if cause is None:
            return None
        self._causes[key] = len(self._kept) - 1
        repeats = self._repeats[len(self._kept) - 1] = Repeats()
        return repeats

    def over(self, f: Finding) -> Repeats | None:
        """Where the findings of ``f``'s rule (and blocking) past the limit are counted, once one
        was: every later one of them (of any cause) may be counted there instead of added."""
        over = self._over.get((f.code, f.blocking))
        return None if over is None else over[1]

    def adopt(self, findings: Iterable[Finding]) -> None:
        """Keep ``findings`` as they are: another collector's :meth:`merged` findings, already
        merged and limited (its line-0 count of a rule's rest is not counted again)."""
        for f in findings:
            self.blocking |= f.blocking
            rule = (f.code, f.blocking)
            self._counts[rule] = self._counts.get(rule, 0) + 1
            self._kept.append(f)

    def wanted(self, code: str, blocking: bool) -> bool:
        """Whether a finding of ``code`` would be reported on its own (not only counted): an
        expensive hint need not be worked out otherwise."""
        return self._counts.get((code, blocking), 0) < MAX_PER_RULE

    def merged(self) -> list[Finding]:
        """The findings in the order added, repeats counted in their first; then, per rule past the
        limit, one finding at line 0 that counts the rest and names their first lines."""
        merged = [self._repeats[i].applied(f) if i in self._repeats else f for i, f in enumerate(self._kept)]
        for (code, _), (first, rest) in self._over.items():
            rest.add(first.location.line)
            where = f" (lines {rest.shown()})" if rest.lines else ""
            message = f"{rest.count} more {code} findings past the first {MAX_PER_RULE}{where}; the first: {first.message}"
            hint = f"a file's first {MAX_PER_RULE} findings of one rule are reported one by one, the rest counted here"
            merged.append(dataclasses.replace(first, location=Location(first.location.file, 0, ""), message=message, hint=hint))
        return merged
