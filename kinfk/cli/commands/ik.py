"""``kinfk ik``: the joint values that put a link at a pose (:meth:`kinfk.Robot.ik`), for one target
given on the command line or for every row of a targets file (:mod:`.ik_targets`)."""

from __future__ import annotations

import argparse
import json
import math
import shlex
from collections.abc import Sequence

import numpy as np

from ... import transforms
from ...data.ik_targets import FORMS, TargetLayout, target_poses
from ...errors import printable
from ...numbers import not_unit, positive, read_number
from ...robot import Robot
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_OUTPUT, EXIT_UNSOLVED, EXIT_USAGE, UsageError, add_command, exit_codes
from ..messages import note, shown
from ..options.free_joints import FreeJoints, add_free_joint_options, free_joints, note_unset
from ..options.joint_values import add_q_options
from ..options.robot_file import add_robot_arguments, load_robot
from ..options.seed import note_seed, seed
from ..output import json_safe

MATRIX_METAVAR = tuple(f"M{r}{c}" for r in range(4) for c in range(4))
DEFAULT_TOLERANCE = 1e-5  # metres and radians, robot.ik's own default
EPILOG = """\
examples:
  kinfk ik robots/planar_2r.urdf --link tool --xyz 0.8 0.6 0 --position-only
  kinfk ik robots/ur5.urdf --link tool0 --xyz 0.4 0.2 0.3 --rpy 180 0 0 --deg -q elbow_joint=90deg
  kinfk pose robots/ur5.urdf --configs qs.csv --link tool0 -o poses.csv
  kinfk ik robots/ur5.urdf --link tool0 --targets poses.csv -o solved.csv    # one row per target
the target is T_root_link: --xyz (metres) and one of --rpy (URDF's fixed-axis roll-pitch-yaw, radians or
a 'deg' suffix; --deg: degrees), --quat (w x y z), --quat-xyzw (x y z w) or --matrix (16 numbers,
row-major, the translation in it); --position-only needs --xyz alone. The seed (-q, --seed) is a q as
pose takes it: NAME=VALUE items (joints not given start mid-limit, 0 if unbounded) or every joint's
value in joint_names order; without it robot.ik's default (mid-limit). Prints q (radians, metres;
--deg: degrees for angles), the residuals and the kinfk pose line that shows the pose reached.
--targets FILE reads the columns kinfk pose writes for --link (LINK.x LINK.y LINK.z with LINK.qw ..
LINK.qz, LINK.roll .. or LINK.m00 .. LINK.m33) from a .csv, a .parquet or a .npy of (N, 4, 4) poses,
and writes q by joint name, then success, position_error (m), rotation_error (rad) and iterations,
the other columns copied first (-o OUT.csv or OUT.npy from .csv/.npy, OUT.parquet from .parquet;
.npy: the (N, dof) q only; no -o: CSV on stdout), written as OUT.kinfk-partial-PID and renamed when
complete. Targets not solved: their rows on stderr, exit code 4 (the output holds every row).
""" + exit_codes(
    EXIT_OK,
    EXIT_BAD_ROBOT,
    EXIT_USAGE,
    EXIT_OUTPUT,
    EXIT_UNSOLVED,
    meanings={EXIT_USAGE: "bad usage (unknown joint or link, bad value or target, missing file)"},
    stopped=True,
)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "ik",
        run,
        help="find joint values that put a link at a pose",
        description="Find q with T_root_link(q) at a target pose, within the joint limits (robot.ik).",
        epilog=EPILOG,
    )
    parser.add_argument("--link", required=True, metavar="LINK", help="the link to place")
    parser.add_argument("--xyz", nargs=3, metavar=("X", "Y", "Z"), help="the target position, metres in the root frame")
    rotation = parser.add_mutually_exclusive_group()
    rotation.add_argument("--rpy", nargs=3, metavar=("R", "P", "Y"), help="the target orientation, roll-pitch-yaw")
    rotation.add_argument("--quat", nargs=4, metavar=("QW", "QX", "QY", "QZ"), help="the target orientation, w x y z")
    rotation.add_argument("--quat-xyzw", nargs=4, metavar=("QX", "QY", "QZ", "QW"), help="the target orientation, x y z w (ROS)")
    rotation.add_argument("--matrix", nargs=16, metavar=MATRIX_METAVAR, help="the target T_root_link, row by row")
    parser.add_argument("--position-only", action="store_true", help="place the link's origin only; its rotation is free")
    add_q_options(parser)  # -q, --deg, --strict-limits, as pose has them: -q is the seed
    parser.add_argument("--seed", dest="q", action="append", metavar="NAME=VALUE|VALUES", help="the same as -q")
    add_free_joint_options(parser)
    parser.add_argument(
        "--free-base", action="store_true", help="also move the floating and planar joints (from --floating, --planar)"
    )
    parser.add_argument(
        "--tolerance", metavar="TOL", default=str(DEFAULT_TOLERANCE),
        help=f"solved when within TOL metres and TOL radians of the target (default {DEFAULT_TOLERANCE:g})",
    )  # fmt: skip
    parser.add_argument("--json", action="store_true", help="print JSON (one target)")
    parser.add_argument("--targets", metavar="FILE", help="batch: targets from a .csv, .parquet or .npy file")
    parser.add_argument("-o", "--output", metavar="OUT", help="batch: write to OUT.csv, OUT.npy or OUT.parquet")
    add_robot_arguments(parser)


def run(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    link = robot.link(args.link).name
    tolerance = positive(args.tolerance)
    if tolerance is None:
        raise UsageError(f"--tolerance {shown(args.tolerance)}: expected a positive number of metres and radians")
    if args.targets:
        given = next(
            (f"--{n.replace('_', '-')}" for n in ("xyz", "rpy", "quat", "quat_xyzw", "matrix") if getattr(args, n)), None
        )
        if given or args.json:
            raise UsageError(f"{given or '--json'} applies to one target; with --targets the file holds the targets")
        from .ik_targets import solve_file  # only batches need the file machinery

        return solve_file(robot, args, link, tolerance)
    if args.output:
        raise UsageError("-o needs --targets; for one target redirect stdout instead")
    T = target(args)
    free = free_joints(robot, args)
    q0, unset = seed(robot, args)
    result = robot.ik(
        link, T, q0, position_only=args.position_only, floating=free.floating, planar=free.planar,
        free_base=args.free_base, position_tolerance=tolerance, rotation_tolerance=tolerance,
    )  # fmt: skip
    note_seed(unset)  # after robot.ik: a bad value is the one line said
    if not args.free_base:
        note_unset(robot, free)
    q = np.asarray(result.q, dtype=np.float64)
    solved = FreeJoints(
        {n: np.asarray(v) for n, v in (result.floating or {}).items()},
        {n: np.asarray(v) for n, v in (result.planar or {}).items()},
    )
    command = pose_command(args, robot, link, q, solved)
    position_error, rotation_error = float(result.position_error), float(result.rotation_error)
    if args.json:
        document = {
            "robot": robot.name, "link": link, "frame": robot.root, "target": T.tolist(),
            "position_only": bool(args.position_only), "tolerance": tolerance, "success": bool(result.success),
            "joints": dict(zip(robot.joint_names, q.tolist(), strict=True)),
            "position_error": position_error, "rotation_error": rotation_error, "iterations": int(result.iterations),
            **({"floating": {n: v.tolist() for n, v in solved.floating.items()}} if solved.floating else {}),
            **({"planar": {n: v.tolist() for n, v in solved.planar.items()}} if solved.planar else {}),
            "pose_command": command,
        }  # fmt: skip
        print(json.dumps(json_safe(document), indent=2, allow_nan=False))
    else:
        state = "solved" if result.success else "NOT solved"
        print(f"{printable(link)}  (in {printable(robot.root)}): {state}")
        width = max((len(printable(n)) for n in robot.joint_names), default=0)
        for name, value in zip(robot.joint_names, q.tolist(), strict=True):
            print(f"  {printable(name):<{width}}  {_joint_text(robot, name, value, args.deg)}")
        for name in solved.floating:
            print(f"  {printable(name):<{width}}  {solved.describe(name)}")
        for name in solved.planar:
            print(f"  {printable(name):<{width}}  {solved.describe(name)}")
        rotation = " (position only)" if args.position_only else ""
        print(f"position error  {position_error:.3g} m")
        print(f"rotation error  {rotation_error:.3g} rad{rotation}")
        print(f"iterations      {int(result.iterations)}")
        print(f"verify: {printable(command, None)}")
    if not result.success:
        note(
            f"the target was not solved: position error {position_error:.3g} m, rotation error {rotation_error:.3g} rad"
            f" (tolerance {tolerance:g}); the closest q found is printed"
        )
        return EXIT_UNSOLVED
    return EXIT_OK


def _joint_text(robot: Robot, name: str, value: float, degrees: bool) -> str:
    if robot.joint(name).type == "prismatic":
        return f"{value: .6f} m"
    return f"{math.degrees(value): .6f} deg" if degrees else f"{value: .6f} rad"


def _numbers(option: str, texts: Sequence[str], angles: bool = False, degrees: bool = False) -> list[float]:
    """The values of ``option``: plain numbers (``angles``: radians, or degrees with a suffix or ``degrees``)."""
    values = []
    for text in texts:
        read = read_number(text)
        if read is None or not math.isfinite(read[0]) or (read[1] and not angles):
            what = "a finite number" + (", or an angle with a 'deg' suffix" if angles else "")
            raise UsageError(f"{option} {' '.join(shown(t) for t in texts)}: '{shown(text)}' is not {what}")
        value, suffixed = read
        values.append(math.radians(value) if angles and (suffixed or degrees) else value)
    return values


def target(args: argparse.Namespace) -> np.ndarray:
    """T_root_link (4, 4) of --xyz with --rpy, --quat, --quat-xyzw or --matrix (or --position-only)."""
    orientation = next((n for n in ("rpy", "quat", "quat_xyzw", "matrix") if getattr(args, n)), None)
    option = f"--{(orientation or '').replace('_', '-')}"
    if args.position_only and orientation:
        raise UsageError(f"{option} with --position-only: the rotation is not used; drop one of them")
    if orientation == "matrix":
        if args.xyz:
            raise UsageError("--matrix holds the position (m03 m13 m23); drop --xyz")
        values = _numbers("--matrix", args.matrix)
        layout = TargetLayout("", "matrix", FORMS["matrix"], ())
        T_root_link: np.ndarray = target_poses(layout, np.array([values]), "--matrix")[0]
        return T_root_link
    if not args.xyz:
        raise UsageError("give the target: --xyz X Y Z with --rpy, --quat or --quat-xyzw (or --position-only), or --matrix")
    T = np.eye(4)
    T[:3, 3] = _numbers("--xyz", args.xyz)
    if orientation is None and not args.position_only:
        raise UsageError("--xyz alone: give the orientation (--rpy, --quat, --quat-xyzw, --matrix) or --position-only")
    if orientation == "rpy":
        T[:3, :3] = transforms.from_rpy(_numbers("--rpy", args.rpy, angles=True, degrees=args.deg))
    elif orientation in ("quat", "quat_xyzw"):
        texts = getattr(args, orientation)
        values = _numbers(option, texts)
        wxyz = values if orientation == "quat" else values[3:] + values[:3]
        if not_unit(math.hypot(*values), " ".join(texts)):  # judged by its digits: 6 printed decimals pass
            raise UsageError(
                f"{option} {' '.join(shown(t) for t in texts)}: length {math.hypot(*values):.6g}; expected a unit quaternion"
            )
        T[:3, :3] = transforms.from_xyz_quat_xyzw((0, 0, 0), wxyz[1:] + wxyz[:1])[:3, :3]
    return T


def pose_command(args: argparse.Namespace, robot: Robot, link: str, q: np.ndarray, free: FreeJoints) -> str:
    """``kinfk pose FILE ... --link LINK -q V1,V2,...`` (full precision, the file read as ik read it,
    the free joints where they were or were solved to): the line that shows the pose q reaches."""
    words = ["kinfk", "pose", args.file, *_robot_options(args), "--link", link]
    if robot.dof:
        words += ["-q", ",".join(repr(float(v)) for v in q)]
    for name, T in free.floating.items():
        values = [*np.asarray(T)[:3, 3], *transforms.as_rpy(np.asarray(T)[:3, :3])]
        words += ["--floating", f"{name}={','.join(repr(float(v)) for v in values)}"]
    for name, uva in free.planar.items():
        words += ["--planar", f"{name}={','.join(repr(float(v)) for v in np.asarray(uva))}"]
    return shlex.join(words)


def _robot_options(args: argparse.Namespace) -> list[str]:
    words: list[str] = [*args.xacro_arg]
    for option in ("package", "package_dir", "xacro_env"):
        words += [w for value in getattr(args, option) for w in (f"--{option.replace('_', '-')}", value)]
    return words + (["--xacro"] if args.xacro else []) + (["--trust-xacro"] if args.trust_xacro else [])
