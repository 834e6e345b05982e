"""Findings -> LSP diagnostics: rule code, severity, the range of the element or attribute
(:mod:`.ranges`), the message with its hint and the rule's rationale (the catalogue's, no link)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace
from typing import Any

from lsprotocol import types

from ..catalogue import RULES
from ..errors import Finding, Location, printable
from .ranges import Span, Text, finding_span

SOURCE = "kinfk"
SEVERITIES = {
    "error": types.DiagnosticSeverity.Error,
    "warning": types.DiagnosticSeverity.Warning,
    "info": types.DiagnosticSeverity.Information,
}


def lsp_range(text: Text, span: Span) -> types.Range:
    """The LSP range of ``text[span.start:span.end]``."""
    start, end = text.position(span.start), text.position(span.end)
    return types.Range(types.Position(*start), types.Position(*end))


def message(f: Finding) -> str:
    """What the editor shows: ``element: message; hint``, then the rule's title and rationale."""
    rule = RULES[f.code]
    where = f"{f.location.element}: " if f.location.element else ""
    first = f"{where}{f.message}" + (f"; {f.hint}" if f.hint else "")
    return printable(first, None) + f"\n{rule.title}: {rule.rationale}"


def diagnostic(text: Text, f: Finding) -> types.Diagnostic:
    """One finding as a diagnostic; ``data`` keeps what the code actions need (the finding's line,
    element, message and hint, exact)."""
    data: dict[str, Any] = {
        "line": f.location.line,
        "element": f.location.element,
        "message": f.message,
        "hint": f.hint,
        "blocking": f.blocking,
    }
    return types.Diagnostic(
        range=lsp_range(text, finding_span(text, f)),
        message=message(f),
        severity=SEVERITIES[f.severity],
        code=f.code,
        source=SOURCE,
        data=data,
    )


def finding_of(d: types.Diagnostic, path: str) -> Finding | None:
    """The finding a diagnostic of this server shows (None for another source's)."""
    data = d.data if isinstance(d.data, dict) else None
    if d.source != SOURCE or data is None or not isinstance(d.code, str) or d.code not in RULES:
        return None
    location = Location(path, int(data.get("line", 0)), str(data.get("element", "")))
    severity = RULES[d.code].severity
    return Finding(
        d.code, severity, location, str(data.get("message", "")), str(data.get("hint", "")), bool(data.get("blocking"))
    )


def diagnostics(text: Text, findings: Iterable[Finding], path: str) -> list[types.Diagnostic]:
    """The diagnostics of the findings about the file at ``path`` (those of an included file are
    shown at line 1 of this one, naming the file)."""
    shown = []
    for f in findings:
        if f.location.file.split("#", 1)[0] not in (path, ""):
            f = _here(f, path)
        shown.append(diagnostic(text, f))
    return shown


def _here(f: Finding, path: str) -> Finding:
    return replace(f, message=f"{f.location.file}:{f.location.line}: {f.message}", location=replace(f.location, line=0))
