"""Code actions for a diagnostic: the inline suppression comment, and the "did you mean" fix.

The comment goes right before the element's start tag (on a line of its own when the tag starts
its line), so that the next element after it is the one the finding names
(:mod:`kinfk.check.suppress`, which reads a xacro file's comments in its source); it is offered
only for a finding a comment may silence (never for one that blocks loading or means the file
was not checked), and neither action for a finding about another file (an included macro's).
The fix replaces the misspelt word the message quotes (an attribute name, an element name in its
start and end tag, or a name given as a value within the element) with the close match the hint
proposes.
"""

from __future__ import annotations

import re

from lsprotocol import types

from ..catalogue import RULES, inline_silenceable
from ..errors import Finding, printable
from .diagnostics import lsp_range
from .ranges import QUOTED, TAG_NAMED, Span, Tag, Text, element_tag

DID_YOU_MEAN = re.compile(r"did you mean '([^']+)'\?")
SCAN_TAGS = 64  # start tags looked through for a misspelt value after the element's own


def actions(text: Text, uri: str, f: Finding, diagnostic: types.Diagnostic) -> list[types.CodeAction]:
    """The code actions for one finding of the buffer at ``uri``."""
    found = []
    fix = did_you_mean(text, f)
    if fix is not None:
        spans, word = fix
        edits = [_edit(text, span, word) for span in spans]
        found.append(_action(f"Replace with '{printable(word)}'", uri, edits, diagnostic, preferred=True))
    comment = suppression(text, f)
    if comment is not None:
        found.append(_action(f"Silence {f.code} here (<!-- kinfk: ignore -->)", uri, [comment], diagnostic))
    return found


def suppression(text: Text, f: Finding) -> types.TextEdit | None:
    """The edit that inserts ``<!-- kinfk: ignore[CODE] -->`` before the finding's element, or None
    when no comment may silence it."""
    if not inline_silenceable(f) or RULES[f.code].unchecked or f.location.line <= 0:
        return None
    tag = element_tag(text, f)
    if tag is None:
        return None
    line, _ = text.position(tag.span.start)
    before = text.text[text.starts[line] : tag.span.start]
    comment = f"<!-- kinfk: ignore[{f.code}] -->"
    if before.strip():
        new = comment
    else:
        new = f"{comment}\n{before}"
    return _edit(text, Span(tag.span.start, tag.span.start), new)


def did_you_mean(text: Text, f: Finding) -> tuple[list[Span], str] | None:
    """The spans of the misspelt word (an element's: in its start and end tags) and its replacement, when the hint or message proposes one."""
    proposal = DID_YOU_MEAN.search(f.hint) or DID_YOU_MEAN.search(f.message)
    if proposal is None or f.code.startswith("suppression-"):
        return None
    word = proposal.group(1)
    tag = element_tag(text, f)
    if tag is None:
        return None
    misspelt = [w for w in QUOTED.findall(f.message) + TAG_NAMED.findall(f.message) if w and w != word]
    for wrong in misspelt:
        for candidate in text.tags_ending_on(f.location.line):
            if candidate.name == wrong:
                return _tag_names(text, candidate), word
        for attribute in text.attributes(tag):
            if attribute.name == wrong:
                return [Span(attribute.span.start, attribute.span.start + len(wrong))], word
    for wrong in misspelt:
        for candidate in _within(text, tag):
            for attribute in text.attributes(candidate):
                if attribute.value == wrong:
                    return [attribute.value_span], word
    return None


def _tag_names(text: Text, tag: Tag) -> list[Span]:
    """The name in the start tag, and in the end tag after it unless the element is empty (``<x/>``)."""
    spans = [Span(tag.span.start + 1, tag.span.start + 1 + len(tag.name))]
    if text.text[tag.span.end - 2] != "/":
        end = text.text.find(f"</{tag.name}", tag.span.end)
        if end >= 0:
            spans.append(Span(end + 2, end + 2 + len(tag.name)))
    return spans


def _within(text: Text, tag: Tag) -> list[Tag]:
    """``tag`` and the start tags after it up to the next of its own name (its element's children)."""
    index = text.tags.index(tag)
    found = [tag]
    for later in text.tags[index + 1 : index + 1 + SCAN_TAGS]:
        if later.name == tag.name:
            break
        found.append(later)
    return found


def _edit(text: Text, span: Span, new: str) -> types.TextEdit:
    return types.TextEdit(range=lsp_range(text, span), new_text=new)


def _action(
    title: str, uri: str, edits: list[types.TextEdit], diagnostic: types.Diagnostic, preferred: bool = False
) -> types.CodeAction:
    return types.CodeAction(
        title=title,
        kind=types.CodeActionKind.QuickFix,
        diagnostics=[diagnostic],
        edit=types.WorkspaceEdit(changes={uri: edits}),
        is_preferred=preferred or None,
    )
