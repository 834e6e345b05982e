"""The kinematics of a plainly written URDF, read in one pass: what :func:`kinfk.load` needs to pose.

:func:`read_kinematics` reads only the robot's name, its link names and its joints, and only when
every value there is written the plain way exporters write them (``xyz="0 0.1 0"``, a known joint
type, the usual attributes present). Then the full reader (:mod:`kinfk.urdf.reader`) would read
the same joints and find no blocking error: it leaves the file loadable with these kinematics,
its other findings (inertials, geometry, materials, unknown attributes) not touching them. In any
other case it returns None and the full reader decides, with every finding. So a robot is posed
before its non-kinematic parts are checked, and those checks run when ``robot.findings`` or
``robot.model`` is first read (:class:`DeferredModel`); the tests and ``scripts/compare_load.py``
hold the two readers to the same model on every real file.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from lxml import etree

from .. import transforms
from ..model import JOINT_TYPES, Joint, Limit, Link, Mimic, RobotModel
from .document import IDENTITY, X_AXIS, children_by_tag, may_hold_xacro, plain_floats
from .safexml import read_xml
from .tree import build_model

if TYPE_CHECKING:
    from .robot_text import RobotText

_BOUNDED = ("revolute", "prismatic")


class _NotPlainError(Exception):
    """A value the full reader must read (it may report it, refuse the file or read it otherwise)."""


class DeferredModel:
    """The full model of ``text``, read by the full reader the first time :meth:`read` is asked
    (when a robot's findings, links' contents or materials are), and kept: a robot and its
    copies (``with_settings``) share one. Pickles as its text."""

    def __init__(self, text: RobotText) -> None:
        self.text = text
        self._model: RobotModel | None = None  # two threads asking first may both read: the same model

    def read(self) -> RobotModel:
        """The full model, with every finding (the same as :func:`kinfk.urdf.parse` of the text)."""
        if self._model is None:
            from .reader import parse

            self._model = parse(self.text.data, self.text.label, False, self.text.sources)
        return self._model

    def __reduce__(self) -> tuple[type[DeferredModel], tuple[RobotText]]:
        return DeferredModel, (self.text,)


def read_plain(text: RobotText) -> tuple[RobotModel, DeferredModel] | None:
    """:func:`read_kinematics` of URDF text and the text to read the rest from, or None. Raises
    :class:`~kinfk.URDFSyntaxError` for text that is not safe, well-formed XML, as
    :func:`kinfk.urdf.parse` does."""
    root, _ = read_xml(text.data, text.label, kinematics_only=True)  # the XML's warnings are the full reader's to give
    model = read_kinematics(text.data, text.label, root)
    return None if model is None else (model, DeferredModel(text))


def read_kinematics(data: bytes, file: str, root: etree._Element) -> RobotModel | None:
    """The kinematic model of the parsed document ``root`` (of ``data``): joints, joint names,
    mimics and the tree, links with their names and lines only, no findings and no materials; or
    None when a value is not plainly written, so that only the full reader can say what it means."""
    if root.tag != "robot" or root.get("version") not in (None, "1.0", "1.1", "1.2"):
        return None
    name = root.get("name")
    if not name or not name.strip() or may_hold_xacro(data, root):
        return None
    links: list[Link] = []
    elements: list[etree._Element] = []
    for el in root:
        tag = el.tag
        if tag == "link":
            link = el.get("name")
            if not link:
                return None
            links.append(Link(link, el.sourceline or 0))
        elif tag == "joint":
            elements.append(el)
    if not links:
        return None
    plain = _Plain()
    try:
        joints = [plain.joint(el) for el in elements]
    except _NotPlainError:
        return None
    model, findings = build_model(name, file, links, joints)
    if model is None or any(f.blocking for f in findings):
        return None
    return model


class _Plain:
    """Reads plainly written values (:func:`~kinfk.urdf.document.plain_floats`), each text once
    (files repeat "0 0 0" and "0 0 1"); anything else raises :class:`_NotPlainError`."""

    def __init__(self) -> None:
        self.origins: dict[tuple[str | None, str | None], np.ndarray] = {}
        self.values: dict[tuple[str, int], tuple[float, ...]] = {}
        self.axes: dict[str, np.ndarray] = {}  # shared: each Joint copies its arrays

    def joint(self, el: etree._Element) -> Joint:
        name, jtype = el.get("name"), el.get("type")
        if not name or jtype not in JOINT_TYPES:
            raise _NotPlainError
        parts = children_by_tag(el)
        origin_el, axis_el, limit_el, mimic_el = parts.get("origin"), parts.get("axis"), parts.get("limit"), parts.get("mimic")
        origin = IDENTITY if origin_el is None else self.origin(origin_el)
        axis = X_AXIS if axis_el is None or jtype in ("fixed", "floating") else self.axis(axis_el)
        if limit_el is None:
            if jtype in _BOUNDED:
                raise _NotPlainError  # reported (limit-missing) and read as unbounded: the full reader says so
            limit = None
        else:
            limit = self.limit(limit_el, jtype)
        mimic = None if mimic_el is None else self.mimic(mimic_el)
        parent, child = _link(parts.get("parent")), _link(parts.get("child"))
        return Joint.read(name, jtype, parent, child, origin, axis, limit, mimic, el.sourceline or 0)

    def origin(self, el: etree._Element) -> np.ndarray:
        if el.get("quat_xyzw") is not None:
            raise _NotPlainError  # read by version, and reported where ignored
        key = (el.get("xyz"), el.get("rpy"))
        origin = self.origins.get(key)
        if origin is None:
            xyz, rpy = key
            origin = transforms.from_xyz_rpy(self.floats(xyz, 3, "0 0 0"), self.floats(rpy, 3, "0 0 0"))
            self.origins[key] = origin
        return origin

    def axis(self, el: etree._Element) -> np.ndarray:
        text = el.get("xyz") or ""
        axis = self.axes.get(text)
        if axis is None:
            xyz = self.floats(text, 3, "")
            if math.hypot(*xyz) != 1.0:
                raise _NotPlainError  # zero (refused) or normalised with a finding: the full reader's
            axis = self.axes[text] = np.array(xyz)
        return axis

    def mimic(self, el: etree._Element) -> Mimic:
        leader = el.get("joint")
        if leader is None:
            raise _NotPlainError
        multiplier, offset = self.number(el, "multiplier", 1.0), self.number(el, "offset", 0.0)
        return Mimic(leader, multiplier, offset, el.sourceline or 0)

    def limit(self, el: etree._Element, jtype: str) -> Limit:
        if el.get("effort") is None or el.get("velocity") is None:
            raise _NotPlainError  # reported, and read as 0
        if el.get("acceleration") is not None or el.get("deceleration") is not None or el.get("jerk") is not None:
            raise _NotPlainError  # read by version
        if jtype not in _BOUNDED:
            return Limit(None, None, self.number(el, "effort", 0.0) or 0.0, self.number(el, "velocity", 0.0) or 0.0)
        texts = (el.get("lower"), el.get("upper"), el.get("effort"), el.get("velocity"))
        if texts[0] is None or texts[1] is None:
            raise _NotPlainError  # reported, and read as 0
        # One match for the four: each attribute holds one plain number exactly when the joined text
        # is four (an empty one leaves two spaces in a row, a list of two makes five or more).
        lower, upper, effort, velocity = self.floats(" ".join(texts), 4, "")
        if lower > upper:
            raise _NotPlainError  # reported, and read as no limit
        return Limit(lower, upper, effort or 0.0, velocity or 0.0)

    def number(self, el: etree._Element, attr: str, default: float) -> float:
        text = el.get(attr)
        return default if text is None else self.floats(text, 1, "")[0]

    def floats(self, text: str | None, count: int, default: str) -> tuple[float, ...]:
        """``count`` numbers of ``text`` (``default`` when absent), as the full reader reads them."""
        key = (default if text is None else text, count)
        values = self.values.get(key)
        if values is None:
            values = plain_floats(key[0], count)
            if values is None:
                raise _NotPlainError
            self.values[key] = values
        return values


def _link(el: etree._Element | None) -> str:
    link: str | None = None if el is None else el.get("link")
    if not link:
        raise _NotPlainError
    return link
