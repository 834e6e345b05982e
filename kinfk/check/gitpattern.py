"""One line of a ``.gitignore`` file, read as git reads it into :mod:`.globmatch`'s tokens.

Git's meaning (gitignore(5), and git's wildmatch where the page is silent): trailing spaces are
dropped unless escaped (``\\ ``), a line ending in CR loses it, ``#`` starts a comment, ``!``
re-includes, a trailing ``/`` matches folders only, a pattern with a ``/`` before its end is anchored
to its file's folder and one without is matched against the name alone; ``*`` and ``?`` stop at ``/``,
``[...]`` takes ``!`` or ``^``, ranges, ``[:alpha:]`` and friends (ASCII), ``\\`` escapes one byte;
``**`` as a whole segment matches any run of folders (``a/**`` at least one name). Names compare as
bytes, case-sensitively. ``**`` next to other characters is ``*``, as gitignore(5) says (git's code
reads an anchored ``a**/b`` as ``a*/**/b`` or ``ab``: kinfk does not copy that). A line git never
matches (an unclosed ``[``, a trailing ``\\``, an unknown class) is dropped, and so is one over
:data:`MAX_PATTERN_BYTES` or with more than :data:`MAX_WILDCARDS` wildcards: dropping a pattern
only ever leaves more files to check.

Translated to one regular expression, ``*a*a*a*a*a*a*b`` against a name of 100 ``a`` runs for a
minute (backtracking); :class:`~.globmatch.Matcher` reads a path once instead. Names and patterns
are latin-1 ``str`` here, one character a byte. Matching a name costs at most ``work`` steps of
about a microsecond (times the path's length in names for a pattern with ``**``,
:attr:`Pattern.spans`), and reading the line ``read_work``: the walk charges both to its budget.
"""

from __future__ import annotations

from dataclasses import dataclass

from .globmatch import Matcher, Token, Wild

MAX_PATTERN_BYTES = 4096  # PATH_MAX: a longer pattern names no path
MAX_WILDCARDS = 64  # '*', '?' and '[...]' in one pattern
NAME_CHARS = 256  # a name is at most 255 bytes (NAME_MAX), and a '/' joins it to the next
_CLASSES = {  # wildmatch's [:name:] classes, ASCII as in git's C locale
    "alnum": "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz",
    "alpha": "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz",
    "blank": " \t",
    "cntrl": "".join(map(chr, [*range(32), 127])),
    "digit": "0123456789",
    "graph": "".join(map(chr, range(33, 127))),
    "lower": "abcdefghijklmnopqrstuvwxyz",
    "print": "".join(map(chr, range(32, 127))),
    "punct": "".join(chr(c) for c in range(33, 127) if not chr(c).isalnum()),
    "space": " \t\n\v\f\r",
    "upper": "ABCDEFGHIJKLMNOPQRSTUVWXYZ",
    "xdigit": "0123456789ABCDEFabcdef",
}
_BYTES = frozenset(map(chr, range(256)))
# '\\/': a '/' between segments, but after '**' one that takes a name (told apart by identity)
_ESCAPED_SLASH = frozenset("/")


class _NeverMatchesError(ValueError):
    """A line git's wildmatch never matches."""


@dataclass(frozen=True)
class Pattern:
    """One gitignore line. ``glob`` matches a name (not ``anchored``), or the names below ``base``
    (the rule file's folder below the work tree's top, as segments) joined by ``/``; ``names`` is
    how many an anchored pattern without ``**`` takes (0 otherwise)."""

    base: tuple[str, ...]
    glob: Matcher
    names: int
    anchored: bool
    negated: bool
    folders_only: bool
    spans: bool  # whether the pattern holds '**', so its cost grows with the path's length
    work: int  # steps one match costs at most (times the path's length in names if spans)
    read_work: int  # steps reading the line cost

    def matches(self, rel: tuple[str, ...], is_dir: bool) -> bool:
        """Whether the pattern matches ``rel``, a path below ``base`` given as latin-1 segments from
        the work tree's top (``is_dir``: a folder, not a link to one)."""
        if self.folders_only and not is_dir:
            return False
        if not self.anchored:
            return self.glob.match(rel[-1])
        names = rel[len(self.base) :]
        if self.names and len(names) != self.names:  # no token but '**' takes a '/'
            return False
        return self.glob.match("/".join(names))


def parse(line: bytes, base: tuple[str, ...]) -> Pattern | None:
    """The pattern of one rule-file line (its newline removed) in the folder ``base``; None for a
    blank line, a comment, or a line dropped (see the module's docstring)."""
    line = line.removesuffix(b"\r").split(b"\0", 1)[0]  # git reads a line as a C string
    if not line or line.startswith(b"#") or len(line) > MAX_PATTERN_BYTES:
        return None
    text = _trim_trailing_spaces(line.decode("latin-1"))
    negated = text.startswith("!")
    folders_only = text.endswith("/")
    text = text[negated : len(text) - folders_only]
    anchored = "/" in text
    if not text or sum(map(text.count, "*?[")) > MAX_WILDCARDS:
        return None
    try:
        tokens = _tokens(text.removeprefix("/") if anchored else text)
    except _NeverMatchesError:
        return None
    row, names, spans = _segments(tokens) if anchored else (tokens, 0, False)
    glob = Matcher(row)
    return Pattern(
        base,
        glob,
        names,
        anchored,
        negated,
        folders_only,
        spans,
        work=glob.cost(NAME_CHARS * max(names, 1)),
        read_work=20 + len(text) // 2 + 2 * len(row) + sum(len(t) for t in row if isinstance(t, frozenset)) // 6,
    )


def _segments(tokens: list[Token]) -> tuple[list[Token], int, bool]:
    """An anchored pattern's tokens with its ``**`` segments as runs: ``**/`` any folders (none
    included), ``**`` at the end or before ``\\/`` at least one name; how many names the pattern
    takes (0 with ``**``), and whether it holds ``**``."""
    parts: list[list[Token]] = [[]]
    escaped: list[bool] = []  # whether the '/' after each part was written '\\/'
    for token in tokens:
        if token == "/" or token is _ESCAPED_SLASH:
            parts.append([])
            escaped.append(token is _ESCAPED_SLASH)
        else:
            parts[-1].append(token)
    row: list[Token] = []
    spans = False
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if len(part) >= 2 and all(t is Wild.STAR for t in part):  # '**', '***'...: a whole segment
            spans = True
            row += [Wild.DOUBLE_STAR] if last else [Wild.DOUBLE_STAR, "/"] if escaped[i] else [Wild.FOLDERS]
        else:
            row += part if last else [*part, "/"]
    return row, 0 if spans else len(parts), spans


def _trim_trailing_spaces(line: str) -> str:
    """``line`` without its trailing spaces, an escaped one kept, as git trims a line."""
    if not line.endswith(" "):
        return line
    last_space, i = -1, 0
    while i < len(line):
        if line[i] == " ":
            last_space = i if last_space < 0 else last_space
        else:
            last_space = -1
            if line[i] == "\\":  # the next byte is kept, whatever it is
                i += 1
                if i == len(line):
                    return line
        i += 1
    return line if last_space < 0 else line[:last_space]


def _tokens(pattern: str) -> list[Token]:
    """``pattern`` as tokens: a byte (``/`` included), :data:`_ESCAPED_SLASH`, ``*`` as
    :data:`Wild.STAR` (``**`` two of them), ``?`` as :data:`Wild.ONE`, ``[...]`` a set of bytes."""
    if not any(c in pattern for c in "\\?["):
        return [Wild.STAR if c == "*" else c for c in pattern]
    tokens: list[Token] = []
    i = 0
    while i < len(pattern):
        c = pattern[i]
        if c == "\\":  # the next byte is itself
            if i + 1 == len(pattern):
                raise _NeverMatchesError("trailing backslash")
            i += 1
            tokens.append(_ESCAPED_SLASH if pattern[i] == "/" else pattern[i])
        elif c == "[":
            members, i = _bracket(pattern, i + 1)
            tokens.append(members)
            continue
        else:
            tokens.append(Wild.STAR if c == "*" else Wild.ONE if c == "?" else c)
        i += 1
    return tokens


def _bracket(p: str, i: int) -> tuple[frozenset[str], int]:
    """The bytes a ``[...]`` takes (``p[i]`` follows its ``[``) and the index after its ``]``,
    read the way git's wildmatch reads one: a ``]`` first is itself, a ``-`` after a byte makes a
    range (``z-a`` none), ``[:name:]`` a class, ``\\`` escapes; never ``/``."""
    negated = p[i : i + 1] in ("!", "^")
    i += negated
    members: set[str] = set()
    prev = ""  # the byte a '-' would start a range from; none after a range or a class
    while True:
        if i >= len(p):
            raise _NeverMatchesError("unclosed [")
        c = p[i]
        if c == "\\":
            i += 1
            if i >= len(p):
                raise _NeverMatchesError("trailing backslash")
            c = p[i]
            members.add(c)
        elif c == "-" and prev and p[i + 1 : i + 2] not in ("", "]"):
            i += 1
            if p[i] == "\\":
                i += 1
                if i >= len(p):
                    raise _NeverMatchesError("trailing backslash")
            members.update(map(chr, range(ord(prev), ord(p[i]) + 1)))
            c = ""
        elif c == "[" and p[i + 1 : i + 2] == ":":
            close = p.find("]", i + 2)
            if close < 0:
                raise _NeverMatchesError("unclosed [")
            if close - (i + 2) >= 1 and p[close - 1] == ":":
                if p[i + 2 : close - 1] not in _CLASSES:
                    raise _NeverMatchesError("unknown [:class:]")
                members.update(_CLASSES[p[i + 2 : close - 1]])
                c, i = "", close
            else:
                members.add(c)  # no ':]' ends it: a plain '[', and the ':' is read next
        else:
            members.add(c)
        prev = c
        i += 1
        if p[i : i + 1] == "]":
            chosen = (_BYTES - members) if negated else frozenset(members)
            return chosen - {"/"}, i + 1
