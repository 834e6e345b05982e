"""Wildcard matching in time linear in the path: the one matcher behind ``kinfk check``'s path
globs. :mod:`.pathglob` (``per-file-ignores``) and :mod:`.gitpattern` (``.gitignore`` lines) each
read their own syntax into a row of tokens, and this module matches the row.

A token is a character (itself), a class (any container of characters, a ``frozenset`` or
an object with ``__contains__``: one character it holds), or a :class:`Wild`: ``ONE`` one
character but ``/``, ``STAR`` any run of characters but ``/``, ``DOUBLE_STAR`` any run,
``FOLDERS`` nothing or any run that ends in ``/`` (whole folders). A glob can also take every
path below one it matches (``below``: a folder's files). Paths are ``str``; bytes (git's names)
are read as latin-1, one character a byte, so ranges and equality are those of the bytes.

Why not a regular expression: translated to one, as ``fnmatch`` and pathspec do, ``*a*a*a*b``
against a long run of ``a`` backtracks for minutes, and the pattern is in a file a pull request
can edit. Here the path is read once, left to right, keeping the set of tokens it may have got to
as the bits of an integer (a bit-parallel automaton, "shift-and"): a match costs
O(len(path) x len(tokens) / 64) word operations, never more, whatever the glob. The fixed-length
head and tail (before the first and after the last run) are compared in place first, and a middle
that is one run, or stars between literal pieces (each searched for once, as ``str.find`` does),
needs no automaton: that is most globs, and most paths a glob does not match fail the head or tail.
"""

from __future__ import annotations

import enum
from collections.abc import Container, Iterable


class Wild(enum.Enum):
    """The wildcard tokens."""

    ONE = "?"  # one character but '/'
    STAR = "*"  # any run of characters but '/'
    DOUBLE_STAR = "**"  # any run of characters
    FOLDERS = "**/"  # nothing, or any run ending in '/'


Token = str | Wild | Container[str]  # a one-character str is itself; any other container a class


class Matcher:
    """A compiled row of tokens; :meth:`match` says whether it matches a whole path.

    Args:
        tokens: the glob, as tokens (see the module's docstring).
        below: also match every path below one it matches (``a`` matches ``a/b/c``).
    """

    __slots__ = ("_automaton", "_fixed", "_head", "_middle", "_tail")

    def __init__(self, tokens: Iterable[Token], below: bool = False) -> None:
        row = _folded(tokens)
        head = _fixed_run(row)
        tail = 0 if below else _fixed_run(row[head:][::-1])
        self._head, self._tail = _Fixed(row[:head]), _Fixed(row[len(row) - tail :])
        middle = row[head : len(row) - tail]
        self._fixed = head + tail + sum(not _is_run(t) for t in middle)  # the fewest characters matched
        # not below (the glob must end the path), most middles need no automaton
        self._middle = None if below else _shortcut(middle)
        self._automaton = _Automaton(middle, below) if below or (middle and self._middle is None) else None

    def match(self, path: str) -> bool:
        """Whether the glob matches all of ``path`` (or, ``below``, a folder above it)."""
        start, end = len(self._head.tokens), len(path) - len(self._tail.tokens)
        if len(path) < self._fixed or not (self._head.at(path, 0) and self._tail.at(path, end)):
            return False
        if self._automaton is not None:
            return self._automaton.match(path[start:end])
        middle = self._middle
        if middle is None:
            return start == end
        if isinstance(middle, Wild):  # '**', or '**/': nothing or a run ending in '/'
            return middle is Wild.DOUBLE_STAR or start == end or path[end - 1] == "/"
        if path.find("/", start, end) >= 0:  # no '*' and no piece takes one
            return False
        for piece in middle:  # the earliest fit: a later one leaves the rest less room
            found = path.find(piece, start, end)
            if found < 0:
                return False
            start = found + len(piece)
        return True

    def cost(self, length: int) -> int:
        """What :meth:`match` costs at most on a path of ``length`` characters, in steps of about a
        microsecond: the call, the head and tail, a search for each piece, or the automaton."""
        steps = 2 + (self._head.cost() + self._tail.cost()) + length // 4096
        if isinstance(self._middle, tuple):
            steps += len(self._middle) * (1 + length // 4096)
        if self._automaton is not None:
            steps += self._automaton.cost(length)
        return steps


class _Fixed:
    """A run of one-character tokens: compared in place, as a string when all are characters."""

    __slots__ = ("text", "tokens")

    def __init__(self, tokens: list[Token]) -> None:
        self.tokens = tuple(tokens)
        literal = all(isinstance(t, str) for t in tokens)
        self.text = "".join(t for t in tokens if isinstance(t, str)) if literal else None

    def at(self, path: str, start: int) -> bool:
        """Whether the run matches ``path`` from ``start`` (which leaves room for it)."""
        if self.text is not None:
            return path.startswith(self.text, start)
        for token, char in zip(self.tokens, path[start : start + len(self.tokens)], strict=True):
            # a character, ONE (the one wildcard of one character), or a class
            if not (token == char if isinstance(token, str) else char != "/" if isinstance(token, Wild) else char in token):
                return False
        return True

    def cost(self) -> int:
        return 0 if self.text is not None else len(self.tokens) // 4


class _Automaton:
    """A row of tokens as masks: bit p of the set the path has reached means "the tokens before p
    matched so far"; a step moves on (a character taken), stays (a run's loop) or skips (a run taken
    empty). ``FOLDERS`` takes a ``/`` to move on and is skipped only when entered, not after
    looping: (any run, then ``/``) or nothing. With ``below``, two more positions: the ``/`` after
    a match, and the loop over anything below it."""

    __slots__ = (
        "_accept",
        "_chars",
        "_classes",
        "_done",
        "_loop_any",
        "_loops",
        "_one",
        "_skip",
        "_skip_one",
        "_skip_two",
        "_start",
        "_width",
    )

    def __init__(self, row: list[Token], below: bool) -> None:
        self._chars: dict[str, int] = {}
        self._classes: list[tuple[int, Container[str]]] = []
        self._one = self._loops = self._loop_any = self._skip = skip_on_entry = 0
        for p, token in enumerate(row):
            bit = 1 << p
            if isinstance(token, str):
                self._chars[token] = self._chars.get(token, 0) | bit
            elif token is Wild.ONE:
                self._one |= bit
            elif isinstance(token, Wild):  # a run: it loops, on '/' too unless it is '*'
                self._loops |= bit
                self._loop_any |= 0 if token is Wild.STAR else bit
                if token is Wild.FOLDERS:  # moves on by its '/' only, and is skipped only on entry
                    self._chars["/"] = self._chars.get("/", 0) | bit
                    skip_on_entry |= bit
                else:
                    self._skip |= bit
            else:
                self._classes.append((bit, token))
        end = 1 << len(row)
        self._accept, self._done = end, end >> 1 if row and row[-1] is Wild.DOUBLE_STAR else 0
        if below:  # a match, then '/' and anything: the second loop accepts whatever follows
            self._chars["/"] = self._chars.get("/", 0) | end
            self._loops |= end << 1
            self._loop_any |= end << 1
            self._accept |= end << 1
            self._done |= end << 1
        skippable = self._skip | skip_on_entry
        assert not skippable & (skippable >> 1) & (skippable >> 2), "_folded leaves at most two runs in a row"
        self._skip_one, self._skip_two = skippable, skippable & (skippable >> 1)
        self._width = len(row) + 2
        self._start = self._closure(1)

    def match(self, text: str) -> bool:
        """Whether the row matches all of ``text``."""
        reached, seen = self._start, dict[str, int]()  # seen: what each character takes (classes once)
        loops, loop_any, skip = self._loops, self._loop_any, self._skip
        one, two, done = self._skip_one, self._skip_two, self._done
        for char in text:
            takes = seen.get(char)
            if takes is None:
                takes = seen[char] = self._takes(char)
            stay = reached & (loop_any if char == "/" else loops)
            moved = ((reached & takes) | (stay & skip)) << 1
            reached = moved | ((moved & one) << 1) | ((moved & two) << 2) | stay  # _closure, inline
            if not reached or reached & done:  # nothing can match now, or anything can
                return bool(reached)
        return bool(reached & self._accept)

    def _takes(self, char: str) -> int:
        """The positions that take ``char`` and move on."""
        takes = self._chars.get(char, 0) | (self._one if char != "/" else 0)
        if self._classes:
            takes |= sum(bit for bit, members in self._classes if char in members)
        return takes

    def _closure(self, arrived: int) -> int:
        """``arrived`` with every position reachable from it by skipping runs taken empty."""
        return arrived | ((arrived & self._skip_one) << 1) | ((arrived & self._skip_two) << 2)

    def cost(self, length: int) -> int:
        """Steps for ``length`` characters: a character is a dozen big-integer operations, about a
        step while the integers are short, more past a few hundred positions; and each class is
        asked once about each distinct character (a latin-1 path has at most 256)."""
        return length * (4 + self._width // 128) // 4 + min(length, 256) * len(self._classes) // 8


def _shortcut(middle: list[Token]) -> Wild | tuple[str, ...] | None:
    """How :meth:`Matcher.match` tells ``middle`` without an automaton: a run alone (``**`` or
    ``**/``), or the literal pieces between the stars of ``*`` (piece ``*``)..., none holding ``/``
    (``*`` alone has none: a piece placed where it first fits is always right); None for any other
    middle, and for none."""
    if len(middle) == 1 and isinstance(middle[0], Wild) and middle[0] is not Wild.STAR:
        return middle[0]
    pieces, piece = [], ""
    for token in middle:
        if token is Wild.STAR:
            pieces.append(piece)
            piece = ""
        elif isinstance(token, str) and token != "/":
            piece += token
        else:
            return None
    return tuple(pieces[1:]) if pieces and pieces[0] == piece == "" else None


def _is_run(token: Token) -> bool:
    """Whether ``token`` takes a run of characters (every wildcard but ``ONE``)."""
    return isinstance(token, Wild) and token is not Wild.ONE


def _fixed_run(row: list[Token]) -> int:
    """How many tokens from the start of ``row`` take one character each."""
    return next((count for count, token in enumerate(row) if isinstance(token, Wild) and _is_run(token)), len(row))


def _folded(tokens: Iterable[Token]) -> list[Token]:
    """``tokens`` with each run of wildcards as few as mean the same: a star next to ``**``, two
    equal runs, and ``**/`` then ``*`` (any folders, then a name's start: any characters) are
    ``**``; only ``*`` then ``**/`` stay two, so skipping empty runs takes one or two positions."""
    row: list[Token] = []
    for token in tokens:
        last = row[-1] if row else None
        if isinstance(token, Wild) and _is_run(token) and last is not None and _is_run(last):
            if last is token or last is Wild.DOUBLE_STAR:
                continue
            if token is Wild.DOUBLE_STAR or last is Wild.FOLDERS:
                while row and _is_run(row[-1]):
                    row.pop()
                token = Wild.DOUBLE_STAR
        row.append(token)
    return row
