"""``--floating`` and ``--planar``: the values of free joints from the command line, for
:meth:`kinfk.Robot.fk`'s ``floating=`` and ``planar=`` (pose, chain, view).

``--floating NAME=x,y,z,roll,pitch,yaw`` is the joint's motion M in ``T_parent_child = C · M``
(metres, URDF's fixed-axis roll-pitch-yaw); ``--planar NAME=u,v,angle`` its offsets along the
plane's basis e1, e2 and its turn about the axis. Angles are radians, or degrees with a ``deg``
suffix (``--deg``: every angle), as ``-q`` values are; lengths are metres.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Collection
from dataclasses import dataclass, field

import numpy as np

from ... import transforms
from ...errors import UnknownNameError
from ...numbers import read_number
from ...robot import Robot
from ..command import UsageError
from ..messages import fmt, note, shown

FIELDS = {"floating": ("x", "y", "z", "roll", "pitch", "yaw"), "planar": ("u", "v", "angle")}
ANGLES = frozenset({"roll", "pitch", "yaw", "angle"})
FORMS = {kind: f"NAME={','.join(names)}" for kind, names in FIELDS.items()}


def add_free_joint_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--floating", action="append", default=[], metavar=FORMS["floating"],
        help="motion of a floating joint (T_parent_child = origin @ it; with an identity <origin>, the child's pose in"
        " the parent): metres, and roll-pitch-yaw in radians or degrees with a 'deg' suffix; repeatable;"
        " floating joints not given sit at identity",
    )  # fmt: skip
    parser.add_argument(
        "--planar", action="append", default=[], metavar=FORMS["planar"],
        help="offsets (metres) along a planar joint's e1, e2 and its turn about its axis (radians, or a 'deg'"
        " suffix); repeatable; planar joints not given sit at identity",
    )  # fmt: skip


@dataclass(frozen=True)
class FreeJoints:
    """What --floating and --planar give: name -> (4, 4) motion, name -> (3,) ``(u, v, angle_rad)``."""

    floating: dict[str, np.ndarray] = field(default_factory=dict)
    planar: dict[str, np.ndarray] = field(default_factory=dict)

    def describe(self, name: str) -> str:
        """``xyz 0 0 1  rpy 0 0 1.570796`` / ``u v angle 0.1 0 0.5``: the value given for ``name``."""
        if name in self.floating:
            T = self.floating[name]
            return f"xyz {fmt(T[:3, 3])}   rpy {fmt(transforms.as_rpy(T[:3, :3]))}"
        return f"u v angle {fmt(self.planar[name])}"


def free_joints(robot: Robot, args: argparse.Namespace) -> FreeJoints:
    """The values of --floating and --planar for ``robot`` (a usage error for a bad one)."""
    return FreeJoints(
        {name: _floating(values) for name, values in _items(robot, "floating", args.floating, args.deg).items()},
        {name: np.array(values) for name, values in _items(robot, "planar", args.planar, args.deg).items()},
    )


def note_unset(robot: Robot, free: FreeJoints, relevant: Collection[str] | None = None) -> None:
    """Say once on stderr which free joints (only the ``relevant`` ones, when given) ``free`` leaves
    at identity, and how to set them. Called after every value is parsed, so notes follow no error."""
    unset = [
        n
        for n in (*robot.floating_joints, *robot.planar_joints)
        if n not in free.floating and n not in free.planar and (relevant is None or n in relevant)
    ]
    if unset:
        kinds = sorted({robot.joint(n).type for n in unset})
        options = " and ".join(f"--{kind} {FORMS[kind]}" for kind in kinds)
        note(f"{' and '.join(kinds)} joints not given sit at identity: {', '.join(unset)} (set with {options})")


def _floating(values: list[float]) -> np.ndarray:
    return transforms.from_xyz_rpy(values[:3], values[3:])


def _items(robot: Robot, kind: str, items: list[str], all_degrees: bool) -> dict[str, list[float]]:
    """``["base=0,0,1,0,0,90deg"]`` -> ``{"base": [0, 0, 1, 0, 0, pi / 2]}`` (metres, radians)."""
    names = FIELDS[kind]
    free = robot.floating_joints if kind == "floating" else robot.planar_joints
    values: dict[str, list[float]] = {}
    for item in items:
        option = f"--{kind} {shown(item)}"
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise UsageError(f"{option}: expected {FORMS[kind]}, e.g. --{kind} {_example(kind)}")
        if name not in free:
            if name in {j.name for j in robot.joints}:
                kind_of = robot.joint(name).type
                how = (
                    f"-q {name}=VALUE" if name in robot.joint_names
                    else f"--{kind_of} {name}={','.join(FIELDS[kind_of])}" if kind_of in FIELDS
                    else "nothing: it has no value of its own"
                )  # fmt: skip
                raise UsageError(f"{option}: joint '{name}' is {kind_of}, not {kind}; it is set with {how}")
            raise UnknownNameError(f"{kind} joint", name, free, robot.name)
        if name in values:
            raise UsageError(f"{option}: joint '{name}' is given twice")
        texts = text.split(",")
        if len(texts) != len(names):
            raise UsageError(f"{option}: {len(texts)} values; expected {len(names)}: {','.join(names)}")
        numbers = []
        for part, what in zip(texts, names, strict=True):
            read = read_number(part)
            if read is None or not math.isfinite(read[0]):
                raise UsageError(f"{option}: {what} '{shown(part)}' is not a finite number; expected e.g. 0.5 or 30deg")
            value, suffixed = read
            if suffixed and what not in ANGLES:
                raise UsageError(f"{option}: {what} is a length; give metres, not degrees")
            numbers.append(math.radians(value) if what in ANGLES and (suffixed or all_degrees) else value)
        values[name] = numbers
    return values


def _example(kind: str) -> str:
    return "base_joint=0,0,0.5,0,0,90deg" if kind == "floating" else "base_joint=0.1,0,45deg"
