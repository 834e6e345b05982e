"""Inline suppression: ``<!-- kinfk: ignore[CODE, ...] -->`` on the line before an element.

A comment ``kinfk: ignore[mass-not-positive, mesh-missing]`` silences those rules' findings that
``kinfk check`` reports at the line of the element right after the comment (other comments and
whitespace may come between); a bare ``kinfk: ignore`` silences every rule there, as a bare
``# noqa`` does in ruff, but for what no comment can silence: a finding that blocks loading, one
that means the file was not checked, and the rules :data:`kinfk.catalogue.NOT_INLINE` lists (a
comment in a pull request must not pass a file ``kinfk.load`` refuses). The element's line is the one the reader reports: libxml2's, the line of
the ``>`` that ends its start tag. Text after ``]`` is free (a reason); a bare ``ignore`` stands
alone, so that ``kinfk: ignore mass-not-positive`` (codes without brackets) is not read as "all".

A ``kinfk:`` comment kinfk cannot read (a misspelt directive, an unknown code) is a
``suppression-invalid`` finding, and a code that silenced nothing a ``suppression-unused`` one;
neither can be silenced by a comment; so is a code that no comment can silence. Comments are found
in the bytes the reader parsed; for a xacro file, in the xacro source files, since its findings
are at the source lines that wrote them (:func:`apply_sources`): a comment before an element of a
macro body silences what every call of the macro makes of it.
``apply(..., inline=False)`` (``kinfk check --no-inline``) reads no comment at all.

Time is linear in the file: each stretch between a comment and the element after it is read once,
however many comments are stacked there.
"""

from __future__ import annotations

import bisect
import dataclasses
import difflib
import re
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

from ..catalogue import BLOCKS_LOADING, NOT_INLINE, RULES, finding, inline_silenceable
from ..errors import Finding, Location

MARKER = b"kinfk:"
SHOWN = 200  # characters of a comment quoted in a finding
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


def apply(
    findings: Sequence[Finding],
    data: bytes,
    file: str,
    *,
    inline: bool = True,
    calls: bool = False,
    made: Collection[int] | None = None,
) -> list[Finding]:
    """``findings`` of the URDF text ``data`` without those its ``kinfk: ignore`` comments silence,
    plus a finding for each comment that cannot be read or silenced nothing, sorted by line.

    Args:
        findings: the file's findings, sorted by line.
        data: the text the reader parsed.
        file: the name findings carry.
        inline: False reads no comment: ``findings`` as they are (``kinfk check --no-inline``).
        calls: ``findings`` are a xacro file's, in several files: a comment applies to those at its
            element in ``file``, and a comment before a macro call in ``file`` to what that call
            made (the finding keeps the calls no comment silenced).
        made: the lines of ``file`` whose element (or macro call) the expansion made: a comment
            before another (in a macro this robot does not call) is not said to be unused.

    Returns:
        the findings kept; a file the reader could not parse keeps its findings as they are, and
        no comment silences a finding :func:`kinfk.catalogue.inline_silenceable` refuses.
    """
    if not inline or MARKER not in data or any(RULES[f.code].unchecked for f in findings):
        return list(findings)
    suppressions, invalid = scan(data, file)
    bare = {s.target for s in suppressions if not s.codes}
    named = {(s.target, code) for s in suppressions for code in s.codes}
    hit: set[tuple[int, str]] = set()  # (line, code) of the findings comments silenced
    held: dict[int, dict[str, str]] = {}  # line -> code a comment names there but cannot silence -> why
    kept: list[Finding] = []
    for f in findings:
        line = f.location.line
        here = not calls or f.location.file == file
        if here and line and (line in bare or (line, f.code) in named):
            if inline_silenceable(f):
                hit.add((line, f.code))
                continue
            held.setdefault(line, {})[f.code] = NOT_INLINE.get(f.code) or BLOCKS_LOADING
        if calls and f.location.calls:
            left = _uncalled(f, file, bare, named, hit, held)
            if left is None:
                continue
            f = left
        kept.append(f)
    hit_lines = {line for line, _ in hit}
    unused: list[Finding] = []
    for s in suppressions:
        if made is not None and s.target and s.target not in made:
            continue
        if s.codes:
            idle = [c for c in s.codes if (s.target, c) not in hit]
        else:
            idle = [] if s.target in hit_lines else ["*"]
        if idle:
            unused.append(_unused(s, idle, file, held))
    return sorted(kept + invalid + unused, key=lambda f: f.location.line)


def _uncalled(
    f: Finding, file: str, bare: set[int], named: set[tuple[int, str]], hit: set[tuple[int, str]], held: dict[int, dict[str, str]]
) -> Finding | None:
    """``f`` without the macro call chains that pass a call in ``file`` a comment silences ``f``'s
    rule at; None when that leaves none."""
    silenceable = inline_silenceable(f)
    left = []
    for chain in f.location.calls:
        sites = [c.line for c in chain if c.file == file and (c.line in bare or (c.line, f.code) in named)]
        for site in sites:
            if silenceable:
                hit.add((site, f.code))
            else:
                held.setdefault(site, {})[f.code] = NOT_INLINE.get(f.code) or BLOCKS_LOADING
        if not sites or not silenceable:
            left.append(chain)
    if len(left) == len(f.location.calls):
        return f
    if not left and not f.location.more_calls:
        return None
    return dataclasses.replace(f, location=dataclasses.replace(f.location, calls=tuple(left)))


def apply_sources(
    findings: Sequence[Finding],
    texts: Mapping[str, bytes],
    *,
    inline: bool = True,
    made: Mapping[str, Collection[int]] | None = None,
) -> list[Finding]:
    """:func:`apply` for findings in several files (a xacro file's, at their source): each file of
    ``texts`` (name -> bytes, those holding a ``kinfk:`` comment) silences what is at its lines,
    and ``made`` (file -> lines) says which of its elements and macro calls the expansion made
    (None: every one)."""
    if not inline or any(RULES[f.code].unchecked for f in findings):
        return list(findings)
    kept = list(findings)
    for file, text in texts.items():
        kept = apply(kept, text, file, calls=True, made=None if made is None else made.get(file, ()))
    return kept


def scan(data: bytes, file: str) -> tuple[list[Suppression], list[Finding]]:
    """Every ``kinfk:`` comment of ``data``: the suppressions it makes and the findings for those
    kinfk cannot read."""
    newlines = [m.start() for m in re.finditer(rb"\n", data)]

    def line_of(offset: int) -> int:
        return bisect.bisect_left(newlines, offset) + 1

    read: list[tuple[int, int, str, tuple[str, ...]]] = []  # (start, end, quoted text, codes)
    invalid: list[Finding] = []
    for match in _MARKUP.finditer(data):
        body = match.group(1)
        if body is None or MARKER not in body:
            continue
        text = body.decode("utf-8", "replace").strip()
        if not text.startswith("kinfk:"):
            continue
        shown = text if len(text) <= SHOWN else text[:SHOWN] + "..."
        codes, problem = _read(text)
        if problem:
            invalid.append(
                finding("suppression-invalid", Location(file, line_of(match.start()), ""), f"<!-- {shown} -->: {problem}", USAGE)
            )
        if codes is not None:
            read.append((match.start(), match.end(), shown, codes))
    # Last comment first, so that the one before it stops where it starts and takes its element:
    # a stack of N comments is read once, not N times.
    targets: dict[int, int | None] = {}
    for start, end, _, _ in reversed(read):
        targets[start] = _next_element(data, end, targets)
    suppressions = []
    for start, _, shown, codes in read:
        target = targets[start]
        suppressions.append(Suppression(line_of(start), line_of(target) if target is not None else 0, codes, shown))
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
    problems = [
        unknown_rule(c) if c not in RULES else f"no comment silences '{c}': {NOT_INLINE[c]}"
        for c in names
        if c not in RULES or c in NOT_INLINE
    ]
    known = tuple(dict.fromkeys(c for c in names if c in RULES and c not in NOT_INLINE))
    if not problems:
        return known, ""
    return (known if known else None), "; ".join(problems)


def unknown_rule(code: str) -> str:
    """``unknown rule 'x'; did you mean 'y'?`` (or where the list of rules is)."""
    close = difflib.get_close_matches(code, list(RULES), n=3, cutoff=0.6)
    hint = "did you mean " + " or ".join(f"'{c}'" for c in close) + "?" if close else "kinfk check --rules lists them"
    shown = code if len(code) <= 60 else code[:60] + "..."
    return f"unknown rule '{shown}'; {hint}"


def _next_element(data: bytes, at: int, known: dict[int, int | None]) -> int | None:
    """Offset of the ``>`` ending the start tag of the element that follows offset ``at``
    (past text, comments, CDATA and processing instructions); None when an end tag comes first.
    ``known``: offsets of comments met on the way -> what this gave for them."""
    while True:
        at = data.find(b"<", at)
        if at < 0 or data.startswith(b"</", at):
            return None
        if at in known:
            return known[at]
        markup = _MARKUP.match(data, at)
        if markup is not None:
            at = markup.end()
            continue
        tag = _START_TAG.match(data, at)
        return tag.end() - 1 if tag is not None else None


def _unused(s: Suppression, codes: list[str], file: str, held: dict[int, dict[str, str]]) -> Finding:
    where = Location(file, s.line, "")
    if not s.target:
        message = f"<!-- {s.text} --> silences nothing: an end tag follows it, not an element"
        return finding("suppression-unused", where, message, "put it on the line before the element a finding names")
    there = held.get(s.target, {})
    kept = sorted((code, why) for code, why in there.items() if codes == ["*"] or code in codes)
    if kept:
        said = "; ".join(f"{code}: {why}" for code, why in kept)
        message = f"<!-- {s.text} -->: no comment silences the finding at line {s.target} ({said})"
        return finding("suppression-unused", where, message, "fix what the finding names; it is always reported")
    what = "no finding" if codes == ["*"] else f"no {', '.join(codes)} finding"
    return finding("suppression-unused", where, f"<!-- {s.text} -->: {what} at line {s.target}", "remove what is not needed")
