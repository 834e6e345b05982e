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
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from lxml import etree

from .. import transforms
from ..model import JOINT_TYPES, Joint, Limit, Link, Mimic, RobotModel
from ..numbers import PLAIN_NUMBERS
from .document import MAX_NUMBER_TEXT, children_by_tag, may_hold_xacro
from .safexml import read_xml
from .tree import build_model

if TYPE_CHECKING:
    from .xacro.located import SourceMap

_ONE, _THREE, _FOUR = PLAIN_NUMBERS[1], PLAIN_NUMBERS[3], PLAIN_NUMBERS[4]
_SIX = re.compile(f"{_THREE.pattern} {_THREE.pattern}")  # an origin's xyz and rpy, joined by a space
_IDENTITY = np.eye(4)
_IDENTITY.setflags(write=False)
_X_AXIS = np.array([1.0, 0.0, 0.0])
_X_AXIS.setflags(write=False)
_BOUNDED = ("revolute", "prismatic")


class _NotPlainError(Exception):
    """A value the full reader must read (it may report it, refuse the file or read it otherwise)."""


@dataclass(frozen=True)
class DeferredModel:
    """The text a robot was read from, for the full reader to read again when its findings, links'
    contents or materials are first asked for (:meth:`read`): its bytes, the name messages use,
    and xacro's source map."""

    data: bytes
    file: str
    sources: SourceMap | None = None

    def read(self) -> RobotModel:
        """The full model, with every finding (the same as :func:`kinfk.urdf.parse` of the text)."""
        from .reader import parse

        return parse(self.data, self.file, False, self.sources)


def read_plain(data: bytes, file: str, sources: SourceMap | None = None) -> tuple[RobotModel, DeferredModel] | None:
    """:func:`read_kinematics` of URDF text (``file`` and ``sources`` as for
    :func:`kinfk.urdf.parse`) and the text to read the rest from, or None. Raises
    :class:`~kinfk.URDFSyntaxError` for text that is not safe, well-formed XML, as ``parse`` does."""
    root, _ = read_xml(data, file, kinematics_only=True)  # the XML's warnings are the full reader's to give
    model = read_kinematics(data, file, root)
    return None if model is None else (model, DeferredModel(data, file, sources))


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
    """Reads plainly written values, each text once (files repeat "0 0 0" and "0 0 1")."""

    def __init__(self) -> None:
        self.origins: dict[tuple[str | None, str | None], np.ndarray] = {}
        self.numbers: dict[str, float] = {}
        self.vectors: dict[str, tuple[float, float, float]] = {}
        self.axes: dict[str, np.ndarray] = {}  # shared: each Joint copies its arrays

    def joint(self, el: etree._Element) -> Joint:
        name, jtype = el.get("name"), el.get("type")
        if not name or jtype not in JOINT_TYPES:
            raise _NotPlainError
        parts = children_by_tag(el)
        origin_el, axis_el, limit_el, mimic_el = parts.get("origin"), parts.get("axis"), parts.get("limit"), parts.get("mimic")
        origin = _IDENTITY if origin_el is None else self.origin(origin_el)
        axis = _X_AXIS if axis_el is None or jtype in ("fixed", "floating") else self.axis(axis_el)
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
            text = f"{xyz} {rpy}" if xyz is not None and rpy is not None else None
            if text is not None and _short(xyz, rpy) and _SIX.fullmatch(text):  # both written (the usual case): one match
                x, y, z, roll, pitch, yaw = map(float, text.split(" "))
                if not all(map(math.isfinite, (x, y, z, roll, pitch, yaw))):
                    raise _NotPlainError
                origin = transforms.from_xyz_rpy((x, y, z), (roll, pitch, yaw))
            else:
                origin = transforms.from_xyz_rpy(self.vector(xyz), self.vector(rpy))
            self.origins[key] = origin
        return origin

    def axis(self, el: etree._Element) -> np.ndarray:
        text = el.get("xyz") or ""
        axis = self.axes.get(text)
        if axis is None:
            xyz = self.vector(text)
            if math.hypot(*xyz) != 1.0:
                raise _NotPlainError  # zero (refused) or normalised with a finding: the full reader's
            axis = self.axes[text] = np.array(xyz)
        return axis

    def mimic(self, el: etree._Element) -> Mimic:
        leader = el.get("joint")
        if leader is None:
            raise _NotPlainError
        return Mimic(leader, self.number(el.get("multiplier"), 1.0), self.number(el.get("offset"), 0.0), el.sourceline or 0)

    def limit(self, el: etree._Element, jtype: str) -> Limit:
        get = el.get
        effort, velocity = get("effort"), get("velocity")
        if effort is None or velocity is None:
            raise _NotPlainError  # reported, and read as 0
        if get("acceleration") is not None or get("deceleration") is not None or get("jerk") is not None:
            raise _NotPlainError  # read by version
        if jtype not in _BOUNDED:
            return Limit(None, None, self.number(effort, 0.0) or 0.0, self.number(velocity, 0.0) or 0.0)
        lower, upper = get("lower"), get("upper")
        if lower is None or upper is None:
            raise _NotPlainError  # reported, and read as 0
        text = f"{lower} {upper} {effort} {velocity}"  # four plain numbers: one match, not four
        if not (_short(lower, upper, effort, velocity) and _FOUR.fullmatch(text)):
            raise _NotPlainError
        low, high, effort_value, velocity_value = map(float, text.split(" "))
        if not (math.isfinite(low) and math.isfinite(high) and math.isfinite(effort_value) and math.isfinite(velocity_value)):
            raise _NotPlainError
        if low > high:
            raise _NotPlainError  # reported, and read as no limit
        return Limit(low, high, effort_value or 0.0, velocity_value or 0.0)

    def number(self, text: str | None, default: float) -> float:
        if text is None:
            return default
        value = self.numbers.get(text)
        if value is None:
            if not (_short(text) and _ONE.fullmatch(text)):
                raise _NotPlainError
            value = float(text)
            if not math.isfinite(value):
                raise _NotPlainError
            self.numbers[text] = value
        return value

    def vector(self, text: str | None) -> tuple[float, float, float]:
        if text is None:
            return (0.0, 0.0, 0.0)
        xyz = self.vectors.get(text)
        if xyz is None:
            if not (_short(text) and _THREE.fullmatch(text)):
                raise _NotPlainError
            x, y, z = map(float, text.split(" "))
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
                raise _NotPlainError
            xyz = self.vectors[text] = (x, y, z)
        return xyz


def _short(*texts: str) -> bool:
    """Whether each text is short enough for a number attribute: a longer one is the full reader's
    to refuse (number-too-long), before a match that takes time in its length."""
    return all(len(text) <= MAX_NUMBER_TEXT for text in texts)


def _link(el: etree._Element | None) -> str:
    link: str | None = None if el is None else el.get("link")
    if not link:
        raise _NotPlainError
    return link
