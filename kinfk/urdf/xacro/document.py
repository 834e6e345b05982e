"""The documents a xacro expansion reads, builds and writes, each bounded before it is made.

xacro reads every file with :mod:`xml.dom.minidom` (expat underneath), copies a macro's body for
each call and a block for each ``insert_block``, and joins the text of ``${...}`` and ``$(...)``
substitutions. Here (see :mod:`kinfk.urdf.xacro.files`, which installs these in xacro):

- :func:`read` refuses a ``<!DOCTYPE>`` before any parse (expat would expand its entities, and
  xacro would write the DOCTYPE into its output), and charges the nodes a file's text can become
  to the expansion's :class:`~kinfk.urdf.xacro.budget.Budget` before parsing it;
- the documents it makes charge every node and attribute a copy creates, as it creates it;
- :func:`evaluator_text` is xacro's ``eval_text`` with the joined text bounded before it is joined;
- :func:`serialise` writes the URDF as UTF-8, refused once over the file limit.
"""

from __future__ import annotations

import io
import itertools
import re
from collections.abc import Callable
from typing import Any, cast
from xml.dom import expatbuilder, minidom

from .budget import (
    ATTRIBUTE_BYTES,
    MAX_ITEMS,
    NODE_BYTES,
    Budget,
    Refused,
    escaped_bytes,
    joined_text,
    text_bytes,
    text_size,
)
from .sources import Sources

DOCTYPE_MESSAGE = "<!DOCTYPE> is not allowed in a xacro file (DTDs and entities are refused)"
# xacro's lexer (xacro.LEXER), without its '^' anchors so that it matches at a position: xacro's
# own slices the rest of the text off after every token (quadratic in the number of tokens).
_TOKENS = (
    ("$$", re.compile(r"\$\$+(\{|\()")),  # '$${' or '$$(': an escaped '${' or '$('
    ("expr", re.compile(r"\$\{[^\}]*\}")),
    ("extension", re.compile(r"\$\([^\)]*\)")),
    ("text", re.compile(r"[^$]+|\$+[^{($]+|\$+$")),
)


def read(xacro: Any, budget: Budget | None, sources: Sources | None = None) -> Callable[..., Any]:
    """A replacement for ``xacro.parse(inp, filename)`` (which xacro calls as ``parse(None, file)``
    for the top file and each include) that reads the file with the ``open`` xacro uses now (the
    sandbox's, which confines it), refuses a DOCTYPE and, with a ``budget``, charges the document;
    with ``sources``, notes where each element is."""
    import builtins
    import os

    def parse(inp: Any, filename: str | None = None) -> Any:
        if inp is not None:  # a string or a document, as xacro.parse takes them
            return document(inp, filename or "<string>", budget, sources) if isinstance(inp, str | bytes) else inp
        assert filename is not None
        opener = vars(xacro).get("open", builtins.open)
        try:
            with opener(os.path.join(xacro.root_dir, filename)) as handle:
                text = handle.read()
        except OSError as err:  # as xacro.parse: the file is not 'in file ...' of itself
            xacro.filestack.pop()
            raise xacro.XacroException(f"{err.strerror}: {err.filename}", exc=err) from None
        return document(text, filename, budget, sources)

    return parse


def document(text: str | bytes, file: str, budget: Budget | None, sources: Sources | None = None) -> minidom.Document:
    """The minidom document of ``text`` (the file ``file``), or :class:`Refused`: a DOCTYPE (code
    ``xml-doctype``, with its line), or a document over the ``budget``. With ``sources``, each
    element's file and line are noted there (and its copies': see :mod:`.sources`)."""
    line = doctype_line(text)
    if line:
        raise Refused(DOCTYPE_MESSAGE, file, line, "xml-doctype")
    if budget is not None:
        # each element, comment or instruction starts with a '<' that is no end tag's '</', and
        # has at most one text node after it; each attribute has its '='
        if isinstance(text, str):
            nodes, attributes = text.count("<") - text.count("</"), text.count("=")
        else:
            nodes, attributes = text.count(b"<") - text.count(b"</"), text.count(b"=")
        size = text_bytes(text)
        budget.spend(size + 2 * NODE_BYTES * (nodes + 1) + ATTRIBUTE_BYTES * attributes)
    return _Builder(budget, file, sources, text).parseString(text)


def doctype_line(text: str | bytes) -> int:
    """The line of the ``<!DOCTYPE`` (or ``<!ENTITY``) in ``text``'s prolog, 0 if none: skips the
    byte order mark, whitespace, the XML declaration, processing instructions and comments, which
    are all that may come before the root element (where a DTD could only be)."""
    data = text.decode("latin-1") if isinstance(text, bytes) else text  # ASCII markup: any 8-bit text reads as it
    at = 1 if data.startswith("\ufeff") else 3 if data.startswith("\xef\xbb\xbf") else 0
    while True:
        while at < len(data) and data[at] in " \t\r\n":
            at += 1
        for opener, closer in (("<?", "?>"), ("<!--", "-->")):
            if data.startswith(opener, at):
                end = data.find(closer, at + len(opener))
                if end < 0:
                    return 0  # unterminated: expat refuses it
                at = end + len(closer)
                break
        else:
            declaration = data[at : at + 9].upper().startswith(("<!DOCTYPE", "<!ENTITY"))
            return data.count("\n", 0, at) + 1 if declaration else 0


class _Builder(expatbuilder.ExpatBuilderNS):
    """minidom's builder, making a :class:`_Document` charged to ``budget`` whose elements'
    origins go to ``sources``, and stopping at a DOCTYPE that :func:`doctype_line` could not see
    (text in an encoding it does not read)."""

    def __init__(self, budget: Budget | None, file: str, sources: Sources | None = None, text: str | bytes = b"") -> None:
        self._budget, self._file, self._sources = budget, file, sources
        # expat counts offsets in the UTF-8 of a str
        raw = text.encode("utf-8", "surrogatepass") if isinstance(text, str) else text
        self._noted = None if sources is None else sources.parsed(file, raw)
        super().__init__()

    def reset(self) -> None:
        super().reset()
        if self._budget is not None or self._sources is not None:
            self.document = self.curNode = _Document(self._budget, self._sources)
            self._elem_info = self.document._elem_info  # type: ignore[attr-defined]

    def start_element_handler(self, name: str, attributes: list[str]) -> None:
        super().start_element_handler(name, attributes)
        if self._noted is not None:
            node = self.curNode
            node.__class__ = _Parsed  # the same slots: a read element whose copies keep its origin
            parser = self._parser  # type: ignore[attr-defined]
            self._noted(node, parser.CurrentLineNumber, parser.CurrentByteIndex)

    def install(self, parser: Any) -> None:
        super().install(parser)

        def refuse(*args: object) -> None:
            raise Refused(DOCTYPE_MESSAGE, self._file, parser.CurrentLineNumber, "xml-doctype")

        parser.StartDoctypeDeclHandler = refuse


class _Document(minidom.Document):
    """A document whose node factories (what ``cloneNode`` calls for each node it copies) charge
    the budget (None: nothing) before they make the node; ``sources`` note where its elements
    came from (see :class:`_Tracked`)."""

    def __init__(self, budget: Budget | None, sources: Sources | None = None) -> None:
        super().__init__()
        self.budget, self.sources = budget, sources

    def _node(self, written: str = "") -> None:
        """Charge a node, and the text it ``written`` to the output (a text node's is counted when
        xacro evaluates it, as every text node it keeps is)."""
        if self.budget is None:
            return
        self.budget.spend(NODE_BYTES)
        self.budget.output(escaped_bytes(written))
        self.budget.tick()  # a copy of a large body takes a while

    def createElementNS(self, namespaceURI: str | None, qualifiedName: str) -> minidom.Element:
        self._node(2 * qualifiedName + "<></>")
        element = _Element(qualifiedName, namespaceURI, qualifiedName.partition(":")[0] if ":" in qualifiedName else None)
        element.ownerDocument = self
        return element

    def createElement(self, tagName: str) -> minidom.Element:
        return self.createElementNS(None, tagName)

    def createTextNode(self, data: str) -> minidom.Text:
        self._node()
        return super().createTextNode(data)

    def createComment(self, data: str) -> minidom.Comment:
        self._node(data)
        return super().createComment(data)

    def createCDATASection(self, data: str) -> minidom.CDATASection:
        self._node(data)
        return super().createCDATASection(data)

    def createProcessingInstruction(self, target: str, data: str) -> minidom.ProcessingInstruction:
        self._node(target + data)
        return super().createProcessingInstruction(target, data)


class _Tracked(minidom.Element):
    """An element of a document whose ``sources`` note where elements came from: a copy of it
    keeps its origin, and the writer notes the line it writes it on."""

    __slots__ = ()

    def cloneNode(self, deep: bool) -> Any:
        clone = super().cloneNode(deep)
        sources = getattr(self.ownerDocument, "sources", None)
        if sources is not None:
            sources.cloned(self, clone)
        return clone

    def writexml(self, writer: Any, indent: str = "", addindent: str = "", newl: str = "") -> None:
        note = getattr(writer, "note", None)
        if note is not None:
            note(self)
        super().writexml(writer, indent, addindent, newl)


class _Parsed(_Tracked):
    """An element kinfk's parser read (see :meth:`_Builder.start_element_handler`)."""

    __slots__ = ()


class _Element(_Tracked):
    """An element made by a copy: a new attribute is charged before it is made."""

    __slots__ = ()

    def _charge(self, name: str) -> None:
        budget = cast(_Document, self.ownerDocument).budget  # made by one: see createElementNS
        if budget is not None and not self.hasAttribute(name):
            budget.spend(ATTRIBUTE_BYTES)
            budget.output(len(name) + 4)

    def setAttribute(self, attname: str, value: str) -> None:
        self._charge(attname)
        super().setAttribute(attname, value)

    def setAttributeNS(self, namespaceURI: str | None, qualifiedName: str, value: str) -> None:
        self._charge(qualifiedName)
        super().setAttributeNS(namespaceURI, qualifiedName, value)


# Nodes an element may hold (minidom.Element's _child_node_types): what the splice moves without a check.
_CHILD_TYPES = frozenset(
    (
        minidom.Node.ELEMENT_NODE,
        minidom.Node.PROCESSING_INSTRUCTION_NODE,
        minidom.Node.COMMENT_NODE,
        minidom.Node.TEXT_NODE,
        minidom.Node.CDATA_SECTION_NODE,
        minidom.Node.ENTITY_REFERENCE_NODE,
    )
)


def replacer(budget: Budget) -> Callable[..., None]:
    """xacro's ``replace_node(node, by, content_only)`` (``by``'s nodes, or their children, put in
    ``node``'s place) in time linear in the nodes moved. xacro inserts them one by one, and
    minidom's ``insertBefore`` scans the new siblings for its place and the old ones to take the
    node out, so an included file of N elements took time quadratic in N (50,000 took 25 s). Here
    they leave their old parent at once and go into one slice of the new parent's children, with
    the same sibling links ``insertBefore`` would leave. What the splice does not expect (a
    parent that is not an element, a node type an element cannot hold, a node that still has a
    parent) goes through minidom as xacro does it, keeping to the deadline."""

    def replace_node(node: Any, by: Any, content_only: bool = False) -> None:
        parent = node.parentNode
        items = [] if by is None else by if isinstance(by, list) else [by]
        if not _splice(parent, node, items, content_only, budget):
            for item in items:
                for child in list(item.childNodes) if content_only else [item]:
                    budget.tick()
                    parent.insertBefore(child, node)
            parent.removeChild(node)

    return replace_node


def _splice(parent: Any, node: Any, items: list[Any], content_only: bool, budget: Budget) -> bool:
    """``node`` replaced by ``items`` (or their children) in ``parent``; False, with nothing
    changed, when the case is one to leave to minidom."""
    if parent is None or parent.nodeType != minidom.Node.ELEMENT_NODE:
        return False
    if not content_only and any(item.parentNode is not None for item in items):
        return False
    moved = [child for item in items for child in item.childNodes] if content_only else list(items)
    if any(child.nodeType not in _CHILD_TYPES for child in moved):
        return False
    if content_only:
        for item in items:  # their children leave them at once
            del item.childNodes[:]
    kids = parent.childNodes
    at = kids.index(node)
    chain = [kids[at - 1] if at else None, *moved, kids[at + 1] if at + 1 < len(kids) else None]
    for child in moved:
        budget.tick()
        child.parentNode = parent
    for before, after in itertools.pairwise(chain):
        if before is not None:
            before.nextSibling = after
        if after is not None:
            after.previousSibling = before
    kids[at : at + 1] = moved
    node.parentNode = node.previousSibling = node.nextSibling = None
    return True


def evaluator_text(xacro: Any, budget: Budget) -> Callable[[Any, Any], Any]:
    """xacro's ``eval_text(text, symbols)``: the text with its ``${...}`` and ``$(...)`` evaluated,
    a single one's value as it is (typed), several joined as text. Here the joined text is refused
    before it is made when over ``MAX_ITEMS`` characters, and the text of every result is counted
    as the expanded document's (every attribute and text node is evaluated once)."""

    def eval_text(text: str, symbols: Any) -> Any:
        results: list[Any] = []
        at = 0
        while at < len(text):
            kind, match = next(((k, m) for k, p in _TOKENS if (m := p.match(text, at))), ("", None))
            if match is None:
                raise xacro.XacroException("invalid expression: " + text[at:][:200])
            token, at = match.group(0), match.end()
            if kind == "expr":
                results.append(_expression(xacro, token[2:-1], symbols))
            elif kind == "extension":
                results.append(xacro.eval_extension(f"$({xacro.eval_text(token[2:-1], symbols)})"))
            else:
                results.append(token[1:] if kind == "$$" else token)
        if len(results) == 1:
            value = results[0]
            size = text_bytes(value) if isinstance(value, str) else text_size(value)
            if size > MAX_ITEMS and not isinstance(value, str):  # a namespace: str() prints it and its parents
                raise Refused(f"text of more than {MAX_ITEMS} characters")
            budget.output(size)
            return value
        parts = [value if isinstance(value, str) else _text(value) for value in results]
        budget.output(joined_text(parts, budget))
        return "".join(parts)

    return eval_text


def bounded_extension(xacro: Any) -> Callable[[str], Any]:
    """xacro's ``eval_extension("$(...)")``, refused before it runs when its result could be over
    ``MAX_ITEMS`` characters: xacro replaces every ``$(arg a)`` of the text with the argument's
    value, once for each ``$(`` in it, so a text of many of them can be the value many times over."""
    original = xacro.eval_extension
    path_chars = 4096  # what $(find), $(dirname) and $(cwd) give: a path

    def eval_extension(text: str) -> Any:
        values = dict.values(xacro.substitution_args_context.get("arg") or {})
        longest = max((len(str(v)) for v in values), default=0) + path_chars
        if len(text) + text.count("$(") * longest > MAX_ITEMS:
            raise Refused(f"a substitution of more than {MAX_ITEMS} characters")
        return original(text)

    return eval_extension


def _expression(xacro: Any, expression: str, symbols: Any) -> Any:
    try:
        return xacro.safe_eval(xacro.eval_text(expression, symbols), symbols)
    except Exception as err:  # as xacro's: the expression named after the error
        raise xacro.XacroException(exc=err, suffix=f"\nwhen evaluating expression '{expression}'") from err


def _text(value: object) -> str:
    """``str(value)``, refused before it is made when over ``MAX_ITEMS`` characters."""
    if text_size(value) > MAX_ITEMS:
        raise Refused(f"text of more than {MAX_ITEMS} characters")
    return str(value)


def serialise(doc: Any, budget: Budget | None, limit: int, sources: Sources | None = None) -> bytes:
    """``doc.toprettyxml(indent="  ")`` encoded as UTF-8, refused once over ``limit`` bytes; the
    text written is charged to ``budget`` as it is written. With ``sources``, the line each
    element is written on is noted there."""
    out = _Writer(budget, limit, sources)
    doc.writexml(out, "", "  ", "\n")
    data = out.buffer.getvalue()
    if sources is not None:
        sources.written(out.nodes, out.offsets, data)
    return data


class _Writer:
    def __init__(self, budget: Budget | None, limit: int, sources: Sources | None = None) -> None:
        self.budget, self.limit, self.sources = budget, limit, sources
        self.buffer = io.BytesIO()
        self.nodes: list[Any] = []  # the elements written, and the offset each starts at
        self.offsets: list[int] = []
        self.note: Callable[[Any], None] | None = None if sources is None else self._note

    def _note(self, node: Any) -> None:
        self.nodes.append(node)
        self.offsets.append(self.buffer.tell())

    def write(self, text: str) -> None:
        data = text.encode("utf-8")
        if self.buffer.tell() + len(data) > self.limit:
            raise Refused(f"the expanded URDF is over {self.limit} bytes")
        if self.budget is not None:
            self.budget.spend(len(data))
        self.buffer.write(data)
