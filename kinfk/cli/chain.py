"""``kinfk chain``: one path of the tree in the lecture's notation, ``^W T = C_1 R(φ_1) C_2 R(φ_2) ...``."""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterator

import numpy as np

from .. import transforms
from ..model import Joint
from ..robot import Robot
from .args import add_q_options, configuration, fmt, plural
from .command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_USAGE, add_command, exit_codes
from .describe import joint_summary, matrix_lines, motion_term, value_source, write_lines
from .free_joints import FIELDS, FreeJoints, add_free_joint_options, free_joints, note_unset
from .orientation import Orientation
from .robot_file import add_robot_arguments, load_robot

EPILOG = f"""\
Each joint i is T_parent_child = C_i M_i(φ_i): C_i is the constant offset (the joint's <origin>),
M_i the motion about or along its axis (R_x, R_y, R_z for principal axes, R_axis otherwise,
T_x ... T_axis for prismatic joints). With -q (or --floating, --planar), the partial products ^W T_i
are printed so a hand calculation can be checked step by step (W is the --from link, the root by default).
examples:
  kinfk chain robots/lecture_chain.urdf --to tool
  kinfk chain robots/ur5.urdf --to tool0 -q shoulder_lift_joint=-90deg --matrix
  kinfk chain robots/quadruped.urdf --from fl_foot --to hr_foot
{exit_codes(EXIT_OK, EXIT_BAD_ROBOT, EXIT_USAGE)}"""


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = add_command(
        sub,
        "chain",
        run,
        help="explain one path: constant offsets C_i and motions R(φ_i), multiplied in order",
        description="Explain the path from one link to another the way the lecture writes it.",
        epilog=EPILOG,
    )
    parser.add_argument("--to", required=True, metavar="LINK", help="last link of the chain")
    parser.add_argument("--from", dest="start", metavar="LINK", help="first link, the frame W (default: the root)")
    parser.add_argument("--matrix", action="store_true", help="print each C_i as a 4x4 matrix")
    add_q_options(parser)
    add_free_joint_options(parser)
    add_robot_arguments(parser)


def path(robot: Robot, start: str, end: str) -> tuple[list[Joint], list[Joint]]:
    """Joints climbed from ``start`` up to the common ancestor, then descended down to ``end``."""
    by_child = {j.child: j for j in robot.joints}

    def up(link: str) -> list[Joint]:
        joints = []
        while link in by_child:
            joints.append(by_child[link])
            link = by_child[link].parent
        return joints

    up_start, up_end = up(start), up(end)
    above_end = {end} | {j.parent for j in up_end}
    climb: list[Joint] = []
    for joint in up_start:
        if joint.child in above_end:
            break
        climb.append(joint)
    common = climb[-1].parent if climb else start
    descend = []
    for joint in up_end:
        if joint.child == common:
            break
        descend.append(joint)
    return climb, descend[::-1]


def run(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    end = robot.link(args.to).name
    start = robot.link(args.start).name if args.start else robot.root
    climb, descend = path(robot, start, end)
    on_path = {j.name for j in climb + descend} | {
        robot.model.mimic_of[j.name].joint for j in climb + descend if j.name in robot.model.mimic_of
    }
    posed = bool(args.q or args.floating or args.planar)
    free = free_joints(robot, args)
    q = configuration(robot, args, relevant=on_path) if posed else None
    if posed:
        note_unset(robot, free, relevant=on_path)
    write_lines(chain_lines(robot, start, end, climb, descend, q, args.matrix, free, args.deg))
    return EXIT_OK


def chain_lines(
    robot: Robot,
    start: str,
    end: str,
    climb: list[Joint],
    descend: list[Joint],
    q: dict[str, float] | None,
    matrix: bool,
    free: FreeJoints | None = None,
    degrees: bool = False,
) -> Iterator[str]:
    """The explanation of the path ``climb`` then ``descend`` (from :func:`path`), a line at a time;
    with ``q`` (every independent joint's value) the partial products too, the free joints where
    ``free`` puts them; rpy in degrees (``rpy_deg``) with ``degrees``. Linear in the path's length."""
    free = free or FreeJoints()
    orientation = Orientation(degrees=degrees)
    rpy = orientation.rpy_key
    steps = [(j, True) for j in climb] + [(j, False) for j in descend]
    yield f"{robot.name}: chain {start} -> {end}, W = {start}, {plural(len(steps), 'joint')}"
    terms = (f"C_{i} {motion_term(joint, i)}".strip() for i, (joint, _) in enumerate(steps, start=1))
    factors = (f"({term})⁻¹" if inverse else term for term, (_, inverse) in zip(terms, steps, strict=True))
    yield f"^W T_{end} = " + (" ".join(factors) if steps else "I")
    if climb:
        then = f", then descends to {end}" if descend else ""
        yield f"(climbs from {start} up to {climb[-1].parent}: those factors enter inverted{then})"
    values = _joint_values(robot, q) if q is not None else {}
    reached = [joint.parent if inverse else joint.child for joint, inverse in steps]
    if q is not None:
        # Every ^W T_i from one solve of the links on the path (one program, linear in its length),
        # not a robot.transform per step, whose path programs would make a long chain quadratic.
        q_vector = np.array(list(q.values()), dtype=float)
        poses = robot.fk(q_vector, links=(start, *reached), floating=free.floating, planar=free.planar)
        T_W_root = transforms.inverse(poses[start])
    previous = np.zeros(3)
    for i, (joint, _) in enumerate(steps, start=1):
        C = joint.origin
        yield ""
        yield f"{i}. {joint.name}: {joint.parent} -> {joint.child}  ({joint_summary(robot, joint)})"
        yield f"   C_{i}: xyz {fmt(C[:3, 3])}   {rpy} {fmt(orientation.rpy(C[:3, :3]))}"
        if matrix:
            yield from matrix_lines(C, "      ")
        term = motion_term(joint, i)
        if joint.type in ("floating", "planar") and (joint.name in free.floating or joint.name in free.planar):
            yield f"   M_{i}: the {joint.type} joint's own motion, given with --{joint.type}: {free.describe(joint.name)}"
        elif joint.type in ("floating", "planar"):
            yield f"   M_{i}: the {joint.type} joint's own motion (identity here; set it with --{joint.type} {joint.name}={','.join(FIELDS[joint.type])})"
        elif term:
            source = value_source(robot, joint)
            value = f" = {values[joint.name]:.6g}" if joint.name in values else ""
            if value and degrees and joint.type != "prismatic":
                value = f" = {math.degrees(values[joint.name]):.6g} deg"
            symbol = term[term.index("(") + 1 : -1].lstrip("-")
            yield f"   M_{i} = {term}, {symbol} = {source}{value}"
        if q is not None:
            T = T_W_root @ poses[reached[i - 1]]
            yield f"   ^W T_{i} (pose of {reached[i - 1]} in W): xyz {fmt(T[:3, 3])}   {rpy} {fmt(orientation.rpy(T[:3, :3]))}"
            yield from matrix_lines(T, "      ")
            # lecture eq. (16): the position is the sum of the steps, each expressed in W
            yield f"   ^W r_O{i - 1}O{i} = {fmt(T[:3, 3] - previous)}  (the step this joint adds to ^W r)"
            previous = T[:3, 3]


def _joint_values(robot: Robot, q: dict[str, float]) -> dict[str, float]:
    """The value of every 1-DoF joint, mimic followers included (m × leader + o)."""
    values = dict(q)
    for follower, mimic in robot.model.mimic_of.items():
        values[follower] = mimic.multiplier * q[mimic.joint] + mimic.offset
    return values
