"""Hover texts: a joint's kinematics (type, parent -> child, origin, axis, limits, mimic and the
``C_i · M_i(φ_i)`` term it adds to the chain), a link's pose at q = 0 relative to the root.

:func:`texts` runs in the worker, on the model of the buffer just checked; the server looks up
the element under the cursor (:func:`at`). Poses at q = 0 are the textbook product of each
joint's constant offset C_i and its motion M_i(φ_i), with φ_i = 0 except for a mimic follower,
whose φ is its offset (as :meth:`kinfk.Robot.fk` gives them; floating and planar joints at
identity).
"""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..errors import printable
from ..model import Joint, RobotModel
from ..transforms import as_rpy, rot_axis
from .ranges import Text

HOVERED = {"joint": "joint", "link": "link", "parent": "link", "child": "link", "mimic": "joint"}


def texts(model: RobotModel, placed: Callable[[int], tuple[str, int] | None] | None = None) -> dict[tuple[str, str], str]:
    """``("joint" | "link", name)`` -> the Markdown shown on hover, for every joint and link; with
    ``placed`` (a xacro file's: an element's line in xacro's output -> the source file and line that
    wrote it), also ``("joint@" | "link@", "FILE:LINE")`` -> the texts of every element written
    there (a macro body's, one per call), for the names a buffer spells as expressions."""
    found = {("joint", j.name): _joint(model, j) for j in model.joints}
    lines = {("joint", j.name): j.line for j in model.joints}
    for name, T_root_link in poses_at_zero(model).items():
        found[("link", name)] = _link(model, name, T_root_link)
    lines.update({("link", link.name): link.line for link in model.links})
    if placed is not None:
        at: dict[tuple[str, str], list[str]] = {}
        for key, line in lines.items():
            source = placed(line) if line else None
            if source is not None:
                at.setdefault((key[0] + "@", f"{os.path.abspath(source[0])}:{source[1]}"), []).append(found[key])
        found.update({key: "\n\n---\n\n".join(shown) for key, shown in at.items()})
    return found


def at(text: Text, offset: int, table: dict[tuple[str, str], str], path: str = "") -> str | None:
    """The hover text for the start tag under ``offset``: a ``<joint>`` or ``<link>`` by its name
    (or, in the file ``path``, by where it is: a xacro macro's element, each instance),
    ``<parent link>`` and ``<child link>`` by the link they name, ``<mimic joint>`` by its leader."""
    tag = text.tag_at(offset)
    if tag is None or tag.name not in HOVERED:
        return None
    key = "name" if tag.name in ("joint", "link") else HOVERED[tag.name]
    for attribute in text.attributes(tag):
        if attribute.name == key and (HOVERED[tag.name], attribute.value) in table:
            return table[(HOVERED[tag.name], attribute.value)]
    if tag.name in ("joint", "link") and path:
        line = text.position(tag.span.end - 1)[0] + 1
        return table.get((tag.name + "@", f"{os.path.abspath(path)}:{line}"))
    return None


def poses_at_zero(model: RobotModel) -> dict[str, NDArray[np.float64]]:
    """``T_root_link`` (4, 4) of every link at q = 0, in the tree's order."""
    poses = {model.root: np.eye(4)}
    for joint in model.joints:  # topological order: the parent's pose is known
        poses[joint.child] = poses[joint.parent] @ joint.origin @ _motion(joint, _phi_at_zero(model, joint))
    return poses


def _phi_at_zero(model: RobotModel, joint: Joint) -> float:
    mimic = model.mimic_of.get(joint.name)
    return mimic.offset if mimic is not None else 0.0


def _motion(joint: Joint, phi: float) -> NDArray[np.float64]:
    M = np.eye(4)
    if joint.type in ("revolute", "continuous"):
        M[:3, :3] = rot_axis(joint.axis, phi)
    elif joint.type == "prismatic":
        M[:3, 3] = joint.axis * phi
    return M


def _vector(values: NDArray[np.float64]) -> str:
    return "[" + " ".join(f"{v:.6g}" for v in (0.0 if abs(v) < 1e-15 else float(v) for v in values)) + "]"


def _pose(T: NDArray[np.float64]) -> str:
    return f"xyz = {_vector(T[:3, 3])} m, rpy = {_vector(as_rpy(T[:3, :3]))} rad"


def _name(text: str) -> str:
    return "`" + printable(text).replace("`", "'") + "`"


def _joint(model: RobotModel, joint: Joint) -> str:
    lines = [
        f"**joint** {_name(joint.name)} ({joint.type}): {_name(joint.parent)} → {_name(joint.child)}",
        f"- origin C_i: {_pose(joint.origin)}",
    ]
    if joint.type != "fixed":
        lines.append(f"- axis: {_vector(joint.axis)}")
    if joint.limit is not None:
        low, high = joint.limit.lower, joint.limit.upper
        bounds = "unbounded" if low is None or high is None else f"[{low:g}, {high:g}]"
        lines.append(f"- limits: {bounds}, effort {joint.limit.effort:g}, velocity {joint.limit.velocity:g}")
    phi = f"q[{_name(joint.name)}]"
    if joint.mimic is not None:
        lines.append(f"- mimic: {joint.mimic.multiplier:g} · q[{_name(joint.mimic.joint)}] + {joint.mimic.offset:g}")
    leader = model.mimic_of.get(joint.name)
    if leader is not None:
        phi = f"{leader.multiplier:g} · q[{_name(leader.joint)}] + {leader.offset:g}"
    motion = joint.motion.value
    if motion == "fixed":
        term = "C_i (fixed: no motion)"
    elif motion in ("planar", "floating"):
        term = f"C_i · M_{motion}(its {joint.dof} coordinates)"
    else:
        term = f"C_i · {motion}(φ_i), φ_i = {phi}"
    lines.append(f"- term: T_{_name(joint.parent)}_{_name(joint.child)} = {term}")
    return "\n".join(lines)


def _link(model: RobotModel, name: str, T_root_link: NDArray[np.float64]) -> str:
    if name == model.root:
        return f"**link** {_name(name)}: the root (T_root_root = I)"
    return f"**link** {_name(name)} at q = 0, relative to the root {_name(model.root)}:\n- {_pose(T_root_link)}"
