"""Words for joints: how a joint moves, written the way the lecture writes it (R_z(φ_i), T_x(d_i), ...),
the tips of the tree, and the writer the describing subcommands (tree, chain) print their lines with."""

from __future__ import annotations

import sys
from collections.abc import Iterable

import numpy as np

from ..errors import printable
from ..model import Joint, Motion
from ..robot import Robot
from .messages import fmt


def axis_label(joint: Joint) -> str:
    """``+z``, ``-x`` for principal axes, ``(0, 0.6, 0.8)`` otherwise."""
    principal = joint.principal_axis
    if principal:
        return f"{'+' if principal[1] > 0 else '-'}{principal[0]}"
    return "(" + ", ".join(f"{v:.6g}" for v in joint.axis) + ")"


def motion_term(joint: Joint, i: int | str) -> str:
    """The factor M_i in ``C_i M_i``: ``R_z(φ_1)``, ``R_x(-φ_2)``, ``R_axis(φ_3)``, ``T_y(d_4)``, or ''."""
    motion = joint.motion
    if motion is Motion.FIXED:
        return ""
    if motion in (Motion.PLANAR, Motion.FLOATING):
        return f"M_{i}"
    symbol = "d" if joint.type == "prismatic" else "φ"
    principal = joint.principal_axis
    sign = "-" if principal and principal[1] < 0 else ""
    return f"{motion.value}({sign}{symbol}_{i})"


def value_source(robot: Robot, joint: Joint) -> str:
    """Where the joint's value comes from: itself, or ``m × leader + o`` for a mimic."""
    if joint.name in robot.model.mimic_of:
        mimic = robot.model.mimic_of[joint.name]
        m, o = mimic.multiplier, mimic.offset
        return f"{m:g} × {mimic.joint} {'+' if o >= 0 else '-'} {abs(o):g}"
    return joint.name


def limits_label(joint: Joint) -> str:
    limit = joint.limit
    unit = "m" if joint.type == "prismatic" else "rad"
    if joint.type == "continuous" or limit is None or limit.lower is None or limit.upper is None:
        return "unbounded" if joint.type == "continuous" else ""
    return f"[{limit.lower:g}, {limit.upper:g}] {unit}"


def joint_summary(robot: Robot, joint: Joint) -> str:
    """One line: ``revolute about +z, [-3.14, 3.14] rad`` / ``fixed`` / ``prismatic along +y, mimics ...``."""
    if joint.type == "fixed":
        return "fixed"
    if joint.type == "floating":
        return "floating (6 coordinates)"
    preposition = "along" if joint.type == "prismatic" else "about"
    text = f"{joint.type} {preposition} {axis_label(joint)}"
    if joint.type == "planar":
        return f"planar, normal {axis_label(joint)} (3 coordinates)"
    limits = limits_label(joint)
    if limits:
        text += f", {limits}"
    if joint.mimic is not None and joint.name in robot.model.mimic_of:
        m, o = joint.mimic.multiplier, joint.mimic.offset
        text += f", mimics {joint.mimic.joint} (× {m:g} {'+' if o >= 0 else '-'} {abs(o):g})"
        if robot.model.mimic_of[joint.name].joint != joint.mimic.joint:
            text += f" = {value_source(robot, joint)}"
    return text


def tips(robot: Robot) -> list[str]:
    """Links without children, in file order: the links ``pose`` reports by default, ``info``'s tips."""
    parents = {j.parent for j in robot.joints}
    return [name for name in robot.link_names if name not in parents]


def matrix_lines(T: np.ndarray, indent: str = "    ") -> list[str]:
    """A 4x4 as aligned rows."""
    return [f"{indent}[{fmt(row, 10)} ]" for row in T]


WRITE_LINES = 4096  # lines joined per write: a few hundred kilobytes, whatever the robot's size


def write_lines(lines: Iterable[str]) -> None:
    """Write ``lines`` to stdout as they are produced, a chunk of them per write: memory stays that
    of one chunk, and a long output costs few writes even when stdout is unbuffered
    (PYTHONUNBUFFERED makes every write a system call). Each line goes through :func:`printable`:
    the names in it are a file's, and a newline or an escape sequence in one is shown, not obeyed."""
    chunk: list[str] = []
    for line in lines:
        chunk.append(printable(line, None))
        if len(chunk) == WRITE_LINES:
            sys.stdout.write("\n".join(chunk) + "\n")
            chunk.clear()
    if chunk:
        sys.stdout.write("\n".join(chunk) + "\n")
