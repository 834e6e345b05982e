"""Safe XML reading and the element-level helpers every URDF reader shares.

lxml reads the text with entity expansion, DTD loading and network access off and the default
(non-huge) depth and size limits on. Any ``<!DOCTYPE>`` is refused outright: a DTD can declare
entities (billion laughs, XXE) and default attributes that lxml's ``get()`` would apply silently,
and URDF needs none of it. Problems become findings of :mod:`kinfk.catalogue`, never exceptions
from lxml; the few things libxml2 refuses that urdfdom reads are read as urdfdom does, with a warning.
"""

from __future__ import annotations

import bisect
import contextlib
import dataclasses
import math
import re
from collections.abc import Hashable, Iterable, Iterator, Sequence

import numpy as np
from lxml import etree

from . import transforms
from .catalogue import finding
from .errors import Finding, Location, URDFSyntaxError

MAX_FILE_BYTES = 256 * 1024 * 1024  # far above any real URDF; keeps memory bounded
XACRO_MARK = re.compile(r"\$\{|\$\(")
_XACRO_EXPRESSION = re.compile(r"\$\{[^}]*\}|\$\([^)]*\)")
KINEMATIC_PARTS = ("origin", "axis", "parent", "child", "mimic")  # a joint's children that decide the poses
_UNIT_TOL = 1e-9  # float noise of exporters that print 17 digits
_NUMBER = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?(?:inf|infinity|nan)"
# A whole attribute of ASCII numbers separated by XML whitespace (float() alone would take '1_0'
# as 10 and Arabic-Indic or fullwidth digits as numbers).
_NUMBERS = re.compile(rf"[ \t\r\n]*(?:(?:{_NUMBER})(?:[ \t\r\n]+(?:{_NUMBER}))*)?[ \t\r\n]*", re.IGNORECASE)
_XML_OPTIONS = dict(
    resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False, remove_comments=True, remove_pis=True
)
# The XML declaration's version: libxml2 refuses anything but 1.x, TinyXML (urdfdom) ignores it.
_DECLARED_VERSION = re.compile(rb"""(\xef\xbb\xbf)?<\?xml[ \t\r\n]+version[ \t\r\n]*=[ \t\r\n]*(["'])([^"'<>]{0,64})\2""")
_UNDECLARED_PREFIX = re.compile(r"^Namespace prefix (\S+) (?:on|for) ")
_UNDECLARED_URI = "urn:kinfk:undeclared:"  # where kinfk puts a prefix the file never declares
_ROOT_NAME = re.compile(rb"<[^ \t\r\n/>]+")
# An attribute whose quoted value holds a TAB, CR or LF (one pass over the bytes, no backtracking
# across values: a value cannot hold its own quote or '<').
_WHITESPACE_VALUE = re.compile(rb"""([A-Za-z_][\w.-]*)[ \t\r\n]*=[ \t\r\n]*(["'])((?:(?!\2)[^<])*?[\t\r\n](?:(?!\2)[^<])*)\2""")
_COMMENT = re.compile(rb"<!--.*?-->", re.DOTALL)
_NEWLINE_IN_VALUE = re.compile(rb"""="[^"<\n]*\n|='[^'<\n]*\n""")
_NUMBER_LISTS = {
    "origin": ("xyz", "rpy", "quat_xyzw"),
    "axis": ("xyz",),
    "box": ("size",),
    "mesh": ("scale",),
    "color": ("rgba",),
}


def read_xml(data: bytes, file: str) -> tuple[etree._Element, list[Finding]]:
    """The root element of ``data`` and the warnings about its XML (a version other than 1.0,
    undeclared namespace prefixes, a default namespace), or :class:`URDFSyntaxError` with one finding.

    What libxml2 refuses but urdfdom reads is read the way urdfdom reads it, each time with a
    warning: the declaration is read as version 1.0, an undeclared prefix is declared on the root
    element (its elements and attributes then count as a namespaced extension), and URDF elements in
    a default namespace lose it. Everything else libxml2 refuses stays refused (no recover mode).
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

    declared = _DECLARED_VERSION.match(data)
    if declared and declared.group(3) != b"1.0":
        version = declared.group(3).decode("ascii", "replace")
        warn("xml-version", 1, f'XML declaration says version="{version}"', 'write <?xml version="1.0"?>; it is read as 1.0')
        data = data[: declared.start(3)] + b"1.0" + data[declared.end(3) :]
    try:
        root, undeclared = _parse(data, prolog_end)
    except _RefusedError as refused:
        raise _syntax_error(data, file, refused) from None
    except ValueError as err:  # e.g. an encoding declaration lxml cannot honour
        raise refuse("xml-invalid", 0, f"not readable XML: {err}") from None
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
    warnings.extend(_separators(data, file))
    for uri, line in (_drop_default_namespaces(root) if b"xmlns=" in data or b"xmlns =" in data else {}).items():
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


def _parse(data: bytes, prolog_end: int | None) -> tuple[etree._Element, dict[str, int]]:
    """Parse ``data``. When the only errors are undeclared namespace prefixes, declare them on the
    root element and parse again; returns the root and each such prefix with the line of its
    first use. Raises :class:`_RefusedError`."""
    parser = etree.XMLParser(**_XML_OPTIONS)  # a fresh parser: its error log holds this parse alone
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
    parser = etree.XMLParser(**_XML_OPTIONS)
    try:
        return etree.fromstring(fixed, parser), undeclared
    except etree.XMLSyntaxError as err:
        raise _RefusedError(err, list(parser.error_log)) from None


def _separators(data: bytes, file: str) -> list[Finding]:
    """A number list of a URDF element with a TAB or line break after its first number in the raw
    text (the parser turns them into spaces, so only the bytes show them; urdfdom splits on spaces
    and skips only leading whitespace); all of a file's are one finding."""
    if b"\t" not in data and b"\r" not in data and not _NEWLINE_IN_VALUE.search(data):
        return []
    found = []
    comments = [(m.start(), m.end()) for m in _COMMENT.finditer(data)]
    for match in _WHITESPACE_VALUE.finditer(data):
        at = bisect.bisect(comments, (match.start(), math.inf)) - 1
        if at >= 0 and comments[at][0] <= match.start() < comments[at][1]:
            continue  # inside a comment
        attr, value = match.group(1).decode("ascii"), match.group(3)
        start = data.rfind(b"<", 0, match.start())
        tag = _ROOT_NAME.match(data, start)
        element = tag.group()[1:].decode("ascii", "replace") if tag else ""
        if attr not in _NUMBER_LISTS.get(element, ()) or not _NUMBERS.fullmatch(value.decode("ascii", "replace")):
            continue  # not a number list anyway: its own finding says so
        if not re.search(rb"[\t\r\n]", value.lstrip(b" \t\r\n")):
            continue  # leading whitespace of any kind is skipped by urdfdom too
        line = data.count(b"\n", 0, match.start(3) + value.find(b"\n") + 1 if b"\n" in value else match.start(3)) + 1
        shown = value.decode("utf-8", "replace").replace("\t", "\\t").replace("\n", "\\n").replace("\r", "\\r")
        message = f'<{element} {attr}="{shown}"> separates numbers with a TAB or line break'
        hint = "urdfdom (ROS, pinocchio) splits numbers on spaces only and refuses the file; use single spaces"
        found.append(finding("number-separator", Location(file, line, f"<{element}>"), message, hint))
    return merge_repeats(found, ["separator"] * len(found))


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
        while at < len(data) and data[at : at + 1] in (b" ", b"\t", b"\r", b"\n"):
            at += 1
        for opener, closer in ((b"<?", b"?>"), (b"<!--", b"-->")):
            if data.startswith(opener, at):
                end = data.find(closer, at + len(opener))
                if end < 0:
                    return None
                at = end + len(closer)
                break
        else:
            return at


class Reader:
    """Collects findings while element-level helpers read numbers, vectors and origins.

    ``kinematic`` is True while a joint's kinematic parts are read (see :meth:`kinematics`): an
    unreadable number there stops loading, elsewhere it does not. ``features`` records the first
    line of each URDF 1.1/1.2 feature the file uses, for the version check.
    """

    def __init__(self, file: str, xacro: bool = True) -> None:
        self.file = file
        self.findings: list[Finding] = []
        self.xacro = xacro  # whether the text may hold xacro at all (else its scans are skipped)
        self.kinematic = False
        self.version = (1, 0)  # the <robot version> being read: URDF 1.1 and 1.2 add attributes
        self.features: dict[str, int] = {}
        self._repeats: dict[int, Hashable] = {}  # index in findings -> cause shared by its repeats

    def report(
        self, code: str, el: etree._Element, element: str, message: str, hint: str = "", *, cause: Hashable = None
    ) -> None:
        """Add a finding of rule ``code`` at ``el``'s line about ``element`` (e.g. ``joint 'elbow'``);
        findings with the same ``cause`` are merged into one by :meth:`merged_findings`."""
        if cause is not None:
            self._repeats[len(self.findings)] = (code, cause)
        location = Location(self.file, el.sourceline or 0, element)
        self.findings.append(finding(code, location, message, hint, kinematic=self.kinematic))

    @contextlib.contextmanager
    def kinematics(self) -> Iterator[None]:
        """Read what follows as part of the kinematics (its errors stop loading)."""
        before, self.kinematic = self.kinematic, True
        try:
            yield
        finally:
            self.kinematic = before

    def merged_findings(self) -> list[Finding]:
        """The findings, each group of repeats of one cause as its first, with a count and lines."""
        keys = [self._repeats.get(i) for i in range(len(self.findings))]
        return merge_repeats(self.findings, keys)

    def feature(self, name: str, el: etree._Element) -> None:
        """Note that the file uses URDF feature ``name`` (e.g. ``quat_xyzw``) at ``el``."""
        self.features.setdefault(name, el.sourceline or 0)

    def scan_xacro(self, root: etree._Element) -> None:
        """One finding per xacro element and per attribute holding ``${...}`` or ``$(...)``; an
        expression repeated over many attributes (``$(arg mesh_dir)`` in every mesh) is one finding."""
        if not self.xacro:
            return
        hint = "kinfk expands xacro itself: name the file .urdf.xacro or pass --xacro (xacro=True in Python)"
        for el in root.iter():
            tag = el.tag if isinstance(el.tag, str) else ""
            if tag.startswith("{") and "xacro" in tag:
                with self.kinematics():  # a macro or include left in place: the robot is not what was meant
                    self.report("xacro-unexpanded", el, f"<xacro:{etree.QName(el).localname}>", "xacro element in URDF", hint)
                continue
            for attr, value in el.attrib.items():
                if XACRO_MARK.search(value):
                    expressions = tuple(_XACRO_EXPRESSION.findall(value)) or (value,)
                    with self.kinematics() if _is_kinematic(el, attr) else contextlib.nullcontext():
                        self.report(
                            "xacro-unexpanded",
                            el,
                            f"<{tag}>",
                            f'{attr}="{value}" is an unexpanded xacro expression',
                            hint,
                            cause=expressions,
                        )

    def floats(self, el: etree._Element, what: str, attr: str, count: int, default: str) -> list[float] | None:
        """``count`` finite numbers from attribute ``attr`` of ``el`` (``default`` when absent)."""
        text = el.get(attr)
        if text is None:
            text = default
        elif self.xacro and XACRO_MARK.search(text):
            return None  # reported once by scan_xacro
        if _NUMBERS.fullmatch(text):
            values = [float(w) for w in text.split()]  # only XML whitespace is left to split on
        else:
            self.report(
                "number-invalid",
                el,
                what,
                f'<{el.tag} {attr}="{text}"> is not a list of numbers',
                f"expected {count} number{'s' if count > 1 else ''}",
            )
            return None
        if len(values) != count:
            self.report("vector-size", el, what, f'<{el.tag} {attr}="{text}"> has {len(values)} numbers', f"expected {count}")
            return None
        if not all(map(math.isfinite, values)):  # inf, -inf or NaN
            self.report("number-not-finite", el, what, f'<{el.tag} {attr}="{text}"> is not finite', "expected finite numbers")
            return None
        if count == 1 and text != text.rstrip():  # (a list's TABs and line breaks are found in the raw text)
            self.report(
                "number-separator",
                el,
                what,
                f'<{el.tag} {attr}="{text}"> has spaces after the number',
                "urdfdom (ROS, pinocchio) refuses a number followed by spaces; remove them",
                cause="separator",
            )
        return values

    def number(self, el: etree._Element, what: str, attr: str, required: bool, default: float = 0.0) -> float | None:
        """One finite number; a missing required attribute is reported and None returned."""
        if el.get(attr) is None:
            if required:
                self.report("attribute-missing", el, what, f"<{el.tag}> has no {attr}", f'expected <{el.tag} {attr}="...">')
                return None
            return default
        values = self.floats(el, what, attr, 1, "")
        return values[0] if values else None

    def origin(self, el: etree._Element | None, what: str) -> np.ndarray | None:
        """C = [R xyz; 0 0 0 1] of an ``<origin>`` (identity when absent), R from ``rpy`` or, in a
        file of version 1.1 or later, ``quat_xyzw`` (as urdfdom reads it); None if malformed."""
        if el is None:
            return np.eye(4)
        xyz = self.floats(el, what, "xyz", 3, "0 0 0")
        if el.get("quat_xyzw") is None:
            rpy = self.floats(el, what, "rpy", 3, "0 0 0")
            return None if xyz is None or rpy is None else transforms.from_xyz_rpy(xyz, rpy)
        self.feature("quat_xyzw", el)
        if self.version < (1, 1):  # urdfdom reads quat_xyzw from version 1.1 on, and ignores it before
            rpy = self.floats(el, what, "rpy", 3, "0 0 0")
            return None if xyz is None or rpy is None else transforms.from_xyz_rpy(xyz, rpy)
        if el.get("rpy") is not None:
            self.report(
                "origin-rpy-and-quat",
                el,
                what,
                f'<origin> has both rpy="{el.get("rpy")}" and quat_xyzw="{el.get("quat_xyzw")}"',
                "give the rotation once: rpy or quat_xyzw",
            )
            return None
        quat = self.floats(el, what, "quat_xyzw", 4, "")
        if xyz is None or quat is None:
            return None
        norm = math.hypot(*quat)
        if norm == 0.0:
            self.report(
                "quat-zero",
                el,
                what,
                f'<origin quat_xyzw="{el.get("quat_xyzw")}"> has zero length',
                "expected a unit quaternion x y z w",
            )
            return None
        if not_unit(norm, el.get("quat_xyzw", "")):
            self.report(
                "quat-not-unit",
                el,
                what,
                f'<origin quat_xyzw="{el.get("quat_xyzw")}"> has length {length_text(norm)}',
                "it is normalised; write a unit quaternion",
            )
        return transforms.from_xyz_quat_xyzw(xyz, quat)


def rounding(texts: Iterable[str]) -> float:
    """How far the numbers written as ``texts`` may be from what their author computed: the
    Euclidean norm of half a unit in the last written digit of each (an integer is exact)."""
    return math.hypot(*(_half_unit(word) for text in texts for word in text.split()))  # hypot: no overflow


def _half_unit(word: str) -> float:
    mantissa, _, exponent = word.lower().partition("e")
    if "." not in mantissa:
        return 0.0
    try:
        return 0.5 * 10.0 ** (int(exponent or 0) - len(mantissa.partition(".")[2]))
    except OverflowError:  # "1.5e999" is refused as not finite elsewhere; here it is just huge
        return math.inf


def not_unit(norm: float, text: str) -> bool:
    """Whether a vector written as ``text`` has a length ``norm`` further from 1 than rounding each
    number to the digits it is written with explains (``0.707107 0.707107 0`` is unit, and so is
    ``0 0 1.0000000000000002``; ``0 0 2`` is not). The length moves by at most the vector's own
    rounding (triangle inequality)."""
    return abs(norm - 1.0) > rounding([text]) + _UNIT_TOL


def length_text(norm: float) -> str:
    """A length near 1 with the digits that show how far from 1 it is (never "1")."""
    off = abs(norm - 1.0)
    digits = max(6, math.ceil(-math.log10(off)) + 2) if off > 0 else 17
    return f"{norm:.{min(digits, 17)}g}"


def merge_repeats(findings: Sequence[Finding], causes: Sequence[Hashable]) -> list[Finding]:
    """``findings`` with each group that shares a cause (not None) merged into its first finding,
    whose message then counts the others and names their first lines."""
    groups: dict[Hashable, list[int]] = {}
    for i, cause in enumerate(causes):
        if cause is not None:
            groups.setdefault(cause, []).append(i)
    merged: list[Finding] = []
    for i, f in enumerate(findings):
        group = groups.get(causes[i]) if causes[i] is not None else None
        if group is None or len(group) == 1:
            merged.append(f)
        elif group[0] == i:
            lines = sorted({findings[k].location.line for k in group[1:]})
            shown = ", ".join(map(str, lines[:5])) + (", ..." if len(lines) > 5 else "")
            more = len(group) - 1
            text = f"{f.message} (and {more} more like it{', lines ' + shown if shown != '0' else ''})"
            merged.append(dataclasses.replace(f, message=text))
    return merged


def _is_kinematic(el: etree._Element, attr: str) -> bool:
    """Whether attribute ``attr`` of ``el`` is part of the kinematics: a link's or joint's name, a
    joint's type, or anything in a joint's origin, axis, parent, child or mimic."""
    tag = el.tag
    parent = el.getparent()
    if tag in ("link", "joint") and parent is not None and parent.tag == "robot":
        return attr in ("name", "type")
    return tag in KINEMATIC_PARTS and parent is not None and parent.tag == "joint"


def children_by_tag(el: etree._Element) -> dict[str, etree._Element]:
    """The first child of each tag (one pass instead of a find() per tag)."""
    parts: dict[str, etree._Element] = {}
    for sub in el:
        if isinstance(sub.tag, str):
            parts.setdefault(sub.tag, sub)
    return parts


def may_hold_xacro(data: bytes) -> bool:
    """Whether the raw text has any of xacro's marks (a cheap test that spares the full scan)."""
    return b"${" in data or b"$(" in data or b"xacro:" in data  # not xmlns:xacro=, which generated URDFs keep
