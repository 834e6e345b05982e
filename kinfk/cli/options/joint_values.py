"""Joint values from the command line, as several subcommands take them: the -q option, --deg and
--strict-limits, joint-value parsing, why a joint takes no value, and limit checks."""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

import numpy as np

from ...errors import UnknownNameError
from ...numbers import read_number  # one number grammar for -q, --floating, --planar, --point and --configs
from ...robot import Robot
from ..command import UsageError
from ..messages import note, shown


def add_q_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-q", action="append", default=[], metavar="NAME=VALUE",
        help="joint value: radians (metres for prismatic), or degrees with a 'deg' suffix; repeatable",
    )  # fmt: skip
    parser.add_argument(
        "--deg",
        action="store_true",
        help="angles in degrees: every angle given without a suffix (-q, --floating, --planar, batch cells) is"
        " degrees (prismatic values stay metres), and rpy is printed in degrees (rpy_deg)",
    )
    parser.add_argument(
        "--strict-limits", action="store_true", help="a value outside its joint limits is an error, not a warning"
    )


def parse_joint_values(robot: Robot, items: Sequence[str], all_degrees: bool) -> dict[str, float]:
    """``["elbow=30deg", "slide=0.1"]`` -> ``{"elbow": 0.5235..., "slide": 0.1}`` (radians, metres).
    Numbers follow the URDF reader's grammar (plain ASCII decimal), as batch files do."""
    values: dict[str, float] = {}
    independent = frozenset(robot.joint_names)  # a set: many -q items on a big robot stay linear
    for item in items:
        name, sep, text = item.partition("=")
        option = f"-q {shown(item)}"
        if not sep or not name:
            raise UsageError(f"{option}: expected NAME=VALUE, e.g. -q elbow=0.5 or -q elbow=30deg")
        if name not in independent:
            if name not in {j.name for j in robot.joints}:
                raise UnknownNameError("joint", name, robot.joint_names, robot.name)
            raise UsageError(f"{option}: {why_not_in_q(robot, name)}")
        prismatic = robot.joint(name).type == "prismatic"
        read = read_number(text)
        if read is None:
            raise UsageError(f"{option}: '{shown(text)}' is not a number; expected e.g. 0.5 or 30deg")
        value, suffixed = read
        if not math.isfinite(value):
            raise UsageError(f"{option}: value must be finite")
        if suffixed and prismatic:
            raise UsageError(f"{option}: '{name}' is prismatic; give metres, not degrees")
        if name in values:
            raise UsageError(f"{option}: joint '{name}' is given twice")
        degrees = suffixed or (all_degrees and not prismatic)  # --deg is for angles; metres stay metres
        values[name] = math.radians(value) if degrees else value
    return values


def why_not_in_q(robot: Robot, name: str) -> str:
    """Why joint ``name`` takes no -q value, and what sets it instead."""
    kind = robot.joint(name).type
    if kind == "floating":
        return f"'{name}' is a floating joint (6 coordinates); set it with --floating {name}=x,y,z,roll,pitch,yaw"
    if kind == "planar":
        return f"'{name}' is a planar joint (3 coordinates); set it with --planar {name}=u,v,angle"
    mimic = robot.model.mimic_of.get(name)
    if mimic is None:
        return f"joint '{name}' is not an independent joint: it is {kind}, with no value to set"
    return f"joint '{name}' is not an independent joint: it mimics '{mimic.joint}'; set '{mimic.joint}' instead"


def configuration(robot: Robot, args: argparse.Namespace, relevant: set[str] | None = None) -> dict[str, float]:
    """The full q from -q options: joints not given sit at 0 (said once on stderr, naming only the
    ``relevant`` ones when given); limits checked. Floating and planar joints: :mod:`.free_joints`."""
    given = parse_joint_values(robot, args.q, args.deg)
    unset = [name for name in robot.joint_names if name not in given and (relevant is None or name in relevant)]
    if unset:
        more = f" and {len(unset) - 20} more" if len(unset) > 20 else ""  # one line, even for 10^5 joints
        note(f"joints not given sit at 0: {', '.join(unset[:20])}{more}")
    q = {name: given.get(name, 0.0) for name in robot.joint_names}
    limits = LimitCheck(robot, args.strict_limits)
    limits.check(np.array([list(q.values())]))
    limits.report()
    return q


class LimitCheck:
    """Values outside joint limits: an error at once with ``strict``, else one warning at the end."""

    def __init__(self, robot: Robot, strict: bool) -> None:
        self.robot, self.strict = robot, strict
        self.rows_seen, self.rows_outside, self.first = 0, 0, ""

    def check(self, q: np.ndarray) -> None:
        """Check a chunk (N, dof) of configurations (numbered on from the previous chunks)."""
        lower, upper = self.robot.limits
        outside = (q < lower) | (q > upper)
        if outside.any():
            row, col = (int(i) for i in np.argwhere(outside)[0])
            message = (
                f"{self.robot.joint_names[col]} = {q[row, col]:.6g} is outside its limits [{lower[col]:.6g}, {upper[col]:.6g}]"
                + (f" (configuration {self.rows_seen + row + 1})" if len(q) > 1 or self.rows_seen else "")
            )
            if self.strict:
                raise UsageError(message + " (--strict-limits)")
            self.first = self.first or message
            self.rows_outside += int(outside.any(axis=1).sum())
        self.rows_seen += len(q)

    def report(self) -> None:
        if self.rows_outside:
            more = f"; {self.rows_outside} of {self.rows_seen} configurations are outside limits" if self.rows_seen > 1 else ""
            note(f"warning: {self.first}{more}")
