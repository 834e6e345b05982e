"""-q as ``kinfk ik`` reads it: the seed of the solve, a q as pose takes it (NAME=VALUE items or
every joint's value), the joints it leaves out starting mid-limit, as :meth:`kinfk.Robot.ik`'s
own default does (its box: each joint's limits narrowed by its mimic followers')."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from ...ik.bounds import mid
from ...robot import Robot
from ..command import UsageError
from ..messages import note
from .joint_values import parse_joint_values


def seed(robot: Robot, args: argparse.Namespace) -> tuple[np.ndarray | None, list[str]]:
    """The q (dof,) that -q/--seed gives (None without -q) and the joints it leaves out, which
    start mid-limit. A value outside the limits robot.ik keeps q in is a warning and the seed
    starts at the limit (--strict-limits: an error), as pose warns of a value outside limits."""
    if not args.q:
        return None, []
    given = parse_joint_values(robot, args.q, args.deg)
    lower, upper = robot.ik_limits
    middle = mid(lower, upper)
    q0 = np.array([given.get(name, float(middle[k])) for k, name in enumerate(robot.joint_names)])
    outside = np.flatnonzero((q0 < lower) | (q0 > upper))
    if outside.size:
        k = int(outside[0])
        narrowed = (lower[k], upper[k]) != (robot.limits[0][k], robot.limits[1][k])
        message = (
            f"{robot.joint_names[k]} = {q0[k]:.6g} is outside its limits [{lower[k]:.6g}, {upper[k]:.6g}]"
            + (" (narrowed by its mimic followers' limits)" if narrowed else "")
            + (f" ({outside.size} seed values are outside)" if outside.size > 1 else "")
        )
        if args.strict_limits:
            raise UsageError(f"{message} (--strict-limits)")
        note(f"warning: {message}; the seed starts at the limit")
    return np.clip(q0, lower, upper), [name for name in robot.joint_names if name not in given]


def note_seed(unset: Sequence[str]) -> None:
    """Say once on stderr which joints the seed left mid-limit."""
    if unset:
        more = f" and {len(unset) - 20} more" if len(unset) > 20 else ""
        note(f"joints not in the seed start mid-limit: {', '.join(unset[:20])}{more}")
