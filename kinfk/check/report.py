"""Findings -> text for people and machines: plain lines, JSON, GitHub annotations, SARIF 2.1.

A finding on a xacro file is at the source line that wrote it (:mod:`kinfk.urdf.xacro.located`);
every format names the macro calls that instantiated it, and JSON and SARIF also its line in the
expanded URDF (``kinfk expand``'s output)."""

from __future__ import annotations

import json
import os
import urllib.parse
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

from ..catalogue import RULES
from ..errors import Call, Finding, printable

FORMATS = ("text", "json", "github", "sarif")
_SARIF_LEVEL = {"error": "error", "warning": "warning", "info": "note"}
_GITHUB_LEVEL = {"error": "error", "warning": "warning", "info": "notice"}


def line(f: Finding) -> str:
    """``file:line: severity CODE element: message; hint`` (then the macro calls, for xacro:
    `` (xacro:seg at arm.urdf.xacro:15, n=1; ...)``)."""
    where = f"{printable(f.location.file)}:{f.location.line}" if f.location.line else printable(f.location.file)
    element = f" {printable(f.location.element)}:" if f.location.element else ""
    hint = f"; {printable(f.hint)}" if f.hint else ""
    return f"{where}: {f.severity} {f.code}{element} {printable(f.message)}{hint}{f.location.called()}"


def _call(call: Call) -> dict[str, object]:
    return {"macro": call.macro, "file": call.file, "line": call.line, "args": call.args}


def as_dict(f: Finding) -> dict[str, object]:
    """One finding as JSON; one of a xacro file also has ``calls`` (each chain of macro calls that
    instantiated it, outermost first), ``more_calls`` and ``expanded_line``."""
    more: dict[str, object] = {}
    if f.location.expanded:
        more = {
            "calls": [[_call(c) for c in chain] for chain in f.location.calls],
            "more_calls": f.location.more_calls,
            "expanded_line": f.location.expanded,
        }
    return {
        "file": f.location.file,
        "line": f.location.line,
        "severity": f.severity,
        "code": f.code,
        "element": f.location.element,
        "message": f.message,
        "hint": f.hint,
        "blocking": f.blocking,
    } | more


def render(findings: Sequence[Finding], fmt: str, version: str) -> str:
    """All findings in format ``fmt`` (one of :data:`FORMATS`), ending with a newline if not empty."""
    if fmt == "text":
        return "".join(line(f) + "\n" for f in findings)
    if fmt == "json":
        return json.dumps([as_dict(f) for f in findings], indent=2) + "\n"
    if fmt == "github":
        return "".join(_github(f) + "\n" for f in findings)
    assert fmt == "sarif", fmt
    return json.dumps(sarif(findings, version), indent=2) + "\n"


def summary(files: int, findings: Sequence[Finding]) -> str:
    """``kinfk check: 3 files, 1 error, 2 warnings, 0 infos``."""
    counts = Counter(f.severity for f in findings)
    parts = [f"{counts[s]} {s}{'' if counts[s] == 1 else 's'}" for s in ("error", "warning", "info")]
    return f"kinfk check: {files} file{'' if files == 1 else 's'}, " + ", ".join(parts)


def _github(f: Finding) -> str:
    # Workflow commands escape %, CR and LF in the message, and also : and , in properties; before
    # that, printable (as for the text lines) writes the control, bidi and invisible characters that
    # GitHub's log would pass to the page (ESC colours it) as escapes.
    def escape(text: str, prop: bool = False) -> str:
        text = printable(text).replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
        return text.replace(":", "%3A").replace(",", "%2C") if prop else text

    props = f"file={escape(f.location.file, True)}"
    if f.location.line:
        props += f",line={f.location.line}"
    props += f",title={escape(f.code, True)}"
    element = f"{escape(f.location.element)}: " if f.location.element else ""
    hint = f"; {escape(f.hint)}" if f.hint else ""
    return f"::{_GITHUB_LEVEL[f.severity]} {props}::{element}{escape(f.message)}{hint}{escape(f.location.called())}"


def sarif(findings: Sequence[Finding], version: str) -> dict[str, object]:
    """A SARIF 2.1.0 log with one run: the catalogue as rules, each finding as a result."""
    used = sorted({f.code for f in findings})
    rules = [
        {
            "id": code,
            "shortDescription": {"text": RULES[code].title},
            "fullDescription": {"text": RULES[code].rationale},
            "defaultConfiguration": {"level": _SARIF_LEVEL[RULES[code].severity]},
        }
        for code in used
    ]
    results = []
    for f in findings:
        physical: dict[str, object] = {"artifactLocation": {"uri": _uri(f.location.file)}}
        if f.location.line:
            physical["region"] = {"startLine": f.location.line}
        element = f"{f.location.element}: " if f.location.element else ""
        result: dict[str, object] = {
            "ruleId": f.code,
            "ruleIndex": used.index(f.code),
            "level": _SARIF_LEVEL[f.severity],
            "message": {"text": element + f.message + (f"; {f.hint}" if f.hint else "") + f.location.called()},
            "locations": [{"physicalLocation": physical}],
        }
        if f.location.expanded:
            result |= _sarif_calls(f)
        results.append(result)
    driver = {"name": "kinfk", "version": version, "informationUri": "https://pypi.org/project/kinfk/", "rules": rules}
    return {
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{"tool": {"driver": driver}, "results": results}],
    }


def _sarif_calls(f: Finding) -> dict[str, object]:
    """A xacro finding's macro calls as related locations (one per call, innermost call of each
    chain first) and its expanded line as a property."""
    related: list[dict[str, object]] = []
    for chain in f.location.calls:
        for call in reversed(chain):
            physical: dict[str, object] = {"artifactLocation": {"uri": _uri(call.file)}}
            if call.line:
                physical["region"] = {"startLine": call.line}
            text = f"xacro:{call.macro} called here" + (f" ({call.args})" if call.args else "")
            related.append({"id": len(related), "physicalLocation": physical, "message": {"text": text}})
    extra: dict[str, object] = {"properties": {"expandedLine": f.location.expanded}}
    return extra | ({"relatedLocations": related} if related else {})


def _uri(path: str) -> str:
    """A percent-encoded URI; a relative path stays relative (code scanning resolves it against the checkout)."""
    if os.path.isabs(path):
        return Path(path).as_uri()
    return urllib.parse.quote(os.fsencode(path.replace(os.sep, "/")))  # a non-UTF-8 name: its bytes, %-encoded
