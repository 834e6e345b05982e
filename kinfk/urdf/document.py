"""The element-level helpers every URDF reader shares: numbers, vectors and origins read into
findings (never exceptions), and which parts of a file are its kinematics."""

from __future__ import annotations

import contextlib
import math
import re
from collections.abc import Hashable

import numpy as np
from lxml import etree

from .. import transforms
from ..catalogue import finding
from ..errors import Finding, Location
from ..numbers import NUMBERS, PLAIN_NUMBERS, not_unit
from .findings import Findings, Repeats

XACRO_MARK = re.compile(r"\$\{|\$\(")
_XACRO_EXPRESSION = re.compile(r"\$\{[^}]*\}|\$\([^)]*\)")
KINEMATIC_PARTS = ("origin", "axis", "parent", "child", "mimic")  # a joint's children that decide the poses
MAX_NUMBER_TEXT = 1000  # characters of a number attribute: four 17-digit numbers take 100
_SEPARATOR_REFERENCE = re.compile(r"[\t\r\n]")  # in a parsed value: written as &#9; &#10; &#13;
IDENTITY = np.eye(4)  # an absent <origin>; read-only, as origins are shared (see Reader._origins)
IDENTITY.setflags(write=False)
X_AXIS = np.array([1.0, 0.0, 0.0])  # URDF's default axis; shared read-only (Joint copies its arrays)
X_AXIS.setflags(write=False)


class Reader:
    """Collects findings while element-level helpers read numbers, vectors and origins.

    ``kinematic`` is True while a joint's kinematic parts are read (see :meth:`kinematics`): an
    unreadable number there stops loading, elsewhere it does not. ``features`` records the first
    line of each URDF 1.1/1.2 feature the file uses, for the version check.
    """

    def __init__(self, file: str, xacro: bool = True) -> None:
        self.file = file
        self.findings = Findings()
        self._repeats: dict[Hashable, Repeats] = {}  # (code, kinematic, cause) -> where its repeats are counted
        self._over: dict[tuple[str, bool], Repeats] = {}  # (code, kinematic) past the limit -> where it is counted
        self.xacro = xacro  # whether the text may hold xacro at all (else its scans are skipped)
        self.kinematic = False
        self.version = (1, 0)  # the <robot version> being read: URDF 1.1 and 1.2 add attributes
        self.declared: str | None = "declares no version (1.0)"  # how messages say it; None: a version refused
        self.features: dict[str, int] = {}
        self._valid: dict[tuple[str, int], tuple[float, ...]] = {}  # number texts read without a finding
        # C of each <origin xyz rpy> text pair read: files repeat rpy="0 0 0" xyz="0 0 0" hundreds of
        # times. Keyed by text, not value (0.0 == -0.0); shared safely: the model values copy their arrays.
        self._origins: dict[tuple[str | None, str | None], np.ndarray] = {}

    def report(
        self, code: str, el: etree._Element, element: str, message: str, hint: str = "", *, cause: Hashable = None
    ) -> None:
        """Add a finding of rule ``code`` at ``el``'s line about ``element`` (e.g. ``joint 'elbow'``);
        findings with the same ``cause`` are merged into one by :meth:`merged_findings`."""
        self.report_line(code, el.sourceline or 0, element, message, hint, cause=cause)

    def report_line(self, code: str, line: int, element: str, message: str, hint: str = "", *, cause: Hashable = None) -> None:
        """:meth:`report` for a finding located by its line. A repeat of a cause already reported,
        or a finding of a rule past :data:`~kinfk.urdf.findings.MAX_PER_RULE`, is only counted
        (3,000,000 ``<x/>`` in one file build one finding)."""
        key = (code, self.kinematic, cause)  # (code, kinematic) decides the finding's blocking, so its group
        if cause is not None:
            repeats = self._repeats.get(key)
            if repeats is not None:
                repeats.add(line)
                return
        over = self._over.get(key[:2])
        if over is not None:
            over.add(line)
            return
        made = finding(code, Location(self.file, line, element), message, hint, kinematic=self.kinematic)
        counted = self.findings.add(made, cause)
        full = self.findings.over(made)
        if full is not None:
            self._over[key[:2]] = full
        elif counted is not None:
            self._repeats[key] = counted

    def wants(self, code: str) -> bool:
        """Whether a finding of ``code`` reported now would be shown on its own, not only counted:
        a hint that costs work (a "did you mean") is not worth it otherwise."""
        return (code, self.kinematic) not in self._over

    def kinematics(self) -> contextlib.AbstractContextManager[None]:
        """Read what follows as part of the kinematics (its errors stop loading)."""
        return _Kinematics(self)

    def merged_findings(self) -> list[Finding]:
        """The findings, each group of repeats of one cause as its first, with a count and lines."""
        return self.findings.merged()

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

    def floats(self, el: etree._Element, what: str, attr: str, count: int, default: str) -> tuple[float, ...] | None:
        """``count`` finite numbers from attribute ``attr`` of ``el`` (``default`` when absent)."""
        text = el.get(attr)
        if text is None:
            text = default
        known = self._valid.get((text, count))
        if known is not None:  # files repeat "0 0 0" and "1" thousands of times; a valid text stays valid
            return known
        if len(text) > MAX_NUMBER_TEXT:  # bounds time and memory: no URDF vector is that long
            self.report(
                "number-too-long",
                el,
                what,
                f'<{el.tag} {attr}="{text[:40]}..."> is {len(text)} characters long',
                f"expected {count} number{'s' if count > 1 else ''}; kinfk reads at most {MAX_NUMBER_TEXT} characters",
            )
            return None
        read = plain_floats(text, count)  # the usual case, as the general path below reads it
        if read is not None:
            self._valid[(text, count)] = read
            return read
        if self.xacro and XACRO_MARK.search(text):
            return None  # reported once by scan_xacro
        if NUMBERS.fullmatch(text):
            values = tuple(float(w) for w in text.split())  # only XML whitespace is left to split on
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
        elif count > 1 and _SEPARATOR_REFERENCE.search(text.lstrip(" \t\r\n")):  # raw TABs became spaces: a &#9; did not
            self.report(
                "number-separator",
                el,
                what,
                f'<{el.tag} {attr}="{text.encode("unicode_escape").decode()}"> separates numbers with a TAB or line break',
                "urdfdom (ROS, pinocchio) splits numbers on spaces only and refuses the file; use single spaces",
                cause="separator",
            )
        else:
            self._valid[(text, count)] = values
        return values

    def number(self, el: etree._Element, what: str, attr: str, required: bool, default: float = 0.0) -> float | None:
        """One finite number; a missing required attribute is reported and None returned."""
        text = el.get(attr)
        if text is None:
            if required:
                self.report("attribute-missing", el, what, f"<{el.tag}> has no {attr}", f'expected <{el.tag} {attr}="...">')
                return None
            return default
        known = self._valid.get((text, 1))
        if known is not None:
            return known[0]
        read = plain_floats(text, 1)  # what floats() does first
        if read is not None:
            self._valid[(text, 1)] = read
            return read[0]
        values = self.floats(el, what, attr, 1, "")
        return values[0] if values else None

    def origin(self, el: etree._Element | None, what: str) -> np.ndarray | None:
        """C = [R xyz; 0 0 0 1] of an ``<origin>`` (identity when absent), R from ``rpy`` or, in a
        file of version 1.1 or later, ``quat_xyzw`` (as urdfdom reads it); None if malformed.
        Read-only: one array serves every origin written alike."""
        if el is None:
            return IDENTITY
        quat = el.get("quat_xyzw")
        key = (el.get("xyz"), el.get("rpy"))
        origin = self._origins.get(key) if quat is None else None
        if origin is not None:  # both texts were read before without a finding: they would be again
            return origin
        xyz = self.floats(el, what, "xyz", 3, "0 0 0")
        if quat is None:
            rpy = self.floats(el, what, "rpy", 3, "0 0 0")
            if xyz is None or rpy is None:
                return None
            origin = self._origins[key] = transforms.from_xyz_rpy(xyz, rpy)
            origin.setflags(write=False)
            return origin
        if self.version < (1, 1) and self.kinematic and self.declared:  # a joint's: the poses are not what the file says
            self.report(
                "joint-quat-ignored",
                el,
                what,
                f'<origin quat_xyzw="{el.get("quat_xyzw")}"> is ignored: the file {self.declared}, and urdfdom reads'
                " quat_xyzw from URDF 1.1 on, so the joint's rotation is rpy's (kinfk reads it so too)",
                '<robot version="1.1"> if the quaternion is meant, else remove it',
                cause=("quat", el.get("quat_xyzw")),
            )
        else:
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


def plain_floats(text: str, count: int) -> tuple[float, ...] | None:
    """The ``count`` finite numbers of ``text`` when it is written the plain way exporters write it
    (:data:`~kinfk.numbers.PLAIN_NUMBERS`: single spaces, no more than :data:`MAX_NUMBER_TEXT`
    characters), else None: what every reader of URDF numbers tries first (``count`` 1, 3 or 4)."""
    plain = PLAIN_NUMBERS.get(count)
    if plain is None or len(text) > MAX_NUMBER_TEXT or not plain.fullmatch(text):
        return None
    values = tuple(map(float, text.split(" ")))
    return values if all(map(math.isfinite, values)) else None  # "1e999" is not


class _Kinematics(contextlib.AbstractContextManager[None]):
    """What :meth:`Reader.kinematics` returns: a class, not a generator (it runs for every joint)."""

    def __init__(self, reader: Reader) -> None:
        self.reader = reader
        self.before = reader.kinematic

    def __enter__(self) -> None:
        self.before, self.reader.kinematic = self.reader.kinematic, True

    def __exit__(self, *exc: object) -> None:
        self.reader.kinematic = self.before


def length_text(norm: float) -> str:
    """A length near 1 with the digits that show how far from 1 it is (never "1")."""
    off = abs(norm - 1.0)
    digits = max(6, math.ceil(-math.log10(off)) + 2) if off > 0 else 17
    return f"{norm:.{min(digits, 17)}g}"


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
        tag = sub.tag
        if tag not in parts and tag.__class__ is str:
            parts[tag] = sub
    return parts


def may_hold_xacro(data: bytes, root: etree._Element) -> bool:
    """Whether the raw text has any of xacro's marks (a cheap test that spares the full scan) where
    they can reach the tree ``root`` parsed from it: marks only in comments, as xacro leaves them in
    the URDFs it generates (most generated files among the real ones swept), cannot."""
    marks = b"$" in data and (b"${" in data or b"$(" in data)  # memchr first: "${" alone is a slow search
    if not (marks or b"xacro:" in data):  # not xmlns:xacro=, which generated URDFs keep
        return False
    return not _marks_only_in_comments(data, root)


_DECLARATION = re.compile(rb"[ \t\r\n]*<\?xml[ \t\r\n][^>]*>")
_PLAIN_ENCODING = re.compile(rb"""encoding[ \t\r\n]*=[ \t\r\n]*(["'])(?:utf-8|us-ascii|ascii)\1""", re.IGNORECASE)
_NAMESPACE_DECLARATION = re.compile(rb"""xmlns(?::[^ \t\r\n=]*)?[ \t\r\n]*=[ \t\r\n]*(?:"([^"]*)"|'([^']*)')""")
_XML_NAMESPACE = "http://www.w3.org/XML/1998/namespace"
_MARK = re.compile(rb"\$[{(]")


def _marks_only_in_comments(data: bytes, root: etree._Element) -> bool:
    """Whether no element or attribute of ``root`` can hold a xacro mark or be a xacro element, as
    the text shows: its bytes are its characters (ASCII, not UTF-16, no other encoding declared, no
    character reference that could make a '$'), only comments hold "<!--" (no CDATA section, no
    processing instruction but the XML declaration), every "${" and "$(" is inside a comment, and
    no element in a namespace has "xacro" in its tag. When in doubt it says False (the full scan runs).
    Single-byte tests come first: they run as memchr, a two-byte search does not."""
    if not data.isascii() or b"\x00" in data:
        return False
    if (b"&" in data and b"&#" in data) or (b"[" in data and b"<![" in data):
        return False
    after = 0
    if b"?" in data:
        declaration = _DECLARATION.match(data)
        if declaration is not None:
            if b"encoding" in declaration.group() and not _PLAIN_ENCODING.search(declaration.group()):
                return False
            after = declaration.end()
        if data.find(b"?", after) >= 0 and data.find(b"<?", after) >= 0:
            return False
    comment = (0, 0)  # the comment that held the last mark, or where to look for the next one
    for mark in _MARK.finditer(data):  # a regex: a file of a million '$' is searched at C speed
        at = mark.start()
        if not comment[0] <= at < comment[1]:
            found = _comment_at(data, at, comment[1])
            if found is None:
                return False
            comment = found
    uris = {_XML_NAMESPACE, *(v for v in root.nsmap.values() if v)}
    for match in _NAMESPACE_DECLARATION.finditer(data):  # the elements' namespaces are declared here or on the root
        uri = match.group(1) if match.group(1) is not None else match.group(2)
        if any(c in uri for c in (b"&", b"{", b"}", b"\t", b"\r", b"\n")):  # not compared as written
            return False
        uris.add(uri.decode("ascii"))
    return not any("xacro" in el.tag for el in root.iter(*(f"{{{uri}}}*" for uri in uris)))


def _comment_at(data: bytes, at: int, after: int) -> tuple[int, int] | None:
    """The comment holding offset ``at`` as (start, end), None if ``at`` is in none: after the last
    "<!--" before it and before that comment's first "-->" (a comment holds no "--"). ``after`` is
    where the last comment found ends: none starts before it, so the search stops there and the
    scan of a file reads each byte a bounded number of times."""
    start = data.rfind(b"<!--", after, at)
    if start < 0:
        return None
    end = data.find(b"-->", start + 4)
    return (start, end + 3) if end > at else None
