"""Where in a buffer's text a finding is: the start tag of the element at its line, or the attribute
its message names (``<origin> has an attribute 'rpY'`` -> ``rpY="..."``).

A finding carries a line (libxml2's: the line of the ``>`` that ends the element's start tag), not
columns; the range is found again in the text, so that an editor underlines what the message
speaks of. Offsets are ``str`` indices; :class:`Text` turns them into (line, character) positions.

The text may be anything an editor holds (broken XML, a hostile file): it is read in time linear
in its length. A start tag cannot hold a ``<`` (XML allows none in a tag, nor unescaped in an
attribute value), so no match runs past the next ``<``; a comment, CDATA section or processing
instruction without its end hides the rest of the text; an attribute name starts after a blank.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Callable
from typing import NamedTuple

from ..errors import Finding

# A start tag, quotes allowed to hold '>' (as kinfk.check.suppress reads them); group 1: its name.
START_TAG = re.compile(r"""<([^\s/!?<>"'=]+)[^<>"']*(?:(?:"[^<"]*"|'[^<']*')[^<>"']*)*>""")
ATTRIBUTE = re.compile(r"""(?<=\s)([^\s=/<>"']+)\s*=\s*("([^"]*)"|'([^']*)')""")
HIDING = {"<!--": "-->", "<![CDATA[": "]]>", "<?": "?>", "<!": ">"}  # opener -> closer: no tags inside
_SCAN = re.compile("|".join(re.escape(opener) for opener in HIDING) + "|" + START_TAG.pattern)
QUOTED = re.compile(r"'([^']*)'")
TAG_NAMED = re.compile(r"<([\w:.-]+)>")


class Span(NamedTuple):  # tuples, not frozen dataclasses: a buffer may hold millions of tags
    """``text[start:end]``."""

    start: int
    end: int


class Tag(NamedTuple):
    """One start tag: ``name`` and where it is."""

    name: str
    span: Span


class Attribute(NamedTuple):
    """One attribute of a start tag: the whole ``name="value"`` and the value inside its quotes."""

    name: str
    value: str
    span: Span
    value_span: Span


class Text:
    """A buffer's text with its line starts and start tags, read once. ``units`` counts the code
    units of a string in the client's position encoding (LSP's default is UTF-16, where a character
    beyond the Basic Multilingual Plane is two); None counts characters."""

    def __init__(self, text: str, units: Callable[[str], int] | None = None) -> None:
        self.text = text
        # Characters are code units when every one is in the Basic Multilingual Plane (UTF-16) or ASCII.
        self.units = None if units is None or not text or units(max(text)) == 1 else units
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]
        self.tags = _start_tags(text)
        self._tag_starts = [tag.span.start for tag in self.tags]
        self._ends = [tag.span.end - 1 for tag in self.tags]

    def position(self, offset: int) -> tuple[int, int]:
        """0-based (line, character) of ``offset``, the character in the client's units."""
        line = bisect.bisect_right(self.starts, offset) - 1
        start = self.starts[line]
        return line, (offset - start if self.units is None else self.units(self.text[start:offset]))

    def offset(self, line: int, character: int) -> int:
        """The offset of a 0-based (line, character in the client's units), clamped to the text."""
        if line >= len(self.starts):
            return len(self.text)
        start = self.starts[line]
        end = self.starts[line + 1] - 1 if line + 1 < len(self.starts) else len(self.text)
        if self.units is None:
            return min(start + max(character, 0), end)
        at, counted = start, 0
        while at < end and counted < character:
            counted += self.units(self.text[at])
            at += 1
        return at

    def line_span(self, line: int) -> Span:
        """A 1-based line without its leading and trailing blanks (line 0 or past the end: the first line)."""
        index = line - 1 if 0 < line <= len(self.starts) else 0
        start = self.starts[index]
        end = self.starts[index + 1] - 1 if index + 1 < len(self.starts) else len(self.text)
        body = self.text[start:end]
        stripped = body.strip()
        if not stripped:
            return Span(start, end)
        first = start + body.index(stripped)
        return Span(first, first + len(stripped))

    def tags_ending_on(self, line: int) -> list[Tag]:
        """The start tags whose ``>`` is on the 1-based ``line``."""
        if not 0 < line <= len(self.starts):
            return []
        low = self.starts[line - 1]
        high = self.starts[line] if line < len(self.starts) else len(self.text) + 1
        first = bisect.bisect_left(self._ends, low)
        last = bisect.bisect_left(self._ends, high)
        return self.tags[first:last]

    def tag_at(self, offset: int) -> Tag | None:
        """The start tag that holds ``offset``, if any."""
        index = bisect.bisect_right(self._tag_starts, offset) - 1
        if index >= 0 and self.tags[index].span.start <= offset < self.tags[index].span.end:
            return self.tags[index]
        return None

    def attributes(self, tag: Tag) -> list[Attribute]:
        """The attributes of ``tag``, in order."""
        body_start = tag.span.start + 1 + len(tag.name)
        found = []
        for m in ATTRIBUTE.finditer(self.text, body_start, tag.span.end):
            group = 3 if m.group(3) is not None else 4
            found.append(Attribute(m.group(1), m.group(group), Span(m.start(), m.end()), Span(m.start(group), m.end(group))))
        return found


def _start_tags(text: str) -> list[Tag]:
    """Every start tag of ``text`` outside comments, CDATA, processing instructions and DOCTYPEs."""
    tags: list[Tag] = []
    at = 0
    while (m := _SCAN.search(text, at)) is not None:
        if m.group(1) is None:  # an opener: skip to its closer
            closer = HIDING[m.group(0)]
            end = text.find(closer, m.end())
            if end < 0:
                break  # unterminated: it hides the rest
            at = end + len(closer)
        else:
            tags.append(Tag(m.group(1), Span(m.start(), m.end())))
            at = m.end()
    return tags


def element_tag(text: Text, f: Finding) -> Tag | None:
    """The start tag a finding is about: of those ending on its line, the one its message names
    (``<origin> has ...``), else of its element's kind (``joint 'j'``), else the first."""
    tags = text.tags_ending_on(f.location.line)
    if not tags:
        return None
    wanted = [m.group(1) for m in TAG_NAMED.finditer(f.message)] + [f.location.element.split(" ", 1)[0]]
    for name in wanted:
        for tag in tags:
            if tag.name == name or tag.name.endswith(":" + name):
                return tag
    return tags[0]


def finding_span(text: Text, f: Finding) -> Span:
    """Where ``f`` is: the attribute its message names by a quoted name or value, else its start
    tag, else its line (a finding of line 0, about the whole file: the first line)."""
    tag = element_tag(text, f)
    if tag is None:
        return text.line_span(f.location.line)
    quoted = QUOTED.findall(f.message)
    attributes = text.attributes(tag)
    for word in quoted:
        for attribute in attributes:
            if attribute.name == word:
                return attribute.span
    for word in quoted:
        for attribute in attributes:
            if attribute.value == word and word:
                return attribute.span
    return tag.span
