"""Inline suppression: ``<!-- kinfk: ignore[CODE, ...] -->`` on the line before an element.

A comment ``kinfk: ignore[mass-not-positive, mesh-missing]`` silences those rules' findings that
``kinfk check`` reports at the line of the element right after the comment (other comments and
whitespace may come between); a bare ``kinfk: ignore`` silences every rule there, as a bare
``# noqa`` does in ruff. The element's line is the one the reader reports: libxml2's, the line of
the ``>`` that ends its start tag. Text after ``]`` is free (a reason); a bare ``ignore`` stands
alone, so that ``kinfk: ignore mass-not-positive`` (codes without brackets) is not read as "all".

A ``kinfk:`` comment kinfk cannot read (a misspelt directive, an unknown code) is a
``suppression-invalid`` finding, and a code that silenced nothing a ``suppression-unused`` one;
neither can be silenced by a comment. Comments are found in the bytes the reader parsed (for a
xacro file, xacro's output: xacro drops a comment right before a xacro element such as a macro
call, so put it inside the macro, before the element).
"""

from __future__ import annotations

import bisect
import difflib
import re
from collections.abc import Sequence
from dataclasses import dataclass

from ..catalogue import RULES, finding
from ..errors import Finding, Location

MARKER = b"kinfk:"
SHOWN = 200  # characters of a comment quoted in a finding
# The rules a comment cannot silence, and why (docs/rules.md shows it); --ignore and config can.
NOT_INLINE = {
    "file-unreadable": "the file is not read",
    "file-too-large": "the file is not read",
    "xml-invalid": "the file is not parsed",
    "xml-doctype": "the file is not parsed",
    "xml-declaration": "it is about line 1, where no comment can come first",
    "xacro-error": "the file is not expanded",
    "suppression-invalid": "it is about a kinfk: comment",
    "suppression-unused": "it is about a kinfk: comment",
}
_UNPARSED = frozenset({"file-unreadable", "file-too-large", "xml-invalid", "xml-doctype", "xacro-error"})
# Comments, CDATA sections and processing instructions, leftmost first: a "<!--" inside CDATA is
# CDATA (neither text nor attribute values can hold a '<', so nothing else hides one).
_MARKUP = re.compile(rb"<!--(.*?)-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>", re.DOTALL)
_START_TAG = re.compile(rb"""<[^\s/!?>][^>"']*(?:(?:"[^"]*"|'[^']*')[^>"']*)*>""")  # quotes may hold '>'
_DIRECTIVE = re.compile(r"kinfk:\s*(?P<verb>[\w-]*)(?P<rest>.*)", re.DOTALL)
_CODES = re.compile(r"\[(?P<codes>[^\]]*)\](?:\s.*)?", re.DOTALL)
USAGE = "expected <!-- kinfk: ignore[CODE, ...] -->, or <!-- kinfk: ignore --> for every rule"


@dataclass(frozen=True)
class Suppression:
    """One ``kinfk: ignore`` comment: its line, the line of the element it applies to (0: none
    follows it) and its codes (empty: every rule)."""

    line: int
    target: int
    codes: tuple[str, ...]
    text: str


def apply(findings: Sequence[Finding], data: bytes, file: str) -> list[Finding]:
    """``findings`` of the URDF text ``data`` without those its ``kinfk: ignore`` comments silence,
    plus a finding for each comment that cannot be read or silenced nothing, sorted by line.
    A file the reader could not parse keeps its findings as they are."""
    if MARKER not in data or any(f.code in _UNPARSED for f in findings):
        return list(findings)
    suppressions, invalid = scan(data, file)
    kept: list[Finding] = []
    unused: list[Finding] = []
    used: set[tuple[int, str]] = set()  # (comment line, code or "")
    at: dict[int, list[Suppression]] = {}
    for s in suppressions:
        at.setdefault(s.target, []).append(s)
    for f in findings:
        silenced = False
        if f.code not in NOT_INLINE and f.location.line:
            for s in at.get(f.location.line, ()):
                if not s.codes or f.code in s.codes:
                    used.add((s.line, f.code if s.codes else ""))
                    silenced = True
        if not silenced:
            kept.append(f)
    for s in suppressions:
        idle = [c for c in s.codes if (s.line, c) not in used] if s.codes else ([] if (s.line, "") in used else ["*"])
        if idle:
            unused.append(_unused(s, idle, file))
    return sorted(kept + invalid + unused, key=lambda f: f.location.line)


def scan(data: bytes, file: str) -> tuple[list[Suppression], list[Finding]]:
    """Every ``kinfk:`` comment of ``data``: the suppressions it makes and the findings for those
    kinfk cannot read."""
    newlines = [m.start() for m in re.finditer(rb"\n", data)]

    def line_of(offset: int) -> int:
        return bisect.bisect_left(newlines, offset) + 1

    suppressions: list[Suppression] = []
    invalid: list[Finding] = []
    for match in _MARKUP.finditer(data):
        body = match.group(1)
        if body is None or MARKER not in body:
            continue
        text = body.decode("utf-8", "replace").strip()
        if not text.startswith("kinfk:"):
            continue
        shown = text if len(text) <= SHOWN else text[:SHOWN] + "..."
        line = line_of(match.start())
        where = Location(file, line, "")
        codes, problem = _read(text)
        if problem:
            invalid.append(finding("suppression-invalid", where, f"<!-- {shown} -->: {problem}", USAGE))
        if codes is not None:
            target = _next_element(data, match.end())
            suppressions.append(Suppression(line, line_of(target) if target is not None else 0, codes, shown))
    return suppressions, invalid


def _read(text: str) -> tuple[tuple[str, ...] | None, str]:
    """The codes of one ``kinfk:`` comment (empty: every rule; None: not a suppression) and what is
    wrong with it ("" if nothing)."""
    directive = _DIRECTIVE.fullmatch(text)
    assert directive is not None  # text starts with "kinfk:"
    verb, rest = directive["verb"], directive["rest"].strip()
    if verb != "ignore":
        return None, f"'{verb or rest[:20]}' is not a kinfk directive (kinfk reads 'ignore')"
    if not rest:
        return (), ""
    listed = _CODES.fullmatch(rest)
    if listed is None:
        if not rest.startswith("["):
            return None, f"codes go in brackets: kinfk: ignore[{', '.join(rest.replace(',', ' ').split())}]"
        return None, "the code list has no closing ']'"
    names = [c for c in re.split(r"[\s,]+", listed["codes"]) if c]
    if not names:
        return None, "no code between the brackets"
    unknown = [c for c in names if c not in RULES]
    known = tuple(dict.fromkeys(c for c in names if c in RULES))
    if not unknown:
        return known, ""
    return (known if known else None), "; ".join(unknown_rule(c) for c in unknown)


def unknown_rule(code: str) -> str:
    """``unknown rule 'x'; did you mean 'y'?`` (or where the list of rules is)."""
    close = difflib.get_close_matches(code, list(RULES), n=3, cutoff=0.6)
    hint = "did you mean " + " or ".join(f"'{c}'" for c in close) + "?" if close else "kinfk check --rules lists them"
    shown = code if len(code) <= 60 else code[:60] + "..."
    return f"unknown rule '{shown}'; {hint}"


def _next_element(data: bytes, at: int) -> int | None:
    """Offset of the ``>`` ending the start tag of the element that follows offset ``at``
    (past text, comments, CDATA and processing instructions); None when an end tag comes first."""
    while True:
        at = data.find(b"<", at)
        if at < 0 or data.startswith(b"</", at):
            return None
        markup = _MARKUP.match(data, at)
        if markup is not None:
            at = markup.end()
            continue
        tag = _START_TAG.match(data, at)
        return tag.end() - 1 if tag is not None else None


def _unused(s: Suppression, codes: list[str], file: str) -> Finding:
    where = Location(file, s.line, "")
    if not s.target:
        message = f"<!-- {s.text} --> silences nothing: an end tag follows it, not an element"
        return finding("suppression-unused", where, message, "put it on the line before the element a finding names")
    what = "no finding" if codes == ["*"] else f"no {', '.join(codes)} finding"
    return finding("suppression-unused", where, f"<!-- {s.text} -->: {what} at line {s.target}", "remove what is not needed")
