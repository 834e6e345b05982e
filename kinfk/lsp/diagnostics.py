"""Findings -> LSP diagnostics: rule code, severity, the range of the element or attribute
(:mod:`.ranges`), the message with its hint, its macro calls and the rule's rationale (the
catalogue's, no link).

A finding of a xacro buffer that xacro wrote from another file (a macro of an included file) is
shown at the buffer's macro call that made it, when one is in the buffer (the outermost call of
its first chain), else at the top of the buffer; either way its message names the file and line,
and its related information points there.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import replace
from typing import Any

from lsprotocol import types
from pygls.uris import from_fs_path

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


def message(f: Finding, where: str = "") -> str:
    """What the editor shows: ``[file:line: ]element: message; hint (calls)``, then the rule's
    title and rationale."""
    rule = RULES[f.code]
    element = f"{f.location.element}: " if f.location.element else ""
    first = f"{where}{element}{f.message}" + (f"; {f.hint}" if f.hint else "")
    return printable(first, None) + f.location.called() + f"\n{rule.title}: {rule.rationale}"


def diagnostic(text: Text, f: Finding, path: str) -> types.Diagnostic:
    """One finding about the buffer of the file ``path`` as a diagnostic; ``data`` keeps what the
    code actions need (the line shown, the element, message and hint as found, and ``elsewhere``:
    the finding is about another file)."""
    if same_file(f.location.file, path):
        shown, where, related = f, "", None
    else:
        line = next((chain[0].line for chain in f.location.calls if chain and same_file(chain[0].file, path)), 0)
        shown = replace(f, location=Location(path, line, ""))
        where = f"{f.location.file}:{f.location.line}: " if f.location.line else f"{f.location.file}: "
        target = types.Location(
            uri=from_fs_path(os.path.abspath(f.location.file)) or f.location.file,
            range=types.Range(types.Position(max(f.location.line - 1, 0), 0), types.Position(max(f.location.line - 1, 0), 0)),
        )
        related = [types.DiagnosticRelatedInformation(location=target, message=printable(f.message, None))]
    data: dict[str, Any] = {
        "line": shown.location.line,
        "element": shown.location.element,
        "message": f.message,
        "hint": f.hint,
        "blocking": f.blocking,
        "elsewhere": related is not None,
    }
    return types.Diagnostic(
        range=lsp_range(text, finding_span(text, shown)),
        message=message(f, where),
        severity=SEVERITIES[f.severity],
        code=f.code,
        source=SOURCE,
        data=data,
        related_information=related,
    )


def same_file(label: str, path: str) -> bool:
    """Whether a finding's file (``PATH#expanded`` for xacro's output) is the file at ``path``."""
    name = label.split("#", 1)[0]
    return name == path or os.path.abspath(name) == os.path.abspath(path)


def finding_of(d: types.Diagnostic, path: str) -> Finding | None:
    """The finding a diagnostic of this server shows, at the line it is shown (None for another
    source's, or for one about another file: its fixes belong there)."""
    data = d.data if isinstance(d.data, dict) else None
    if d.source != SOURCE or data is None or not isinstance(d.code, str) or d.code not in RULES or data.get("elsewhere"):
        return None
    location = Location(path, int(data.get("line", 0)), str(data.get("element", "")))
    severity = RULES[d.code].severity
    return Finding(
        d.code, severity, location, str(data.get("message", "")), str(data.get("hint", "")), bool(data.get("blocking"))
    )


def diagnostics(text: Text, findings: Iterable[Finding], path: str) -> list[types.Diagnostic]:
    """The diagnostics of a buffer's findings (the buffer of the file ``path``)."""
    return [diagnostic(text, f, path) for f in findings]
