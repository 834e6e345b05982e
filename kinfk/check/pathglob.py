"""The globs of ``per-file-ignores``: their syntax, read into :mod:`.globmatch`'s tokens.

A glob comes from a config file, which a pull request can edit, and it is matched against every
checked path: :class:`~.globmatch.Matcher` matches it in time linear in the path (no regular
expression, so nothing backtracks). :data:`MAX_GLOB_CHARS` bounds the glob.

Meaning, over a ``/``-separated relative path: ``*`` any characters but ``/``, ``?`` one of them,
``**/`` any run of whole folders (none included), ``**`` elsewhere any characters, ``[abc]``,
``[a-z]`` and ``[!abc]`` one character (``]`` first in the brackets is one of them), anything else
itself; a glob that matches a folder matches every path below it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .globmatch import Matcher, Token, Wild

MAX_GLOB_CHARS = 256  # no real per-file-ignores glob comes near; bounds the automaton


class GlobError(ValueError):
    """A glob kinfk cannot use (too long, or a class with a range backwards); ``reason`` says why."""


@dataclass(frozen=True)
class _Class:
    """``[...]``: its characters and ranges, as (first, last) pairs; ``negated`` for ``[!...]``."""

    ranges: tuple[tuple[str, str], ...]
    negated: bool

    def __contains__(self, char: object) -> bool:
        return isinstance(char, str) and any(first <= char <= last for first, last in self.ranges) != self.negated


class Glob:
    """One compiled glob; :meth:`fullmatch` says whether it matches a path.

    Raises:
        GlobError: the glob is over :data:`MAX_GLOB_CHARS` characters or has a backwards range.
    """

    def __init__(self, glob: str) -> None:
        if len(glob) > MAX_GLOB_CHARS:
            raise GlobError(f"a glob of {len(glob)} characters; at most {MAX_GLOB_CHARS}")
        self.glob = glob
        self._matcher = Matcher(_tokens(glob.strip().removeprefix("./").strip("/")), below=True)

    def fullmatch(self, path: str) -> bool:
        """Whether the glob matches all of ``path`` (or a folder above it)."""
        return self._matcher.match(path)

    def __repr__(self) -> str:
        return f"Glob({self.glob!r})"


def _tokens(text: str) -> list[Token]:
    """``text`` as :mod:`.globmatch` tokens (which folds a run of stars)."""
    tokens: list[Token] = []
    i = 0
    while i < len(text):
        token: Token
        if text.startswith("**/", i):
            token, i = Wild.FOLDERS, i + 3
        elif text.startswith("**", i):
            token, i = Wild.DOUBLE_STAR, i + 2
        elif text[i] in "*?":
            token, i = Wild.STAR if text[i] == "*" else Wild.ONE, i + 1
        elif text[i] == "[" and (end := text.find("]", i + 2)) > 0 and text[i + 1 : end] != "!":
            token, i = _class(text[i + 1 : end]), end + 1
        else:
            token, i = text[i], i + 1
        tokens.append(token)
    return tokens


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
