"""The globs of ``per-file-ignores``, matched in time linear in the path (no regular expression).

A glob comes from a config file, which a pull request can edit, and it is matched against every
checked path. Translated to a Python regular expression, as ``fnmatch`` does, ``*a*a*a*b`` on a
long name of ``a``\\ s backtracks for minutes; here a glob is a row of positions and a path is read
once, left to right, keeping the set of positions it may have reached as the bits of an integer
(a bit-parallel automaton, "shift-and"), so a match costs O(len(path) x len(glob) / 64) word
operations. :data:`MAX_GLOB_CHARS` bounds the glob.

Meaning, over a ``/``-separated relative path: ``*`` any characters but ``/``, ``?`` one of them,
``**/`` any run of whole folders (none included), ``**`` elsewhere any characters, ``[abc]``,
``[a-z]`` and ``[!abc]`` one character (``]`` first in the brackets is one of them), anything else
itself; a glob that matches a folder matches every path below it.
"""

from __future__ import annotations

from dataclasses import dataclass

MAX_GLOB_CHARS = 256  # no real per-file-ignores glob comes near; bounds the automaton

# What a position does with the next character: consume it and move on (a literal, '?', a class,
# the '/' ending '**/'), stay on it (the loops of '*', '**' and '**/'), or be skipped unread.
_STAR, _DOUBLE_STAR, _FOLDERS = "*", "**", "**/"


class GlobError(ValueError):
    """A glob kinfk cannot use (too long, or a class with a range backwards); ``reason`` says why."""


@dataclass(frozen=True)
class _Class:
    """``[...]``: its characters and ranges, as (first, last) pairs; ``negated`` for ``[!...]``."""

    ranges: tuple[tuple[str, str], ...]
    negated: bool

    def __contains__(self, char: str) -> bool:
        return any(first <= char <= last for first, last in self.ranges) != self.negated


_Token = str | _Class  # a one-character literal, '?', _STAR, _DOUBLE_STAR, _FOLDERS or a class


class Glob:
    """One compiled glob; :meth:`fullmatch` says whether it matches a path.

    Raises:
        GlobError: the glob is over :data:`MAX_GLOB_CHARS` characters or has a backwards range.
    """

    def __init__(self, glob: str) -> None:
        if len(glob) > MAX_GLOB_CHARS:
            raise GlobError(f"a glob of {len(glob)} characters; at most {MAX_GLOB_CHARS}")
        self.glob = glob
        tokens = _tokens(glob.strip().removeprefix("./").strip("/"))
        # Bit p of these masks belongs to position p; the last two positions are the '/' and the
        # loop of the "every path below a matched folder" tail.
        self._literals: dict[str, int] = {}
        self._any_but_slash = self._classes_mask = 0
        self._classes: list[tuple[int, _Class]] = []
        self._loop_any = self._loop_but_slash = 0
        self._skip = self._skip_on_entry = 0
        for p, token in enumerate([*tokens, "/"]):
            bit = 1 << p
            if isinstance(token, _Class):
                self._classes.append((bit, token))
            elif token == "?":
                self._any_but_slash |= bit
            elif token == _STAR:
                self._loop_but_slash |= bit
                self._skip |= bit
            elif token == _DOUBLE_STAR:
                self._loop_any |= bit
                self._skip |= bit
            elif token == _FOLDERS:  # '(any characters, then /)' or nothing: skipped only on entry
                self._loop_any |= bit
                self._skip_on_entry |= bit
                self._literals["/"] = self._literals.get("/", 0) | bit
            else:
                self._literals[token] = self._literals.get(token, 0) | bit
        end = len(tokens)
        self._loop_any |= 1 << (end + 1)
        self._accept = (1 << end) | (1 << (end + 1))

    def fullmatch(self, path: str) -> bool:
        """Whether the glob matches all of ``path`` (or a folder above it)."""
        reached = self._closure(1)
        classes: dict[str, int] = {}  # the class positions each character of this path satisfies
        for char in path:
            consume = self._literals.get(char, 0)
            stay = reached & self._loop_any
            if char != "/":
                consume |= self._any_but_slash
                stay |= reached & self._loop_but_slash
            if self._classes:
                if char not in classes:
                    classes[char] = sum(bit for bit, c in self._classes if char in c)
                consume |= classes[char]
            arrived = ((reached & consume) << 1) | ((stay & self._skip) << 1)
            reached = self._closure(arrived) | stay
            if not reached:
                return False
        return bool(reached & self._accept)

    def _closure(self, arrived: int) -> int:
        """``arrived`` with every position reachable by skipping from one of them."""
        skippable = self._skip | self._skip_on_entry
        while True:
            more = arrived | ((arrived & skippable) << 1)
            if more == arrived:
                return arrived
            arrived = more

    def __repr__(self) -> str:
        return f"Glob({self.glob!r})"


def _tokens(text: str) -> list[_Token]:
    """``text`` as positions; a run of stars is folded into as few as mean the same, which keeps
    :meth:`Glob._closure` to at most three rounds."""
    tokens: list[_Token] = []
    i = 0
    while i < len(text):
        token: _Token
        if text.startswith("**/", i):
            token, i = _FOLDERS, i + 3
        elif text.startswith("**", i):
            token, i = _DOUBLE_STAR, i + 2
        elif text[i] == "*":
            token, i = _STAR, i + 1
        elif text[i] == "[" and (end := text.find("]", i + 2)) > 0 and text[i + 1 : end] != "!":
            token, i = _class(text[i + 1 : end]), end + 1
        else:
            token, i = text[i], i + 1
        _append(tokens, token)
    return tokens


def _append(tokens: list[_Token], token: _Token) -> None:
    """Append ``token``, folding it into a star before it: ``**`` next to any star, ``**/**/`` and
    ``**/*`` each mean ``**`` or ``**/`` alone (any characters, or any whole folders)."""
    stars = (_STAR, _DOUBLE_STAR, _FOLDERS)
    last = tokens[-1] if tokens else None
    if token not in stars or last not in stars:
        tokens.append(token)
    elif last == _DOUBLE_STAR or token == last:
        return
    elif token == _DOUBLE_STAR or (last == _FOLDERS and token == _STAR):
        tokens[-1] = _DOUBLE_STAR
    else:
        tokens.append(token)  # '*' then '**/': a name's tail, then whole folders


def _class(inner: str) -> _Class:
    """``[inner]``: ``a-z`` a range, ``!`` first negates, ``-`` first or last is itself."""
    negated = inner.startswith("!")
    chars = inner[1:] if negated else inner
    ranges: list[tuple[str, str]] = []
    i = 0
    while i < len(chars):
        if i + 2 < len(chars) and chars[i + 1] == "-":
            first, last = chars[i], chars[i + 2]
            if first > last:
                raise GlobError(f"[{inner}]: the range {first}-{last} runs backwards")
            ranges.append((first, last))
            i += 3
        else:
            ranges.append((chars[i], chars[i]))
            i += 1
    return _Class(tuple(ranges), negated)
