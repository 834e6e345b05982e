"""``kinfk jacobian``: the geometric Jacobian J of one link (or a point fixed to it) at joint values
given with -q, or for every row of a batch file, with two numbers that say how well J can move it.

The two numbers are taken over the columns of the joints that move the link (those on its path from
the root, a mimic follower's leader included; every other column is zero by construction, and on a
tree, where a limb has fewer than 6 joints, it would make both numbers say "singular" whatever the
limb's pose). With n such columns and σ_1 >= ... >= σ_k their k = min(6, n) singular values:

- manipulability: Yoshikawa's ``sqrt(det(J J^T))`` when n >= 6; when n < 6 ``J J^T`` (6 x 6) has rank
  at most n and that determinant is always 0, so ``sqrt(det(J^T J))`` (n x n) is printed instead.
  Both equal σ_1 ... σ_k, which is how they are computed (stable, never the square root of a rounded
  negative determinant).
- condition: σ_1 / σ_k, ``inf`` when J is singular: σ_k at most numpy's rank tolerance
  (σ_1 · max(6, n) · machine epsilon, as ``numpy.linalg.matrix_rank``), where manipulability is 0.

J's rows mix m/s (v) and rad/s (ω), so both numbers depend on the unit of length, as for any 6-row J.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Literal

import numpy as np

from ...data.configs import ConfigSource
from ...errors import printable
from ...numbers import read_number
from ...robot import Robot
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_OUTPUT, EXIT_USAGE, UsageError, add_command, exit_codes
from ..messages import note, plural, shown
from ..options.configs import add_strict_columns_option, read_configs
from ..options.free_joints import add_free_joint_options, free_joints, note_unset
from ..options.joint_values import LimitCheck, add_q_options, configuration
from ..options.robot_file import add_robot_arguments, load_robot
from ..output import OUTPUT_FORMATS, atomic_output, copied_csv, copied_json, csv_text, json_safe

ROWS = ("vx", "vy", "vz", "wx", "wy", "wz")
UNITS = ("m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s")
RECORD_KEYS = ("matrix", "manipulability", "condition")  # a JSON Lines record's own keys
Solve = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]  # q (n, dof) -> J, manipulability, condition

EPILOG = """\
J maps joint rates to the link's velocity: (v; ω) = J q̇, rows vx vy vz (m/s) wx wy wz (rad/s) per unit
rate of each joint (1 rad/s revolute, 1 m/s prismatic; --deg changes how angles are read, not J),
columns in joint_names order (a mimic follower adds multiplier × its column to its leader's; floating
and planar joints have none). --frame world: the root's axes (pinocchio LOCAL_WORLD_ALIGNED); local:
the link's axes (pinocchio LOCAL). v is the velocity of the link's origin, or of --point X Y Z
(metres, in the link's frame). manipulability is sqrt(det(J J^T)) with 6 or more joints moving the
link, sqrt(det(J^T J)) with fewer (J J^T is then singular whatever the pose), over those joints'
columns; condition is σ_max / σ_min of the same columns, inf when singular (JSON: null).
examples:
  kinfk jacobian robots/planar_2r.urdf --link tool -q shoulder=30deg -q elbow=45deg
  kinfk jacobian robots/ur5.urdf --link tool0 -q elbow_joint=90deg --frame local --point 0 0 0.1 --json
  kinfk jacobian robots/ur5.urdf --link tool0 --configs robots/ur5_configs.csv    # one row per configuration
batches (--configs): as for kinfk pose --configs. Output by -o extension: .csv holds J.vx.JOINT ...
J.wz.JOINT (row by row) then manipulability, condition (inf when singular); .jsonl one object per
configuration {"matrix", "manipulability", "condition"} after the copied columns; .npy the (N, 6, dof)
matrices only. Without -o, CSV (or, with --json, JSON Lines) on stdout.
""" + exit_codes(
    EXIT_OK,
    EXIT_BAD_ROBOT,
    EXIT_USAGE,
    EXIT_OUTPUT,
    meanings={EXIT_USAGE: "bad usage (unknown joint or link, bad --frame or --point, bad value, missing file)"},
    stopped=True,
)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "jacobian",
        run,
        help="print the geometric Jacobian of a link at given joint values",
        description="Print the geometric Jacobian J of a link, (v; ω) = J q̇, at joint values q (joints not given sit at 0).",
        epilog=EPILOG,
    )
    add_q_options(parser)
    add_free_joint_options(parser)
    add_robot_arguments(parser)
    parser.add_argument("--link", required=True, metavar="LINK", help="the link whose velocity J gives")
    parser.add_argument(
        "--frame",
        default="world",
        metavar="world|local",
        help="axes v and ω are expressed in: world, the root's (default), or local, the link's",
    )
    parser.add_argument(
        "--point",
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="v of this point fixed to the link, metres in the link's frame (default: its origin)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON (with --configs: JSON Lines)")
    parser.add_argument("--configs", metavar="FILE", help="batch: configurations from a .csv or .npy file")
    add_strict_columns_option(parser, "copied to a CSV or JSON Lines output")
    parser.add_argument("-o", "--output", metavar="OUT", help="batch: write to OUT.csv, OUT.npy or OUT.jsonl")


def moving_columns(robot: Robot, link: str) -> list[int]:
    """Indices in ``joint_names`` of the joints that move ``link``: the 1-DoF joints on its path from
    the root, each mimic follower counted as its leader. Every other column of its J is zero."""
    by_child = {j.child: j for j in robot.joints}
    index = {name: k for k, name in enumerate(robot.joint_names)}
    found: set[int] = set()
    while link in by_child:
        joint = by_child[link]
        mimic = robot.model.mimic_of.get(joint.name)
        name = mimic.joint if mimic is not None else joint.name
        if name in index:
            found.add(index[name])
        link = joint.parent
    return sorted(found)


def measures(J: np.ndarray, columns: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """(manipulability, condition) of each J in ``J`` (N, 6, dof) over ``columns``, both (N,):
    the product of the min(6, n) singular values, and σ_max / σ_min (inf when singular, where the
    manipulability is 0). See the module's docstring for why these forms."""
    n = len(J)
    if not columns:  # no joint moves the link
        return np.zeros(n), np.full(n, math.inf)
    sigma = np.linalg.svd(J[:, :, columns], compute_uv=False)  # (N, k), largest first
    singular = sigma[:, -1] <= sigma[:, 0] * max(6, len(columns)) * np.finfo(float).eps
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = np.where(singular, math.inf, sigma[:, 0] / sigma[:, -1])
    return np.where(singular, 0.0, sigma.prod(axis=1)), condition


def _frame(args: argparse.Namespace) -> Literal["world", "local"]:
    if args.frame == "world":
        return "world"
    if args.frame == "local":
        return "local"
    raise UsageError(f"--frame {args.frame}: expected world (the root's axes) or local (the link's axes)")


def _point(args: argparse.Namespace, link: str) -> list[float]:
    if args.point is None:
        return [0.0, 0.0, 0.0]
    point = []
    for text in args.point:
        read = read_number(text)
        if read is None or read[1] or not math.isfinite(read[0]):
            raise UsageError(
                f"--point {shown(' '.join(args.point))}: '{shown(text)}' is not a finite number; expected X Y Z in metres, in the frame of '{link}'"
            )
        point.append(read[0])
    return point


def run(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    link = robot.link(args.link).name
    frame, point = _frame(args), _point(args, link)
    columns = moving_columns(robot, link)
    if args.configs:
        return _batch(robot, args, link, frame, point, columns)
    if args.output:
        raise UsageError("-o needs --configs; for one configuration redirect stdout instead")
    free = free_joints(robot, args)  # before configuration(): a usage error comes before the notes
    q = configuration(robot, args)
    note_unset(robot, free)
    J = robot.jacobian(link, list(q.values()), frame=frame, point=point, floating=free.floating, planar=free.planar)
    manipulability, condition = (float(m[0]) for m in measures(J[np.newaxis], columns))
    axes = robot.root if frame == "world" else link
    if args.json:
        document = {
            "robot": robot.name,
            "link": link,
            "frame": frame,
            "axes_of": axes,
            "point": point,
            "joints": q,
            "joint_names": list(robot.joint_names),
            "rows": list(ROWS),
            "matrix": J.tolist(),
            "moving_joints": [robot.joint_names[k] for k in columns],
            "manipulability": manipulability,
            "condition": condition,
        }
        print(json.dumps(json_safe(document), indent=2, allow_nan=False))
        return EXIT_OK
    shown, axes = printable(link), printable(axes)
    at = "origin" if not any(point) else f"point {' '.join(f'{v:g}' for v in point)} (in {shown})"
    print(f"J of {shown}: (v; ω) = J q̇, v of its {at}, in {frame} axes (those of {axes})")
    labels = [f"{row} [{unit}]" for row, unit in zip(ROWS, UNITS, strict=True)]
    names = [printable(name) for name in robot.joint_names]
    widths = [max(10, len(name)) for name in names]  # a column as wide as its joint's name
    print(" " * 11 + "".join(f"  {name:>{w}}" for name, w in zip(names, widths, strict=True)))
    for label, values in zip(labels, J, strict=True):
        numbers = (f"  {round(float(v), 6) + 0.0:>{w}.6f}" for v, w in zip(values, widths, strict=True))  # -0 as 0
        print(f"{label:<11}" + "".join(numbers))
    n = len(columns)
    form = "sqrt(det(J J^T))" if n >= 6 else "sqrt(det(J^T J))"
    over = f"over the {plural(n, 'joint')} that {'moves' if n == 1 else 'move'} {shown}"
    print(f"manipulability  {manipulability:.6f}  ({form} {over}: the product of their columns' singular values)")
    print(f"condition       {condition:.6f}  (σ_max / σ_min; inf: singular)")
    return EXIT_OK


def _batch(
    robot: Robot, args: argparse.Namespace, link: str, frame: Literal["world", "local"], point: list[float], columns: list[int]
) -> int:
    if args.q:
        raise UsageError("--configs and -q cannot be combined; put every joint value in the file")
    if args.output and args.json:
        raise UsageError("with -o the output format follows its extension (.csv, .npy, .jsonl); drop --json")
    suffix = Path(args.output).suffix.lower() if args.output else (".jsonl" if args.json else ".csv")
    if suffix not in OUTPUT_FORMATS:
        raise UsageError(f"-o {args.output}: output must be .csv, .npy or .jsonl")
    free = free_joints(robot, args)
    use = f"not copied ({args.output} holds the matrices only)" if suffix == ".npy" else "copied to the output"
    source = read_configs(args.configs, robot, strict_columns=args.strict_columns, all_degrees=args.deg, extra_use=use)
    note_unset(robot, free)
    limits = LimitCheck(robot, args.strict_limits)

    def solve(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        limits.check(q)
        J = robot.jacobian(link, q, frame=frame, point=point, floating=free.floating, planar=free.planar)
        return (J, *measures(J, columns))

    rows = _write(source, robot.joint_names, solve, args.output, suffix)
    limits.report()
    if args.output:
        note(f"wrote {plural(rows, 'configuration')} of J of {link} to {args.output}")
    return EXIT_OK


def _write(source: ConfigSource, joints: tuple[str, ...], solve: Solve, out: str | None, suffix: str) -> int:
    """Each configuration's J (and its two numbers, but in .npy) in ``suffix``'s format, chunk by
    chunk, to ``out`` (stdout when None) as :func:`kinfk.cli.output.write_poses` writes poses."""
    extra = source.extra_names if suffix != ".npy" else ()
    clash = [key for key in RECORD_KEYS if key in extra]
    if suffix == ".jsonl" and clash:
        raise UsageError(f"{source.path}: its column '{clash[0]}' would clash with the JSON Lines key '{clash[0]}'; rename it")
    rows = 0
    with atomic_output(out, binary=suffix == ".npy") as handle:
        if suffix == ".npy":
            expected = source.count()
            header = {"descr": "<f8", "fortran_order": False, "shape": (expected, 6, len(joints))}
            np.lib.format.write_array_header_2_0(handle, header)
        elif suffix == ".csv":
            names = [f"J.{row}.{joint}" for row in ROWS for joint in joints] + ["manipulability", "condition"]
            csv.writer(handle, lineterminator="\n").writerow([*(csv_text(n) for n in extra), *(csv_text(n) for n in names)])
        for q, copied in source.chunks():
            J, manipulability, condition = solve(q)
            if suffix == ".npy":
                handle.write(np.ascontiguousarray(J, dtype="<f8").tobytes())
            elif suffix == ".csv":
                numbers = io.StringIO()
                flat = np.concatenate([J.reshape(len(q), -1), manipulability[:, None], condition[:, None]], axis=1)
                np.savetxt(numbers, flat, delimiter=",", fmt="%.17g")  # inf is written inf
                lines = numbers.getvalue().splitlines()
                if extra:
                    cells = io.StringIO()
                    csv.writer(cells, lineterminator="\n").writerows([[copied_csv(c) for c in row] for row in copied])
                    lines = [f"{c},{n}" for c, n in zip(cells.getvalue().splitlines(), lines, strict=True)]
                handle.write("".join(line + "\n" for line in lines))
            else:
                for k in range(len(q)):
                    record = {
                        "matrix": J[k].tolist(),
                        "manipulability": float(manipulability[k]),
                        "condition": float(condition[k]),
                    }
                    head = "".join(
                        f"{json.dumps(name)}: {copied_json(cell)}, " for name, cell in zip(extra, copied[k], strict=True)
                    )
                    handle.write("{" + head + json.dumps(json_safe(record), allow_nan=False)[1:] + "\n")
            rows += len(q)
        if suffix == ".npy" and rows != expected:  # the header's shape must be what was written
            raise UsageError(f"{source.path}: changed while being read ({rows} configurations, {expected} counted before)")
    return rows
