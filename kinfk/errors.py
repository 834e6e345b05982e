"""Every exception kinfk raises.

One root, :class:`KinfkError`. Messages are built here from structured attributes, so callers
can both print ``str(err)`` (one line: ``file:line: element: what is wrong; what was expected``)
and inspect the parts.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

Severity = Literal["error", "warning", "info"]  # a finding's; kinfk.catalogue.SEVERITIES lists them


class KinfkError(Exception):
    """Root of every error kinfk raises on purpose.

    Every one pickles (to cross a process, a Dask worker's say) as its type, ``args`` and
    attributes: the subclasses take their fields in ``__init__``, which pickle's default
    (``cls(*args)``) would call with the message instead.
    """

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        return _rebuilt, (type(self), self.args, dict(vars(self)))


def _rebuilt(cls: type[KinfkError], args: tuple[Any, ...], state: dict[str, Any]) -> KinfkError:
    error = cls.__new__(cls)
    error.args = args
    vars(error).update(state)
    return error


@dataclass(frozen=True)
class Call:
    """A xacro macro call: ``<xacro:MACRO ARGS>`` at ``file``'s ``line`` (``args`` as written)."""

    macro: str
    file: str
    line: int
    args: str = ""

    def __str__(self) -> str:
        where = f"{printable(self.file)}:{self.line}" if self.line else printable(self.file)
        return f"xacro:{printable(self.macro)} at {where}" + (f", {printable(self.args)}" if self.args else "")


MAX_CALLS_SHOWN = 3  # call chains a message lists; the rest are counted


@dataclass(frozen=True)
class Location:
    """Where something is in a robot description: file, 1-based line (0 if unknown), element.

    For a xacro file, ``file`` and ``line`` are where the xacro source wrote the element (the top
    file, an included file or a macro body), ``calls`` the chains of macro calls that instantiated
    it there (each outermost first; several when one source line was instantiated by several
    calls), ``expanded`` its line in the URDF xacro made (``kinfk expand``'s output; 0: not xacro).
    """

    file: str
    line: int
    element: str
    calls: tuple[tuple[Call, ...], ...] = ()
    expanded: int = 0
    more_calls: int = 0  # chains past those kept in ``calls``

    def __str__(self) -> str:
        where = f"{printable(self.file)}:{self.line}" if self.line else printable(self.file)
        return f"{where}: {printable(self.element)}" if self.element else where

    def called(self) -> str:
        """The macro calls as messages end with them: `` (xacro:seg at a.xacro:15, n=1; ...)``,
        each chain innermost call first (`` < `` the call that made it); "" for none."""
        if not self.calls:
            return ""
        chains = [" < ".join(str(call) for call in reversed(chain)) for chain in self.calls[:MAX_CALLS_SHOWN]]
        more = len(self.calls) - MAX_CALLS_SHOWN + self.more_calls
        if more > 0:
            chains.append(f"and {more} more call{'s' if more > 1 else ''}")
        return " (" + "; ".join(chains) + ")"


@dataclass(frozen=True)
class Finding:
    """One problem found in a robot description.

    ``code`` is a stable rule identifier, ``severity`` one of ``error``, ``warning``, ``info``;
    ``blocking`` is True for an error that leaves the kinematics undefined (``kinfk.load`` refuses
    the file), False for everything a loaded robot keeps in ``robot.findings``.
    """

    code: str
    severity: Severity
    location: Location
    message: str
    hint: str = ""
    blocking: bool = False

    def __str__(self) -> str:
        text = f"{self.location}: {printable(self.message)}"
        return (f"{text}; {printable(self.hint)}" if self.hint else text) + self.location.called()


# What a terminal or a CI log acts on, or hides, in a name a file chose. Listed, not taken from
# unicodedata's categories, so the set does not move with the Python version; docs/cli.md lists it.
_UNSAFE_CHARACTERS = (
    "\x00-\x1f\x7f-\x9f"  # C0, DEL and C1 controls: ESC and CSI (U+009B) sequences, BEL, CR, LF, NEL
    "\u2028\u2029"  # line and paragraph separators: a line break to some viewers
    "\u061c\u200e\u200f\u202a-\u202e\u2066-\u2069"  # bidi marks, embeddings, overrides, isolates: reorder a line
    "\xad\u180e\u200b-\u200d\u2060-\u2065\u206a-\u206f\ufeff\ufff9-\ufffb"  # invisible format characters
    "\U000e0000-\U000e007f"  # tag characters: invisible text
    "\ud800-\udfff"  # lone surrogates: a file name's bytes that are not UTF-8 (printing one would raise)
)
_SPACES = "[ \xa0\u1680\u2000-\u200a\u202f\u205f\u3000]*"  # what the GitHub runner trims before a command
_UNSAFE = re.compile(
    f"([{_UNSAFE_CHARACTERS}])"
    f"|^({_SPACES}):(?=:)"  # `::` starting a line: a GitHub workflow command (::error, ::add-mask, ...)
    "|(?<=#)#(?=[A-Za-z]*\\[)"  # `##[`, `##vso[`, `##teamcity[` anywhere in a line: CI log commands
)
_COMMAND_START = re.compile(f"{_SPACES}::")
MAX_SHOWN = 2000  # characters of a message shown: a file's text can hold a megabyte "name"


def _escaped(match: re.Match[str]) -> str:
    character, spaces = match.group(1), match.group(2)
    if character is not None:
        return repr(character)[1:-1]  # \n, \x1b, \x9b, \u202e, \udcff, \U000e0041
    return "\\x23" if spaces is None else spaces + "\\x3a"  # the `#` of `##[`, or the first `:` of `::`


def printable(text: str, limit: int | None = MAX_SHOWN) -> str:
    """``text`` safe to show, on one line, in a terminal or a CI log: the one escaping function every
    human-readable output uses (JSON and SARIF escape their own way and keep names exact).

    Control (C0, C1), bidi, line-separator, invisible-format and lone-surrogate characters are
    written as Python escapes (``\\n``, ``\\x1b``, ``\\x9b``, ``\\u202e``): a newline in a name cannot
    forge a line, ESC or CSI cannot drive the terminal, an override cannot reorder the line. A
    workflow command is broken too: ``::`` that starts ``text`` (after spaces) as ``\\x3a:``, and the
    second ``#`` of ``##[`` (``##vso[``...) as ``\\x23``. Anything else, other scripts included, is
    kept as it is, and so is a backslash: the escapes are for reading (``printable`` of its own
    output changes nothing), the exact text is in the JSON outputs.

    Args:
        text: a name, path or message, possibly from a hostile file.
        limit: characters of ``text`` shown (the rest is counted), or None for all.

    Returns:
        The escaped text.
    """
    if limit is None or len(text) <= limit:
        # every unsafe character is one str.isprintable refuses (a test checks it): the usual name
        # costs that scan, not the pattern's
        if text.isprintable() and "##" not in text and not _COMMAND_START.match(text):
            return text
        return _UNSAFE.sub(_escaped, text)
    return _UNSAFE.sub(_escaped, text[: limit + 1])[:limit] + f"...({len(text) - limit} more characters)"


SUGGESTION_WORK = 10_000_000  # what one file's (or one error's) "did you mean" may cost, in characters compared (about 1 s)
MAX_SUGGESTED = 100  # characters of a name a suggestion may be about, or suggest
_COMPARISON = 64  # what looking at one candidate costs before its characters (quick_ratio's dict), in characters


class CloseMatches:
    """ "Did you mean" within a bounded amount of work, as ``difflib.get_close_matches`` ranks them.

    difflib's ratio of two names costs up to the product of their lengths, so a file of thousands
    of long, similar names would make one misspelt name take minutes (20,000 names of 200
    characters: 100 s). Each comparison is charged its worst case against ``work``; once it is
    spent, or for a name over :data:`MAX_SUGGESTED` characters, nothing more is suggested. One
    object may serve a whole file, so that its many misspellings share one budget.
    """

    def __init__(self, work: int = SUGGESTION_WORK) -> None:
        self.left = work

    def __call__(self, name: str, valid: Iterable[str], n: int = 1, cutoff: float = 0.6) -> list[str]:
        """At most ``n`` names of ``valid`` whose ratio to ``name`` is at least ``cutoff``, best first."""
        import difflib  # only when a name is wrong
        import heapq

        if len(name) > MAX_SUGGESTED:
            return []
        matcher = difflib.SequenceMatcher()
        matcher.set_seq2(name)
        scored: list[tuple[float, str]] = []
        for candidate in valid:
            self.left -= _COMPARISON + len(candidate) + len(name)  # real_quick_ratio and quick_ratio: linear
            if self.left < 0:
                break
            if len(candidate) > MAX_SUGGESTED:
                continue
            matcher.set_seq1(candidate)
            if matcher.real_quick_ratio() < cutoff or matcher.quick_ratio() < cutoff:
                continue
            self.left -= len(candidate) * len(name)  # ratio: up to the product
            if self.left < 0:
                break
            score = matcher.ratio()
            if score >= cutoff:
                scored.append((score, candidate))
        return [candidate for _, candidate in heapq.nlargest(n, scored)]


class InputFileError(KinfkError, OSError):
    """A robot file that cannot be read at all (missing, a directory, no permission)."""

    def __init__(self, file: str, reason: str) -> None:
        self.file = file
        self.reason = reason
        super().__init__(f"{file}: {reason}")

    def __str__(self) -> str:  # OSError would otherwise format its own way
        return str(self.args[0])


class OutputError(KinfkError, OSError):
    """The output cannot be written (disk full, no permission, read-only folder): exit code 3."""

    def __init__(self, file: str, reason: str) -> None:
        self.file, self.reason = file, reason
        super().__init__(f"{file}: cannot write: {reason}")

    def __str__(self) -> str:  # OSError would otherwise format its own way
        return str(self.args[0])


class InvalidRobotError(KinfkError):
    """The file does not describe a robot kinfk can model (or, loaded with ``strict=True``, has an error).

    ``findings`` holds every error found (collected, not stopped at the first); the message is the
    first blocking one (the first error when none blocks), plus a count of the rest.
    """

    def __init__(self, findings: Sequence[Finding]) -> None:
        assert findings
        self.findings = tuple(findings)
        headline = next((f for f in self.findings if f.blocking), self.findings[0])
        more = len(self.findings) - 1
        suffix = f" (and {more} more error{'s' if more > 1 else ''})" if more else ""
        super().__init__(f"{headline}{suffix}")


class URDFSyntaxError(InvalidRobotError):
    """The file is not readable, well-formed, safe XML (a single finding: xml-invalid, xml-doctype, ...)."""

    def __init__(self, finding: Finding) -> None:
        self.file = finding.location.file
        self.line = finding.location.line
        self.reason = finding.message
        super().__init__([finding])


class UnknownNameError(KinfkError, LookupError):
    """A joint, link or robot name that is not there; lists close matches.

    ``looked`` (optional) says where the names were looked for and ends the message, in
    parentheses; ``empty`` replaces "the robot has no KINDs" when there are no valid names at all.
    """

    def __init__(self, kind: str, name: str, valid: Iterable[str], robot: str = "", *, looked: str = "", empty: str = "") -> None:
        self.kind = kind
        self.name = name = str(name)
        self.valid = tuple(valid)
        self.looked = looked
        close = CloseMatches()(name, self.valid, n=3, cutoff=0.5)
        if close:
            hint = "did you mean " + " or ".join(repr(c) for c in close) + "?"
        else:
            shown = ", ".join(self.valid[:8]) + (", ..." if len(self.valid) > 8 else "")
            hint = f"valid names: {shown}" if self.valid else (empty or f"the robot has no {kind}s")
        where = f"robot '{robot}': " if robot else ""
        message = f"{where}unknown {kind} '{name}'; {hint}" + (f" ({looked})" if looked else "")
        super().__init__(printable(message, None))  # the names are a file's: ``valid`` keeps them exact

    def __str__(self) -> str:  # LookupError would otherwise quote the message
        return str(self.args[0])


class ConfigurationError(KinfkError, ValueError):
    """Joint values of the wrong shape, count or kind."""


class ArgumentError(KinfkError, ValueError):
    """A value handed to kinfk that it cannot use: a xacro argument the file does not declare, a
    robot name that several installed descriptions share, a viewer port out of range or taken."""
