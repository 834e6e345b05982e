"""Safe XML reading: robot file bytes -> an lxml element tree, or one finding saying why not.

lxml reads the text with entity expansion, DTD loading and network access off and the default
(non-huge) depth and size limits on. Any ``<!DOCTYPE>`` is refused outright: a DTD can declare
entities (billion laughs, XXE) and default attributes that lxml's ``get()`` would apply silently,
and URDF needs none of it. Problems become findings of :mod:`kinfk.catalogue`, never exceptions
from lxml; the few things libxml2 refuses that urdfdom reads are read as urdfdom does, with a
warning, and nothing else is repaired (no recover mode).
"""

from __future__ import annotations

import re

from lxml import etree

from ..catalogue import finding
from ..errors import Finding, Location, URDFSyntaxError
from ..numbers import NUMBERS  # the one number grammar (a number list found in the raw text)
from .findings import Repeats

# Far above any real URDF (the largest of example-robot-data is 210 kB; tests/oracles/test_big_trees.py reads a
# 35 MB tree of 200,000 links). Reading a file peaks at about 50 bytes of memory per byte of it, almost
# all of it libxml2's tree (an element and a text node for each "<x/> "; tests/oracles/test_linear_time.py holds
# it under 64), so one file stays under 4 GiB.
MAX_FILE_BYTES = 64 * 1024 * 1024
_XML_OPTIONS = dict(
    resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False, remove_comments=True, remove_pis=True
)
# kinfk.load's first read of the kinematics (kinfk/urdf/kinematics.py) reads no text between
# elements nor IDs: libxml2 then keeps neither.
_KINEMATICS_OPTIONS = dict(_XML_OPTIONS, remove_blank_text=True, collect_ids=False)
# The XML declaration's version: libxml2 refuses anything but 1.x, TinyXML (urdfdom) ignores it.
_DECLARED_VERSION = re.compile(rb"""(\xef\xbb\xbf)?<\?xml[ \t\r\n]+version[ \t\r\n]*=[ \t\r\n]*(["'])([^"'<>]{0,64})\2""")
_LATE_DECLARATION = re.compile(rb"(\xef\xbb\xbf|)([ \t\r\n]+)(<\?xml[ \t\r\n][^<>]{0,200}\?>)")
_UNDECLARED_PREFIX = re.compile(r"^Namespace prefix (\S+) (?:on|for) ")
_UNDECLARED_URI = "urn:kinfk:undeclared:"  # where kinfk puts a prefix the file never declares
_ROOT_NAME = re.compile(rb"<[^ \t\r\n/>]+")
# A quoted attribute value holding a TAB, CR or LF, anchored at its '=' (the engine looks for '='
# first; a value holds neither its quote nor '<'), the attribute's name just before the '='. The
# run before the first TAB, CR or LF is taken atomically ("(?=(X*))\2", possessive X*+ before
# Python 3.11): a value without one then fails at its quote at once instead of backtracking over
# every character.
_WHITESPACE_VALUE = re.compile(
    rb"""=[ \t\r\n]*(?:"((?=([^"<\t\r\n]*))\2[\t\r\n][^"<]*)"|'((?=([^'<\t\r\n]*))\4[\t\r\n][^'<]*)')"""
)
_NAME_START = frozenset(b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_")  # of an attribute name
_NAME_BYTES = _NAME_START | frozenset(b"0123456789.:-")
_SPACE_BYTES = frozenset(b" \t\r\n")
_SEPARATOR = re.compile(rb"[\t\r\n]")
_SPACE = re.compile(rb"[ \t\r\n]*")  # a regex, not a loop over bytes: a file may start with megabytes of spaces
_DEFAULT_NAMESPACE = re.compile(rb"xmlns ?=")  # a regex: 'b"xmlns=" in data' took 0.08 ms of 110 kB ('=' is everywhere)
_COMMENT = re.compile(rb"<!--.*?-->", re.DOTALL)
_NUMBER_LISTS = {
    "origin": ("xyz", "rpy", "quat_xyzw"),
    "axis": ("xyz",),
    "box": ("size",),
    "mesh": ("scale",),
    "color": ("rgba",),
}


def read_xml(data: bytes, file: str, *, kinematics_only: bool = False) -> tuple[etree._Element, list[Finding]]:
    """The root element of ``data`` and the warnings about its XML (a version other than 1.0,
    undeclared namespace prefixes, a default namespace, NUL bytes after the document), or
    :class:`URDFSyntaxError` with one finding.

    What libxml2 refuses but urdfdom reads is read the way urdfdom reads it, each time with a
    warning: the declaration is read as version 1.0, an undeclared prefix is declared on the root
    element (its elements and attributes then count as a namespaced extension), URDF elements in
    a default namespace lose it, and NUL bytes that only pad the end of the file are left out
    (urdfdom stops at the first NUL). Everything else libxml2 refuses stays refused (no recover
    mode): a NUL anywhere else, or anything but whitespace after or among the padding NULs.
    With ``kinematics_only``, for a reader of elements and attributes alone: whitespace between
    elements is not kept, and the raw-text scan for numbers separated by TABs or line breaks
    (findings only, read the same) is left out.
    """

    def refuse(code: str, line: int, message: str, hint: str = "") -> URDFSyntaxError:
        return URDFSyntaxError(finding(code, Location(file, line, ""), message, hint))

    if len(data) > MAX_FILE_BYTES:
        raise refuse("file-too-large", 0, f"file is {len(data)} bytes", f"expected at most {MAX_FILE_BYTES}")
    if not data.strip():
        raise refuse("xml-invalid", 0, "file is empty", "expected a URDF <robot> document")
    prolog_end = _prolog_end(data)
    if prolog_end is not None and data.startswith(b"<!DOCTYPE", prolog_end):
        line = data.count(b"\n", 0, prolog_end) + 1  # refused before parsing: libxml2 would start expanding entities
        raise refuse("xml-doctype", line, "<!DOCTYPE> is not allowed in URDF (DTDs and entities are refused)", "remove it")
    warnings: list[Finding] = []

    def warn(code: str, line: int, message: str, hint: str) -> None:
        warnings.append(finding(code, Location(file, line, ""), message, hint))

    late = _LATE_DECLARATION.match(data)
    if late:  # the declaration moves to the start; the whitespace after it keeps every line number
        bom, space, declaration = late.groups()
        warn(
            "xml-declaration",
            data.count(b"\n", 0, late.start(3)) + 1,
            "whitespace before the XML declaration",
            "start the file with <?xml",
        )
        data = bom + declaration + space + data[late.end() :]
    declared = _DECLARED_VERSION.match(data)
    if declared and declared.group(3) != b"1.0":
        version = declared.group(3).decode("ascii", "replace")
        warn("xml-declaration", 1, f'XML declaration says version="{version}"', 'write <?xml version="1.0"?>; it is read as 1.0')
        data = data[: declared.start(3)] + b"1.0" + data[declared.end(3) :]
    padding = _trailing_nuls(data)  # only NUL bytes (and whitespace) after the document: read as urdfdom does
    try:
        options = _KINEMATICS_OPTIONS if kinematics_only else _XML_OPTIONS
        root, undeclared = _parse(data if padding is None else data[:padding], prolog_end, options)
    except _RefusedError as refused:  # with padding, broken before the NULs too: what libxml2 says of the whole file
        raise _syntax_error(data, file, refused if padding is None else _refusal(data, prolog_end)) from None
    except ValueError as err:  # e.g. an encoding declaration lxml cannot honour
        raise refuse("xml-invalid", 0, f"not readable XML: {err}") from None
    if padding is not None:
        count = data.count(b"\x00", padding)
        warn(
            "xml-trailing-nul",
            data.count(b"\n", 0, padding) + 1,
            f"{count} NUL byte{'s' if count > 1 else ''} (0x00) after the document",
            f"remove {'them' if count > 1 else 'it'}: XML holds no NUL bytes (libxml2 refuses the file; urdfdom stops at the first)",
        )
        data = data[:padding]
    doc = root.getroottree()
    if doc.docinfo.doctype or doc.docinfo.internalDTD is not None:  # e.g. a UTF-16 file the scan cannot read
        raise refuse("xml-doctype", 1, "<!DOCTYPE> is not allowed in URDF (DTDs and entities are refused)", "remove it")
    for prefix, line in undeclared.items():
        if prefix != "xacro":  # unexpanded xacro has a finding of its own
            warn(
                "xml-namespace-undeclared",
                line,
                f"namespace prefix '{prefix}' is used but never declared; its elements and attributes are read as an extension",
                f'declare it: <robot xmlns:{prefix}="..." ...>',
            )
    if not kinematics_only:  # a finding only: kinfk.load's first read of the kinematics leaves it for the full one
        warnings.extend(_separators(data, file))
    for uri, line in (_drop_default_namespaces(root) if _DEFAULT_NAMESPACE.search(data) else {}).items():
        warn(
            "xml-namespace-default",
            line,
            f'URDF elements in the default namespace "{uri}" are read as plain URDF (as urdfdom reads them)',
            "remove the xmlns attribute; URDF has no namespace",
        )
    return root, warnings


class _RefusedError(Exception):
    """libxml2 refused the text: what it said (this parse's own error log)."""

    def __init__(self, error: etree.XMLSyntaxError, entries: list[etree._LogEntry]) -> None:
        self.error, self.entries = error, [e for e in entries if e.level_name != "WARNING"]


def _parse(data: bytes, prolog_end: int | None, options: dict[str, bool] = _XML_OPTIONS) -> tuple[etree._Element, dict[str, int]]:
    """Parse ``data``. When the only errors are undeclared namespace prefixes, declare them on the
    root element and parse again; returns the root and each such prefix with the line of its
    first use. Raises :class:`_RefusedError`."""
    parser = etree.XMLParser(**options)  # a fresh parser: its error log holds this parse alone
    try:
        return etree.fromstring(data, parser), {}
    except etree.XMLSyntaxError as err:
        refused = _RefusedError(err, list(parser.error_log))
    undeclared: dict[str, int] = {}
    for entry in refused.entries:
        match = _UNDECLARED_PREFIX.match(entry.message or "")
        if entry.type_name != "NS_ERR_UNDEFINED_NAMESPACE" or match is None:
            raise refused
        undeclared.setdefault(match.group(1), entry.line)
    name = _ROOT_NAME.match(data, prolog_end) if prolog_end is not None else None
    if not undeclared or name is None or data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise refused
    declarations = "".join(f' xmlns:{p}="{_UNDECLARED_URI}{p}"' for p in undeclared).encode("ascii")
    fixed = data[: name.end()] + declarations + data[name.end() :]  # on the same line: line numbers stay
    parser = etree.XMLParser(**options)
    try:
        return etree.fromstring(fixed, parser), undeclared
    except etree.XMLSyntaxError as err:
        raise _RefusedError(err, list(parser.error_log)) from None


def _separators(data: bytes, file: str) -> list[Finding]:
    """A number list of a URDF element with a TAB or line break after its first number in the raw
    text (the parser turns them into spaces, so only the bytes show them; urdfdom splits on spaces
    and skips only leading whitespace); all of a file's are one finding. Linear in ``data``: lines
    and comments are counted as the matches move forward, and only the first match is a finding."""
    first: Finding | None = None
    more = Repeats()
    line, counted = 1, 0  # the line at offset ``counted``
    opener, scanned = -1, 0  # the last "<" before offset ``scanned``
    comments = None  # the comments from the first match on, as an iterator moving forward
    comment: tuple[int, int] = (-1, -1)
    for match in _WHITESPACE_VALUE.finditer(data):
        value = match.group(1) if match.group(1) is not None else match.group(3)
        if not _SEPARATOR.search(value.lstrip(b" \t\r\n")):
            continue  # leading whitespace of any kind is skipped by urdfdom too
        at = match.start()
        # the element's "<": the last one before the value, looked for only since the last value
        # (a start tag of a million values is then read once, not once per value)
        found = data.rfind(b"<", scanned, at)
        opener, scanned = (found if found >= 0 else opener), at
        tag = _ROOT_NAME.match(data, opener) if opener >= 0 else None
        element = tag.group()[1:].decode("ascii", "replace") if tag else ""
        lists = _NUMBER_LISTS.get(element)
        attr = _attribute_before(data, at) if lists else ""
        if attr not in (lists or ()) or not NUMBERS.fullmatch(value.decode("ascii", "replace")):
            continue  # not a number list anyway: its own finding says so
        if comments is None:
            comments = (m.span() for m in _COMMENT.finditer(data, _comment_start(data, at)))
        while comment[1] <= at:
            comment = next(comments, (len(data) + 1, len(data) + 1))
        if comment[0] <= at:
            continue  # inside a comment
        line += data.count(b"\n", counted, at)
        counted = at
        if first is not None:
            more.add(line)
            continue
        shown = value.decode("utf-8", "replace").replace("\t", "\\t").replace("\n", "\\n").replace("\r", "\\r")
        message = f'<{element} {attr}="{shown}"> separates numbers with a TAB or line break'
        hint = "urdfdom (ROS, pinocchio) splits numbers on spaces only and refuses the file; use single spaces"
        first = finding("number-separator", Location(file, line, f"<{element}>"), message, hint)
    return [] if first is None else [more.applied(first)]


def _attribute_before(data: bytes, at: int) -> str:
    """The attribute name that ends (maybe followed by whitespace) at offset ``at``, the ``=`` of
    its value ("" if none), looked for at most 100 bytes back: a name starts with a letter or
    '_' and goes on with letters, digits and ``_.:-``. Read backwards byte by byte: a regex
    searched in the window tried every position of it."""
    low, end = max(0, at - 100), at
    while end > low and data[end - 1] in _SPACE_BYTES:
        end -= 1
    start = end
    while start > low and data[start - 1] in _NAME_BYTES:
        start -= 1
    while start < end and data[start] not in _NAME_START:
        start += 1
    return data[start:end].decode("ascii")


def _comment_start(data: bytes, at: int) -> int:
    """Where to look for comments so that the one holding offset ``at`` (if any) is found: the last
    "<!--" before it (a comment holds no "--", so no comment starts inside another)."""
    start = data.rfind(b"<!--", 0, at)
    return max(start, 0)


def _drop_default_namespaces(root: etree._Element) -> dict[str, int]:
    """Take elements in a default (unprefixed) namespace out of it; returns each such namespace
    with the line of its first element. Prefixed elements stay namespaced: they are extensions."""
    found: dict[str, int] = {}
    for el in root.iter():
        tag = el.tag
        if isinstance(tag, str) and tag.startswith("{") and el.prefix is None:
            uri, _, local = tag[1:].partition("}")
            found.setdefault(uri, el.sourceline or 0)
            el.tag = local
    return found


def _trailing_nuls(data: bytes) -> int | None:
    """Where the NUL bytes that end ``data`` start, when they (with whitespace between them) are
    its only NULs and nothing else follows them; None otherwise. urdfdom reads a file's text up to
    its first NUL, so a document padded so (simulator bundles end files with one) loads there."""
    first = data.find(b"\x00")
    if first < 0 or data[first:].strip(b" \t\r\n\x00"):
        return None
    return first


def _refusal(data: bytes, prolog_end: int | None) -> _RefusedError:
    """Why libxml2 refuses ``data``, a file holding a NUL byte (never XML)."""
    try:
        _parse(data, prolog_end)
    except _RefusedError as refused:
        return refused
    raise AssertionError("libxml2 read a NUL byte")


def _syntax_error(data: bytes, file: str, refused: _RefusedError) -> URDFSyntaxError:
    """One finding for XML libxml2 refuses: its line and column, a NUL byte named as such."""
    # The first error that is not an undeclared prefix (those alone are read, see _parse).
    entries = refused.entries
    entry = next((e for e in entries if e.type_name != "NS_ERR_UNDEFINED_NAMESPACE"), entries[0] if entries else None)
    if entry is not None:
        message, line, column = entry.message or "", entry.line, entry.column
    else:
        err = refused.error
        message = re.sub(r", line \d+, column \d+$", "", str(err.msg or err))
        line, column = err.position if err.position else (err.lineno or 0, 0)
    nul = data.find(b"\x00")
    utf16 = data[:2] in (b"\xff\xfe", b"\xfe\xff") or data[1:2] == b"\x00"
    if nul >= 0 and not utf16 and line >= data.count(b"\n", 0, nul) + 1:  # the parser got as far as the NUL
        line = data.count(b"\n", 0, nul) + 1
        column = nul - (data.rfind(b"\n", 0, nul) + 1) + 1
        end = data.rfind(b"</robot>", 0, nul)
        after = ", after </robot>" if end >= 0 and not data[end + 8 : nul].strip() else ""
        message = f"not well-formed XML: a NUL byte (0x00) at column {column}{after}"
        return URDFSyntaxError(
            finding("xml-invalid", Location(file, line, ""), message, "remove it; XML text holds no NUL bytes")
        )
    if "Namespace prefix xacro" in message:
        return URDFSyntaxError(
            finding("xacro-unexpanded", Location(file, line, ""), f"xacro element: {message}", "expand the file with xacro first")
        )
    at = f" at column {column}" if column else ""
    return URDFSyntaxError(finding("xml-invalid", Location(file, line, ""), f"not well-formed XML{at}: {message}"))


def _prolog_end(data: bytes) -> int | None:
    """Offset just after the prolog (the BOM, whitespace, the XML declaration, processing
    instructions and comments): where a ``<!DOCTYPE`` or the root element starts; None when the
    prolog is unterminated (the parser reports it)."""
    at = 3 if data.startswith(b"\xef\xbb\xbf") else 0
    while True:
        at = _SPACE.match(data, at).end()  # type: ignore[union-attr]  # matches the empty string too
        for opener, closer in ((b"<?", b"?>"), (b"<!--", b"-->")):
            if data.startswith(opener, at):
                end = data.find(closer, at + len(opener))
                if end < 0:
                    return None
                at = end + len(closer)
                break
        else:
            return at
