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
class Location:
    """Where something is in a robot description: file, 1-based line (0 if unknown), element."""

    file: str
    line: int
    element: str

    def __str__(self) -> str:
        where = f"{printable(self.file)}:{self.line}" if self.line else printable(self.file)
        return f"{where}: {printable(self.element)}" if self.element else where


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
        return f"{text}; {printable(self.hint)}" if self.hint else text


_CONTROL = re.compile(r"[\x00-\x1f\x7f\u2028\u2029]")
MAX_SHOWN = 2000  # characters of a message shown: a file's text can hold a megabyte "name"


def printable(text: str, limit: int = MAX_SHOWN) -> str:
    """``text`` safe on one line of a log: control characters (a newline in a name could forge a
    finding line) written as escapes, and no more than ``limit`` characters of it."""
    shown = _CONTROL.sub(lambda m: repr(m.group())[1:-1], text[: limit + 1])
    return shown[:limit] + f"...({len(text) - limit} more characters)" if len(text) > limit else shown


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
        import difflib  # only when a name is wrong

        close = difflib.get_close_matches(name, self.valid, n=3, cutoff=0.5)
        if close:
            hint = "did you mean " + " or ".join(repr(c) for c in close) + "?"
        else:
            shown = ", ".join(self.valid[:8]) + (", ..." if len(self.valid) > 8 else "")
            hint = f"valid names: {shown}" if self.valid else (empty or f"the robot has no {kind}s")
        where = f"robot '{robot}': " if robot else ""
        super().__init__(f"{where}unknown {kind} '{name}'; {hint}" + (f" ({looked})" if looked else ""))

    def __str__(self) -> str:  # LookupError would otherwise quote the message
        return str(self.args[0])


class ConfigurationError(KinfkError, ValueError):
    """Joint values of the wrong shape, count or kind."""


class ArgumentError(KinfkError, ValueError):
    """A value handed to kinfk that it cannot use: a xacro argument the file does not declare, a
    robot name that several installed descriptions share, a viewer port out of range or taken."""
