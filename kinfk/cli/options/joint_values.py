"""Joint values from the command line, as several subcommands take them: the -q option, --deg and
--strict-limits, joint-value parsing, why a joint takes no value, and limit checks."""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Sequence

import numpy as np

from ...errors import UnknownNameError
from ...numbers import BLANK, read_number  # one number grammar for -q, --floating, --planar, --point and --configs
from ...robot import Robot
from ..command import UsageError
from ..messages import note, shown

BLANKS = re.compile(f"{BLANK}+")  # what separates the values of -q "0 0.5 -1.2"


def add_q_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-q", action="append", default=[], metavar="NAME=VALUE|VALUES",
        help="a joint's value, NAME=VALUE (repeatable), or every joint's at once, VALUES in joint_names order"
        " (-q 0,0.5,-1.2 or -q '0 0.5 -1.2'; kinfk info lists the order): radians (metres for prismatic),"
        " or degrees with a 'deg' suffix",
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
    """``["elbow=30deg", "slide=0.1"]`` -> ``{"elbow": 0.5235..., "slide": 0.1}`` (radians, metres);
    one item without ``=`` (``"0,30deg,0.1"`` or ``"0 30deg 0.1"``) is every joint's value, in
    ``robot.joint_names`` order. Numbers follow :mod:`kinfk.numbers` (plain ASCII decimal), as batch
    files do."""
    vector = next((k for k, item in enumerate(items) if "=" not in item), None)
    if vector is not None:
        return _vector_values(robot, items[vector], [*items[:vector], *items[vector + 1 :]], all_degrees)
    values: dict[str, float] = {}
    independent = frozenset(robot.joint_names)  # a set: many -q items on a big robot stay linear
    for item in items:
        name, _, text = item.partition("=")
        option = f"-q {shown(item)}"
        if not name:
            raise UsageError(f"{option}: expected NAME=VALUE, e.g. -q elbow=0.5 or -q elbow=30deg")
        if name not in independent:
            if name not in {j.name for j in robot.joints}:
                raise UnknownNameError("joint", name, robot.joint_names, robot.name)
            raise UsageError(f"{option}: {why_not_in_q(robot, name)}")
        if name in values:
            raise UsageError(f"{option}: joint '{name}' is given twice")
        values[name] = _value(robot, name, text, option, None, all_degrees)
    return values


def _vector_values(robot: Robot, vector: str, others: Sequence[str], all_degrees: bool) -> dict[str, float]:
    """The joint values of ``-q V1,V2,...`` (or ``-q "V1 V2 ..."``): exactly dof of them, in
    joint_names order, and no ``others`` -q item beside them."""
    option = f"-q {shown(vector)}"
    other = others[0] if others else None
    if other is not None and "=" not in other:
        raise UsageError(f"{option}: every joint's values are given in two -q options; give them once")
    if other is not None:
        raise UsageError(
            f"{option}: every joint's values in one -q cannot be combined with -q {shown(other)}; give one or the other"
        )
    # commas separate values when there are any (blanks around them allowed), else blanks do
    cells = vector.split(",") if "," in vector else _blank_separated(vector)
    names = robot.joint_names
    if len(cells) != len(names):
        listed = ", ".join(names[:20]) + (f" and {len(names) - 20} more" if len(names) > 20 else "")
        order = f"in joint order {listed}" if names else f"(robot '{robot.name}' has no joint to set)"
        if len(cells) == 1 and read_number(vector) is None:  # -q elbow: NAME=VALUE meant
            name = cells[0].strip() if cells[0].strip() in names else names[0] if names else "elbow"
            raise UsageError(f"{option}: expected NAME=VALUE (e.g. -q {shown(name)}=0.5), or {len(names)} values {order}")
        raise UsageError(f"{option}: expected {len(names)} values {order}; got {len(cells) or 'none'}")
    return {
        name: _value(robot, name, text, option, k, all_degrees)
        for k, (name, text) in enumerate(zip(names, cells, strict=True), start=1)
    }


def _blank_separated(text: str) -> list[str]:
    """``"0 90 deg 1"`` -> ``["0", "90deg", "1"]``: split at the number grammar's blanks (not at
    Unicode's, which no number may hold either), a lone ``deg`` joined to the value before it, as
    a batch cell reads ``90 deg``."""
    cells: list[str] = []
    for word in BLANKS.split(text.strip(" \t\r\n")) if text.strip(" \t\r\n") else []:
        if word == "deg" and cells:
            cells[-1] += word
        else:
            cells.append(word)
    return cells


def _value(robot: Robot, name: str, text: str, option: str, position: int | None, all_degrees: bool) -> float:
    """Joint ``name``'s value written as ``text`` (the ``position``-th of a vector, or None for
    NAME=VALUE), in radians or metres."""
    prismatic = robot.joint(name).type == "prismatic"
    where = f"value {position} ({name}) " if position is not None else ""
    read = read_number(text)
    if read is None:
        raise UsageError(f"{option}: {where}'{shown(text)}' is not a number; expected e.g. 0.5 or 30deg")
    value, suffixed = read
    if not math.isfinite(value):
        raise UsageError(f"{option}: {where or 'value '}must be finite")
    if suffixed and prismatic:
        raise UsageError(f"{option}: '{name}' is prismatic; give metres, not degrees")
    degrees = suffixed or (all_degrees and not prismatic)  # --deg is for angles; metres stay metres
    return math.radians(value) if degrees else value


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
