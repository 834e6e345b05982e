"""One line of a ``.gitignore`` file, read as git reads it and matched without backtracking.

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
minute (backtracking). Here a name is split at ``/``, a segment's glob is fixed-length pieces
between its ``*``, and each piece is placed where it first fits (the earliest is always right for a
fixed-length piece); runs of segments between ``**`` are placed the same way. Matching a name costs
at most ``work`` steps of about a microsecond (times the path's length for a pattern with ``**``,
:attr:`Pattern.spans`), and reading the line ``read_work``: the walk charges both to its budget.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

MAX_PATTERN_BYTES = 4096  # PATH_MAX: a longer pattern names no path
MAX_WILDCARDS = 64  # '*', '?' and '[...]' in one pattern
COMPILE_WORK = 50  # steps to compile a piece's regular expression, and 10 more a byte it takes
_CLASSES = {  # wildmatch's [:name:] classes, ASCII as in git's C locale
    b"alnum": b"0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz",
    b"alpha": b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz",
    b"blank": b" \t",
    b"cntrl": bytes([*range(32), 127]),
    b"digit": b"0123456789",
    b"graph": bytes(range(33, 127)),
    b"lower": b"abcdefghijklmnopqrstuvwxyz",
    b"print": bytes(range(32, 127)),
    b"punct": bytes(c for c in range(33, 127) if not chr(c).isalnum()),
    b"space": b" \t\n\v\f\r",
    b"upper": b"ABCDEFGHIJKLMNOPQRSTUVWXYZ",
    b"xdigit": b"0123456789ABCDEFabcdef",
}
_SLASH, _STAR, _ESCAPED_SLASH = ord("/"), -1, -2  # a token: a byte, those, or the set '?' or [...] takes
_ANY = frozenset(range(256)) - {_SLASH}
_Token = int | frozenset[int]


class _NeverMatchesError(ValueError):
    """A line git's wildmatch never matches."""


class _Piece:
    """A fixed-length run of tokens: literal bytes, or a regular expression of one atom a byte."""

    __slots__ = ("literal", "regex", "size")

    def __init__(self, tokens: list[_Token]) -> None:
        self.size = len(tokens)
        literal = all(isinstance(t, int) for t in tokens)
        self.literal = bytes(t for t in tokens if isinstance(t, int)) if literal else None
        self.regex = None if literal else re.compile(b"".join(map(_atom, tokens)))

    def at(self, name: bytes, pos: int) -> bool:
        """Whether the piece matches ``name[pos:pos + size]``."""
        if self.regex is None:
            return name.startswith(self.literal or b"", pos)
        return self.regex.match(name, pos) is not None

    def find(self, name: bytes, pos: int, end: int) -> int:
        """Where the piece first fits wholly in ``name[pos:end]``, or -1."""
        if self.regex is None:
            return name.find(self.literal or b"", pos, end)
        found = self.regex.search(name, pos, end)
        return -1 if found is None else found.start()

    def search_work(self) -> int:
        """What :meth:`find` costs at most over a 255-byte name (a regular expression tries each
        position for each byte of the piece)."""
        return 1 + self.size // 16 if self.regex is None else 1 + 4 * self.size


def _atom(token: _Token) -> bytes:
    """A regular expression taking one byte: ``token``, or one of the set (written the shorter way:
    the bytes taken, or ``[^...]`` the bytes not taken)."""
    if isinstance(token, int):
        return re.escape(bytes([token]))
    if not token:
        return b"(?!)"
    taken = len(token) <= 128
    ranges: list[list[int]] = []
    for byte in sorted(token if taken else frozenset(range(256)) - token):
        if ranges and ranges[-1][1] == byte - 1:
            ranges[-1][1] = byte
        else:
            ranges.append([byte, byte])
    listed = b"".join(b"\\x%02x" % low if low == high else b"\\x%02x-\\x%02x" % (low, high) for low, high in ranges)
    return b"[" + (b"" if taken else b"^") + listed + b"]"


class _Glob:
    """A segment's glob (no ``/``): fixed-length pieces with a ``*`` between each two."""

    __slots__ = ("fixed", "pieces", "work")

    def __init__(self, tokens: list[_Token]) -> None:
        runs: list[list[_Token]] = [[]]
        for token in tokens:
            if token == _STAR:
                runs.append([])
            else:
                runs[-1].append(token)
        self.pieces = tuple(_Piece(run) for run in runs)
        self.fixed = sum(p.size for p in self.pieces)
        self.work = 2 + sum(p.search_work() for p in self.pieces[1:-1])

    def match(self, name: bytes) -> bool:
        """Whether the glob matches all of ``name``, one folder or file name."""
        first, last = self.pieces[0], self.pieces[-1]
        if len(self.pieces) == 1:
            return len(name) == first.size and first.at(name, 0)
        end = len(name) - last.size
        if len(name) < self.fixed or not first.at(name, 0) or not last.at(name, end):
            return False
        pos = first.size
        for piece in self.pieces[1:-1]:  # earliest fit: a later one leaves the rest less room
            found = piece.find(name, pos, end)
            if found < 0:
                return False
            pos = found + piece.size
        return True


@dataclass(frozen=True)
class Pattern:
    """One gitignore line. ``blocks`` are the runs of segment globs around ``**`` segments and
    ``gaps`` the fewest names each ``**`` takes: ``a/**/b/c`` is ``((a,), (b, c))`` and ``(0,)``,
    ``**/a`` is ``((), (a,))`` and ``(0,)``, ``a/**`` is ``((a,), ())`` and ``(1,)`` (a trailing
    ``**`` takes a name, and so does one before an escaped ``\\/``); a name-only pattern is one
    block of one glob. ``base`` is the rule file's folder below the work tree's top, as segments."""

    base: tuple[bytes, ...]
    blocks: tuple[tuple[_Glob, ...], ...]
    gaps: tuple[int, ...]
    anchored: bool
    negated: bool
    folders_only: bool
    work: int  # steps one match costs at most (times the path's length if spans)
    read_work: int  # steps reading the line cost

    @property
    def spans(self) -> bool:
        """Whether the pattern holds ``**``, so its cost grows with the path's length."""
        return bool(self.gaps)

    def matches(self, rel: tuple[bytes, ...], is_dir: bool) -> bool:
        """Whether the pattern matches ``rel``, a path below ``base`` given as segments from the
        work tree's top (``is_dir``: a folder, not a link to one)."""
        if self.folders_only and not is_dir:
            return False
        if not self.anchored:
            return self.blocks[0][0].match(rel[-1])
        names, blocks = rel[len(self.base) :], self.blocks
        if not self.gaps:
            return len(names) == len(blocks[0]) and _block_at(blocks[0], names, 0)
        first, last = blocks[0], blocks[-1]
        end = len(names) - len(last)
        if end < len(first) + sum(map(len, blocks[1:-1])) + sum(self.gaps):
            return False
        if not _block_at(first, names, 0) or not _block_at(last, names, end):
            return False
        pos = len(first)
        for gap, block in zip(self.gaps[:-1], blocks[1:-1], strict=True):  # earliest fit, as for a glob's pieces
            pos += gap
            while pos + len(block) <= end and not _block_at(block, names, pos):
                pos += 1
            if pos + len(block) > end:
                return False
            pos += len(block)
        return pos + self.gaps[-1] <= end


def _block_at(block: tuple[_Glob, ...], names: tuple[bytes, ...], pos: int) -> bool:
    return all(glob.match(names[pos + i]) for i, glob in enumerate(block))


def parse(line: bytes, base: tuple[bytes, ...]) -> Pattern | None:
    """The pattern of one rule-file line (its newline removed) in the folder ``base``; None for a
    blank line, a comment, or a line dropped (see the module's docstring)."""
    line = line.removesuffix(b"\r").split(b"\0", 1)[0]  # git reads a line as a C string
    if not line or line.startswith(b"#") or len(line) > MAX_PATTERN_BYTES:
        return None
    line = _trim_trailing_spaces(line)
    negated = line.startswith(b"!")
    folders_only = line.endswith(b"/")
    line = line[negated : len(line) - folders_only]
    anchored = b"/" in line
    if not line or sum(map(line.count, (b"*", b"?", b"["))) > MAX_WILDCARDS:
        return None
    try:
        tokens = _tokens(line.removeprefix(b"/") if anchored else line)
    except _NeverMatchesError:
        return None
    parts: list[list[_Token]] = [[]]
    escaped: list[bool] = []  # whether the '/' after each part was written '\\/'
    for token in tokens:
        if token in (_SLASH, _ESCAPED_SLASH):
            parts.append([])
            escaped.append(token == _ESCAPED_SLASH)
        else:
            parts[-1].append(token)
    blocks: list[list[_Glob]] = [[]]
    gaps: list[int] = []
    for i, part in enumerate(parts):
        if not anchored or len(part) < 2 or any(t != _STAR for t in part):
            blocks[-1].append(_Glob(part))
            continue
        if blocks[-1] or not gaps:  # a '**' segment; '**/**' is one
            blocks.append([])
            gaps.append(0)
        gaps[-1] += i == len(parts) - 1 or escaped[i]  # git's '**/' may take no name, not '**\\/'
    globs = [glob for block in blocks for glob in block]
    regexes = [piece.size for glob in globs for piece in glob.pieces if piece.regex is not None]
    return Pattern(
        base,
        tuple(map(tuple, blocks)),
        tuple(gaps),
        anchored,
        negated,
        folders_only,
        work=sum(glob.work for glob in globs),
        read_work=20 + len(line) // 4 + sum(COMPILE_WORK + 10 * size for size in regexes),
    )


def _trim_trailing_spaces(line: bytes) -> bytes:
    """``line`` without its trailing spaces, an escaped one kept, as git trims a line."""
    if not line.endswith(b" "):
        return line
    last_space, i = -1, 0
    while i < len(line):
        if line[i] == 0x20:
            last_space = i if last_space < 0 else last_space
        else:
            last_space = -1
            if line[i] == 0x5C:  # the next byte is kept, whatever it is
                i += 1
                if i == len(line):
                    return line
        i += 1
    return line if last_space < 0 else line[:last_space]


def _tokens(pattern: bytes) -> list[_Token]:
    """``pattern`` as tokens: a byte (``/`` included), :data:`_STAR`, a set of bytes."""
    if not any(c in pattern for c in (b"\\", b"?", b"[")):
        return [_STAR if c == 0x2A else c for c in pattern]
    tokens: list[_Token] = []
    i = 0
    while i < len(pattern):
        c = pattern[i]
        if c == 0x5C:  # backslash: the next byte is itself
            if i + 1 == len(pattern):
                raise _NeverMatchesError("trailing backslash")
            i += 1
            tokens.append(_ESCAPED_SLASH if pattern[i] == _SLASH else pattern[i])
        elif c == ord("["):
            members, i = _bracket(pattern, i + 1)
            tokens.append(members)
            continue
        else:
            tokens.append(_STAR if c == ord("*") else _ANY if c == ord("?") else c)
        i += 1
    return tokens


def _bracket(p: bytes, i: int) -> tuple[frozenset[int], int]:
    """The bytes a ``[...]`` takes (``p[i]`` follows its ``[``) and the index after its ``]``,
    read the way git's wildmatch reads one: a ``]`` first is itself, a ``-`` after a byte makes a
    range (``z-a`` none), ``[:name:]`` a class, ``\\`` escapes; never ``/``."""
    negated = p[i : i + 1] in (b"!", b"^")
    i += negated
    members: set[int] = set()
    prev = 0  # the byte a '-' would start a range from; 0 after a range or a class
    while True:
        if i >= len(p):
            raise _NeverMatchesError("unclosed [")
        c = p[i]
        if c == 0x5C:
            i += 1
            if i >= len(p):
                raise _NeverMatchesError("trailing backslash")
            c = p[i]
            members.add(c)
        elif c == ord("-") and prev and p[i + 1 : i + 2] not in (b"", b"]"):
            i += 1
            if p[i] == 0x5C:
                i += 1
                if i >= len(p):
                    raise _NeverMatchesError("trailing backslash")
            members.update(range(prev, p[i] + 1))
            c = 0
        elif c == ord("[") and p[i + 1 : i + 2] == b":":
            close = p.find(b"]", i + 2)
            if close < 0:
                raise _NeverMatchesError("unclosed [")
            if close - (i + 2) >= 1 and p[close - 1] == ord(":"):
                if p[i + 2 : close - 1] not in _CLASSES:
                    raise _NeverMatchesError("unknown [:class:]")
                members.update(_CLASSES[p[i + 2 : close - 1]])
                c, i = 0, close
            else:
                members.add(c)  # no ':]' ends it: a plain '[', and the ':' is read next
        else:
            members.add(c)
        prev = c
        i += 1
        if p[i : i + 1] == b"]":
            chosen = (_ANY - members) if negated else frozenset(members)
            return chosen - {_SLASH}, i + 1
