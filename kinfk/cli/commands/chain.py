"""``kinfk chain``: one path of the tree in the lecture's notation, ``^W T = C_1 R(φ_1) C_2 R(φ_2) ...``."""

from __future__ import annotations

import argparse
import itertools
import math
from collections.abc import Iterator

import numpy as np

from ... import transforms
from ...model import Joint
from ...robot import Robot
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_USAGE, UsageError, add_command, exit_codes
from ..describe import joint_summary, matrix_lines, motion_term, value_source, write_lines
from ..messages import fmt, plural
from ..options.free_joints import FIELDS, FreeJoints, add_free_joint_options, free_joints, note_unset
from ..options.joint_values import add_q_options, configuration
from ..options.orientation import Orientation
from ..options.robot_file import add_robot_arguments, load_robot

EPILOG = f"""\
Each joint i is T_parent_child = C_i M_i(φ_i): C_i is the constant offset (the joint's <origin>),
M_i the motion about or along its axis (R_x, R_y, R_z for principal axes, R_axis otherwise,
T_x ... T_axis for prismatic joints). With -q (or --floating, --planar), the partial products ^W T_i
are printed so a hand calculation can be checked step by step (W is the --from link, the root by default).
--velocity then writes the velocity of the --to link's origin p as the sum over the moving joints,
ω = Σ a_i φ̇_i and v = Σ a_i × (p − o_i) φ̇_i (prismatic: v += a_i ḋ_i, no ω term), a_i and o_i the
joint's axis and origin in W, and each column of J (kinfk jacobian --frame world) as its terms add up;
a mimic follower's term goes to its leader's column, times its multiplier (at -q, default zeros).
examples:
  kinfk chain robots/lecture_chain.urdf --to tool
  kinfk chain robots/ur5.urdf --to tool0 -q shoulder_lift_joint=-90deg --matrix
  kinfk chain robots/quadruped.urdf --from fl_foot --to hr_foot
  kinfk chain robots/planar_2r.urdf --to tool -q shoulder=30deg -q elbow=45deg --velocity
{exit_codes(EXIT_OK, EXIT_BAD_ROBOT, EXIT_USAGE)}"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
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
    parser.add_argument(
        "--velocity",
        action="store_true",
        help="then each joint's axis a_i and origin o_i in W and J's columns as sums of their terms (W must be the root)",
    )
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
    if args.velocity and start != robot.root:
        raise UsageError(f"--velocity: J is relative to the root '{robot.root}'; drop --from {start}")
    posed = bool(args.q or args.floating or args.planar)
    free = free_joints(robot, args)
    q = configuration(robot, args, relevant=on_path) if posed or args.velocity else None
    if posed or args.velocity:
        note_unset(robot, free, relevant=on_path)
    lines = chain_lines(robot, start, end, climb, descend, q if posed else None, args.matrix, free, args.deg)
    if args.velocity:
        assert q is not None
        lines = itertools.chain(lines, velocity_lines(robot, end, descend, q, free))
    write_lines(lines)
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


def velocity_lines(robot: Robot, end: str, joints: list[Joint], q: dict[str, float], free: FreeJoints) -> Iterator[str]:
    """The velocity of ``end``'s origin p as the lecture's sums over ``joints`` (the root's path to
    ``end``, numbered as :func:`chain_lines` numbers them), then each column of J: a_i and o_i from
    robot.fk's poses and the joint's axis, the columns' values from robot.jacobian."""
    q_vector = np.array(list(q.values()), dtype=float)
    poses = robot.fk(q_vector, links=(end, *(j.child for j in joints)), floating=free.floating, planar=free.planar)
    J = robot.jacobian(end, q_vector, floating=free.floating, planar=free.planar)
    p = poses[end][:3, 3]
    yield ""
    yield f"velocity of {end}'s origin p in W at q (the -q values; joints not given: 0):"
    yield "   ω = Σ a_i φ̇_i,  v = Σ a_i × (p − o_i) φ̇_i  (a prismatic joint: v += a_i ḋ_i, no ω term)"
    yield f"   p = ^W r_{end}: {fmt(p)}"
    terms: dict[str, list[tuple[float, str]]] = {}  # column (independent joint) -> (multiplier, term), in path order
    for i, joint in enumerate(joints, start=1):
        if joint.type == "fixed":
            continue
        if joint.type in ("floating", "planar"):
            yield f"{i}. {joint.name}: {joint.type}, no column (its value places the chain; its motion is not in q)"
            continue
        T = poses[joint.child]
        a, o = T[:3, :3] @ joint.axis, T[:3, 3]  # the axis turns with the joint frame, which M_i leaves fixed
        prismatic = joint.type == "prismatic"
        rate = f"{'ḋ' if prismatic else 'φ̇'}_{i}"
        mimic = robot.model.mimic_of.get(joint.name)
        leader, m = (mimic.joint, mimic.multiplier) if mimic is not None else (joint.name, 1.0)
        driven = f"   ({rate} = {m:g} × rate of {leader}: mimic)" if mimic is not None else ""
        yield f"{i}. {joint.name}: a_{i} {fmt(a)}   o_{i} {fmt(o)}{driven}"
        if prismatic:
            yield f"   v += a_{i} {rate}  (prismatic: no ω term)"
        else:
            yield f"   a_{i} × (p − o_{i}) = {fmt(np.cross(a, p - o))}"
        term = f"(a_{i}; 0)" if prismatic else f"(a_{i} × (p − o_{i}); a_{i})"
        terms.setdefault(leader, []).append((m, term))
    yield "columns of J (v; ω), per unit joint rate (robot.jacobian, frame world):"
    index = {name: k for k, name in enumerate(robot.joint_names)}  # a dict: a long chain stays linear
    for name, column_terms in terms.items():
        column = J[:, index[name]]
        yield f"   J_{name} = {_signed_sum(column_terms)}:  v {fmt(column[:3])}   ω {fmt(column[3:])}"
    others = robot.dof - len(terms)
    if others:
        them = "its joint does" if others == 1 else "their joints do"
        yield f"   ({plural(others, 'other column')} of J {'is' if others == 1 else 'are'} 0: {them} not move {end})"


def _signed_sum(terms: list[tuple[float, str]]) -> str:
    """``[(1, "A"), (-0.5, "B")]`` -> ``A - 0.5 × B``; ``[(-1, "A")]`` -> ``-A``."""
    text = ""
    for k, (m, term) in enumerate(terms):
        sign = ("-" if m < 0 else "") if k == 0 else (" - " if m < 0 else " + ")
        text += sign + (term if abs(m) == 1 else f"{abs(m):g} × {term}")
    return text


def _joint_values(robot: Robot, q: dict[str, float]) -> dict[str, float]:
    """The value of every 1-DoF joint, mimic followers included (m × leader + o)."""
    values = dict(q)
    for follower, mimic in robot.model.mimic_of.items():
        values[follower] = mimic.multiplier * q[mimic.joint] + mimic.offset
    return values
