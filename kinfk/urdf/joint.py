"""URDF ``<joint>`` elements -> :class:`~kinfk.model.Joint` values, with findings.

A joint's type, parent, child, origin, axis and mimic are read as its kinematics (their errors
stop loading); its limit is not. Numbers are read as urdfdom reads them, version by version.
"""

from __future__ import annotations

import math

import numpy as np
from lxml import etree

from ..model import JOINT_TYPES, Joint, Limit, Mimic
from ..numbers import not_unit
from .document import X_AXIS, Reader, children_by_tag, length_text


def read_joint(reader: Reader, el: etree._Element) -> Joint | None:
    """A joint; None only when it cannot take part in the tree (no name, parent or child)."""
    name = el.get("name")
    what = f"joint '{name}'" if name else "<joint>"
    parts = children_by_tag(el)
    if name == "":  # urdfdom 3 and 6 read it (the joint is named ''), and so does kinfk: its value is q's
        reader.report("attribute-missing", el, what, "joint has an empty name", 'expected <joint name="...">')
    with reader.kinematics():  # an error in what follows leaves the poses undefined
        if name is None:
            reader.report("attribute-missing", el, what, "joint has no name attribute", 'expected <joint name="...">')
        jtype = _joint_type(reader, el, what)
        parent = _link_ref(reader, el, parts.get("parent"), what, "parent")
        child = _link_ref(reader, el, parts.get("child"), what, "child")
        origin = reader.origin(parts.get("origin"), what)
        axis = _axis(reader, parts.get("axis"), what, jtype)
        mimic = _mimic(reader, parts.get("mimic"), what)
    _free_joint(reader, el, what, jtype, axis)
    limit = _limit(reader, parts.get("limit"), what, jtype)
    _dynamics(reader, parts, what)
    if jtype in ("revolute", "prismatic") and "limit" not in parts:
        reader.report(
            "limit-missing",
            el,
            what,
            f"{jtype} joint has no <limit>; kinfk leaves it unbounded",
            "expected <limit lower upper effort velocity>",
        )
    if name is None or not (parent and child):
        return None
    # A joint with a blocking error still takes part in the tree checks; the file is refused anyway.
    kind = jtype if jtype in JOINT_TYPES else "fixed"
    origin = np.eye(4) if origin is None else origin
    axis = X_AXIS if axis is None else axis
    return Joint(name, kind, parent, child, origin, axis, limit, mimic, el.sourceline or 0)


def _joint_type(reader: Reader, el: etree._Element, what: str) -> str | None:
    jtype: str | None = el.get("type")  # lxml is untyped
    if jtype is None:
        reader.report("joint-type-missing", el, what, "joint has no type", f"expected one of {', '.join(JOINT_TYPES)}")
    elif jtype not in JOINT_TYPES:
        reader.report(
            "joint-type-unknown", el, what, f"unknown joint type '{jtype}'", f"expected one of {', '.join(JOINT_TYPES)}"
        )
    return jtype


def _free_joint(reader: Reader, el: etree._Element, what: str, jtype: str | None, axis: np.ndarray | None) -> None:
    """The info on a floating or planar joint; a planar joint's plane is normal to its axis,
    which pinocchio ignores (measured: it always moves in the joint frame's xy plane)."""
    if jtype not in ("floating", "planar"):
        return
    tilted = jtype == "planar" and axis is not None and (axis[0] != 0.0 or axis[1] != 0.0)
    reader.report(
        f"joint-{jtype}",
        el,
        what,
        f"{jtype} joint" + (" whose plane is not the xy plane of its frame" if tilted else ""),
        f"kinfk sets it through fk(..., {jtype}=...); many consumers treat it as fixed"
        + ("; pinocchio ignores the axis and moves it in that xy plane" if tilted else ""),
    )


def _link_ref(reader: Reader, el: etree._Element, sub: etree._Element | None, what: str, tag: str) -> str | None:
    if sub is None or not sub.get("link"):
        reader.report(
            "attribute-missing",
            sub if sub is not None else el,
            what,
            f"<{tag}> link is missing",
            f'expected <{tag} link="..."/>',
        )
        return None
    link: str | None = sub.get("link")
    return link


def _axis(reader: Reader, el: etree._Element | None, what: str, jtype: str | None) -> np.ndarray | None:
    if el is None or jtype in ("fixed", "floating"):  # the axis means nothing to these types
        return X_AXIS
    if el.get("xyz") is None:  # measured: urdfdom reads a zero axis, yourdfpy 1 0 0
        reader.report(
            "attribute-missing",
            el,
            what,
            "<axis> has no xyz: urdfdom reads a zero axis (pinocchio then poses with a non-rotation), yourdfpy 1 0 0",
            'write <axis xyz="..."/>, or leave <axis> out for the default 1 0 0',
        )
        return None
    xyz = reader.floats(el, what, "xyz", 3, "1 0 0")
    if xyz is None:
        return None
    norm = math.hypot(*xyz)
    if norm == 0.0:
        reader.report("axis-zero", el, what, f"axis [{el.get('xyz')}] has zero length", "expected a non-zero 3-vector")
        return None
    if not_unit(norm, el.get("xyz", "")):
        reader.report(
            "axis-not-unit",
            el,
            what,
            f"axis [{el.get('xyz')}] has length {length_text(norm)}",
            "it is normalised; write a unit vector",
        )
    return np.array([xyz[0] / norm, xyz[1] / norm, xyz[2] / norm])


def _limit(reader: Reader, el: etree._Element | None, what: str, jtype: str | None) -> Limit | None:
    """A ``<limit>``. What cannot be read is reported and left out: an unreadable or inverted
    bound leaves the joint unbounded; a missing bound is 0, as urdfdom reads it."""
    if el is None:
        return None
    effort = reader.number(el, what, "effort", required=True)
    velocity = reader.number(el, what, "velocity", required=True)
    for attr, value in (("effort", effort), ("velocity", velocity)):
        if value is not None and value < 0.0:
            reader.report("limit-negative", el, what, f"<limit> {attr} {value} is negative", f"expected {attr} >= 0")
    rates: dict[str, float | None] = {}  # acceleration, deceleration, jerk: None unless read
    for attr in ("acceleration", "deceleration", "jerk"):
        if el.get(attr) is not None:
            reader.feature("<limit> acceleration, deceleration or jerk", el)
            if reader.version >= (1, 2):  # urdfdom reads them from 1.2 on
                rates[attr] = value = reader.number(el, what, attr, required=False)
                if value is not None and value < 0.0:
                    reader.report("limit-negative", el, what, f"<limit> {attr} {value} is negative", f"expected {attr} >= 0")
    if jtype not in ("revolute", "prismatic"):  # continuous, or a type whose bounds mean nothing
        return Limit(None, None, effort or 0.0, velocity or 0.0, **rates)
    missing = [attr for attr in ("lower", "upper") if el.get(attr) is None]
    if missing:
        reader.report(
            "limit-bounds-missing",
            el,
            what,
            f"<limit> has no {' and no '.join(missing)}, which is then 0",
            "write both bounds; a joint with limits [0, 0] is locked in several simulators",
        )
    lower = reader.number(el, what, "lower", required=False)
    upper = reader.number(el, what, "upper", required=False)
    if lower is not None and upper is not None and lower > upper:
        reader.report(
            "limit-inverted",
            el,
            what,
            f"<limit> lower {lower} > upper {upper}; kinfk reads it as no limit",
            "write lower <= upper (one simulator writes lower > upper for no limit; urdfdom keeps the inverted bounds)",
        )
        lower = upper = None
    return Limit(lower, upper, effort or 0.0, velocity or 0.0, **rates)


# element -> (its numbers urdfdom reads, the one it requires); kinfk reads them only to check them
_JOINT_NUMBERS = {
    "calibration": (("rising", "falling"), ""),
    "dynamics": (("damping", "friction"), ""),
    "safety_controller": (("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"), "k_velocity"),
}


def _dynamics(reader: Reader, parts: dict[str, etree._Element], what: str) -> None:
    """The numbers of ``<calibration>``, ``<dynamics>`` and ``<safety_controller>``: the poses do not
    depend on them, but urdfdom refuses the joint (so ROS and pinocchio refuse the file) when one
    is not a number, when ``k_velocity`` is missing, or when ``<dynamics>`` has neither damping nor
    friction; pinocchio refuses a negative friction (measured with urdfdom 6, pinocchio 4.1)."""
    for tag, (attrs, required) in _JOINT_NUMBERS.items():
        el = parts.get(tag)
        if el is None:
            continue
        for attr in attrs:
            value = reader.number(el, what, attr, required=attr == required)
            if attr == "friction" and value is not None and value < 0.0:  # pinocchio refuses it, urdfdom not
                reader.report("limit-negative", el, what, f"<dynamics> friction {value} is negative", "expected friction >= 0")
        if tag == "dynamics" and el.get("damping") is None and el.get("friction") is None:
            reader.report(
                "dynamics-empty",
                el,
                what,
                "<dynamics> has neither damping nor friction; urdfdom refuses the joint",
                'write <dynamics damping="..." friction="..."/> (either one will do), or remove it',
            )


def _mimic(reader: Reader, el: etree._Element | None, what: str) -> Mimic | None:
    if el is None:
        return None
    leader = el.get("joint")
    if leader is None:  # joint="" names a joint that is not defined, as urdfdom reads it (mimics.py)
        reader.report("attribute-missing", el, what, "<mimic> has no joint", 'expected <mimic joint="...">')
        return None
    multiplier = reader.number(el, what, "multiplier", required=False, default=1.0)
    offset = reader.number(el, what, "offset", required=False, default=0.0)
    if multiplier is None or offset is None:
        return None
    return Mimic(leader, multiplier, offset, el.sourceline or 0)
