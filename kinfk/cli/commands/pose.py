"""``kinfk pose``: link poses at joint values given with -q, or for every row of a batch file."""

from __future__ import annotations

import argparse
import csv
import json
import logging
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

from ...data.columns import PoseColumns, poses_in
from ...data.parquet import pose_file
from ...errors import printable
from ...robot import Robot
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_OUTPUT, EXIT_USAGE, UsageError, add_command, exit_codes
from ..describe import tips
from ..messages import fmt, note, plural
from ..options.configs import (
    add_strict_columns_option,
    is_parquet,
    parquet_jobs,
    read_configs,
    refuse_folder_without_parquet,
)
from ..options.free_joints import FreeJoints, add_free_joint_options, free_joints, note_unset
from ..options.joint_values import LimitCheck, add_q_options, configuration
from ..options.orientation import Orientation, add_quat_option
from ..options.robot_file import add_robot_arguments, load_robot
from ..output import csv_text, json_safe, write_poses

EPILOG = """\
examples:
  kinfk pose robots/planar_2r.urdf -q shoulder=30deg -q elbow=0.5
  kinfk pose robots/ur5.urdf -q elbow_joint=90deg --link tool0 --json
  kinfk pose robots/ur5.urdf --all --relative-to base_link --csv
  kinfk pose robots/ur5.urdf --configs qs.csv --link tool0 -o tool.csv     # one row per configuration
  kinfk pose robots/ur5.urdf --configs data/ --state-column observation.state --link tool0 -o poses/
batches: a .csv with a header of joint names (joints not in it sit at 0), or a .npy of shape (N, dof)
in joint_names order; values are plain ASCII numbers (0.5, -1e-3; not 1_0), or degrees with a 'deg'
suffix (90deg; --deg: every angle). Other CSV columns (time, pandas' unnamed index) are copied to CSV
and JSON Lines output (--strict-columns refuses them; a name close to a missing joint is refused as a
typo). Output by -o extension: .csv and .jsonl hold x y z qw qx qy qz per link (--quat xyzw: qx qy qz
qw), .npy the (N, links, 4, 4) matrices; without -o, CSV (or, with --json, JSON Lines) on stdout.
Parquet: --configs FILE.parquet, a folder of them or a quoted glob ('data/*.parquet'), -o OUT.parquet
or a folder (one output per input, same relative names), read and written row group by row group;
joint values from columns named like the joints or from --state-column; the other columns are copied
first, then float64 columns LINK.x .. LINK.qz (--matrix: LINK.m00 .. LINK.m33), each with its unit
and frame in the field metadata (docs/cli.md, Parquet).
-o is written as OUT.kinfk-partial-PID and renamed when complete (a killed run's file is removed by
the next run writing OUT). CSV is RFC 4180 (a name with a comma or quote is quoted; text starting
with = + - @ gets a leading ' so spreadsheets keep it text); JSON is strict: a pose that overflows to
infinity or NaN is written as null.
""" + exit_codes(
    EXIT_OK,
    EXIT_BAD_ROBOT,
    EXIT_USAGE,
    EXIT_OUTPUT,
    meanings={EXIT_USAGE: "bad usage (unknown joint or link, bad value, missing file)"},
    stopped=True,
)


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "pose",
        run,
        help="print link poses at given joint values",
        description="Print the pose T_root_link of links at joint values q (joints not given sit at 0).",
        epilog=EPILOG,
    )
    add_q_options(parser)
    add_free_joint_options(parser)
    add_robot_arguments(parser)
    parser.add_argument(
        "--link", action="append", default=[], metavar="LINK", help="link to report (repeatable; default: the tips of the tree)"
    )
    parser.add_argument("--all", action="store_true", help="report every link")
    parser.add_argument("--relative-to", metavar="LINK", help="express poses in this link's frame instead of the root's")
    out = parser.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="print JSON")
    out.add_argument(
        "--csv", action="store_true", help="print CSV: link,x,y,z,qw,qx,qy,qz,roll,pitch,yaw (as --quat and --deg say)"
    )
    add_quat_option(parser)
    parser.add_argument(
        "--matrix",
        action="store_true",
        help="one configuration: also print the 4x4 matrix (text output); Parquet output: the 16 columns"
        " LINK.m00 .. LINK.m33 of each link instead of LINK.x .. LINK.qz",
    )
    parser.add_argument(
        "--configs",
        metavar="FILE",
        help="batch: configurations from a .csv, .npy or .parquet file (Parquet: or a folder, a glob)",
    )
    parser.add_argument(
        "--state-column",
        metavar="COLUMN",
        help="Parquet: joint values from this list column (e.g. observation.state) instead of columns named like the joints",
    )
    parser.add_argument(
        "--state-order",
        metavar="A,B,C",
        help="Parquet: the joints of --state-column's lists, in order (default: joint_names; joints not named sit at 0)",
    )
    add_strict_columns_option(parser, "copied to a CSV, JSON Lines or Parquet output")
    parser.add_argument(
        "-o", "--output", metavar="OUT", help="batch: write to OUT.csv, OUT.npy, OUT.jsonl, OUT.parquet or (Parquet) a folder"
    )
    parser.add_argument(
        "--dask",
        metavar="SCHEDULER",
        help="Parquet: one Dask task per input file on SCHEDULER (tcp://HOST:PORT, or local for a LocalCluster of"
        " this machine's cores); needs kinfk[data]; joint limits are not checked on the workers",
    )


def run(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    links = list(robot.link_names) if args.all else [robot.link(n).name for n in args.link] or tips(robot)
    twice = next((link for k, link in enumerate(links) if link in links[:k]), None)
    if twice is not None:  # a table cannot hold a column twice (a Parquet file so written cannot be read)
        raise UsageError(f"--link {printable(twice)} is given twice; name each link once")
    frame = robot.link(args.relative_to).name if args.relative_to else robot.root
    if args.configs and is_parquet(args.configs):
        refuse_folder_without_parquet(args.configs)  # before the Parquet options' own errors: a folder of CSV files
        return _parquet(robot, args, links, frame)
    if args.state_column or args.state_order or args.dask:
        flag = "state-column" if args.state_column else "state-order" if args.state_order else "dask"
        raise UsageError(f"--{flag} applies to Parquet --configs")
    if args.configs:
        return _batch(robot, args, links, frame)
    if args.output:
        raise UsageError("-o needs --configs; for one configuration redirect stdout instead")
    free = free_joints(robot, args)  # before configuration(): a usage error comes before the notes
    q = configuration(robot, args)
    note_unset(robot, free)
    poses = _solver(robot, links, frame, free)(np.array([list(q.values())]))
    orientation = Orientation.of(args)
    records = {link: orientation.record(T[0]) for link, T in zip(links, poses, strict=True)}
    quat, rpy = orientation.quat_key, orientation.rpy_key
    if args.json:
        document = {
            "robot": robot.name,
            "root": robot.root,
            "frame": frame,
            "joints": q,
            **_free_record(robot, free),
            "poses": records,
        }
        print(json.dumps(json_safe(document), indent=2, allow_nan=False))
    elif args.csv:
        rows = csv.writer(sys.stdout, lineterminator="\n")
        rows.writerow(["link", "x", "y", "z", *orientation.quat_columns, *orientation.rpy_columns])
        for link, rec in records.items():
            rows.writerow([csv_text(link), *(repr(v) for v in rec["xyz"] + rec[quat] + rec[rpy])])
    else:
        for i, (link, rec) in enumerate(records.items()):
            print(f"{'' if i == 0 else chr(10)}{printable(link)}  (in {printable(frame)})")
            for key in ("xyz", quat, rpy):
                print(f"  {key:<9} {fmt(rec[key])}")
            if args.matrix:
                for row in rec["matrix"]:
                    print(f"  | {fmt(row)} |")
    return EXIT_OK


def _free_record(robot: Robot, free: FreeJoints) -> dict[str, dict[str, list[Any]]]:
    """The free joints' values as used (identity for those not given), for the JSON document."""
    record: dict[str, dict[str, list[Any]]] = {}
    if robot.floating_joints:
        record["floating"] = {n: free.floating.get(n, np.eye(4)).tolist() for n in robot.floating_joints}
    if robot.planar_joints:
        record["planar"] = {n: free.planar.get(n, np.zeros(3)).tolist() for n in robot.planar_joints}
    return record


def _solver(robot: Robot, links: list[str], frame: str, free: FreeJoints) -> Callable[[np.ndarray], list[np.ndarray]]:
    """q (n, dof) -> one (n, 4, 4) pose per link, in ``frame`` (only the paths needed are computed),
    the free joints where ``free`` puts them."""

    def solve(q: np.ndarray) -> list[np.ndarray]:
        return poses_in(robot, q, links, frame, floating=free.floating, planar=free.planar)

    return solve


def _batch(robot: Robot, args: argparse.Namespace, links: list[str], frame: str) -> int:
    if args.q:
        raise UsageError("--configs and -q cannot be combined; put every joint value in the file")
    if args.matrix:
        raise UsageError("--matrix applies to one configuration; with --configs use -o OUT.npy for the matrices")
    if args.output and (args.json or args.csv):
        raise UsageError("with -o the output format follows its extension (.csv, .npy, .jsonl); drop --json/--csv")
    npy = bool(args.output) and args.output.lower().endswith(".npy")
    if args.quat and npy:
        raise UsageError(f"--quat: {args.output} holds 4x4 matrices, no quaternions; drop --quat or write .csv or .jsonl")
    free = free_joints(robot, args)
    use = f"not copied ({args.output} holds the matrices only)" if npy else "copied to the output"
    source = read_configs(args.configs, robot, strict_columns=args.strict_columns, all_degrees=args.deg, extra_use=use)
    note_unset(robot, free)
    solve = _solver(robot, links, frame, free)
    limits = LimitCheck(robot, args.strict_limits)

    def solve_checked(q: np.ndarray) -> list[np.ndarray]:
        limits.check(q)
        return solve(q)

    progress, close = _progress(source.rows)
    try:
        stdout_format = ".jsonl" if args.json else ".csv"
        rows = write_poses(source, links, solve_checked, args.output, progress, stdout_format, Orientation.of(args))
    finally:
        close()
    limits.report()
    if args.output:
        note(f"wrote {plural(rows, 'configuration')} x {plural(len(links), 'link')} to {args.output}")
    return EXIT_OK


def _progress(total: int | None) -> tuple[Callable[[int], None], Callable[[], None]]:
    """A tqdm bar on stderr when it is a terminal (quiet otherwise, and tqdm is not even imported)."""
    if not sys.stderr.isatty():
        return (lambda n: None), (lambda: None)
    from tqdm import tqdm  # only for interactive batch runs

    bar = tqdm(total=total, unit="cfg", unit_scale=True, file=sys.stderr, mininterval=0.5, leave=False)
    return bar.update, bar.close


def _parquet(robot: Robot, args: argparse.Namespace, links: list[str], frame: str) -> int:
    """Parquet in, Parquet out, file by file (:func:`kinfk.data.pose_file`); every input's columns
    are checked before anything is written."""
    if args.q:
        raise UsageError("--configs and -q cannot be combined; put every joint value in the file")
    if args.json or args.csv or args.deg:
        flag = "--json" if args.json else "--csv" if args.csv else "--deg"
        raise UsageError(f"{flag}: Parquet batches are written as Parquet and read in radians and metres; drop {flag}")
    order = [name.strip() for name in args.state_order.split(",")] if args.state_order else None
    if order is not None and not args.state_column:
        raise UsageError("--state-order needs --state-column (named columns say their joints)")
    free = free_joints(robot, args)
    columns = PoseColumns.build(
        robot, links=links, state_column=args.state_column, state_order=order, matrix=args.matrix,
        quat=args.quat or "wxyz", relative_to=frame, floating=free.floating, planar=free.planar,
    )  # fmt: skip
    jobs = parquet_jobs(args.configs, args.output, robot, columns, args.strict_columns)
    note_unset(robot, free)
    if args.dask:
        return _on_dask(robot, args, jobs, columns)
    limits = LimitCheck(robot, args.strict_limits)
    progress, close = _progress(sum(rows for _, _, rows in jobs))
    total = 0
    try:
        for source, target, _ in jobs:
            total += pose_file(robot, source, target, columns=columns, check=limits.check, progress=progress)
    finally:
        close()
    limits.report()
    where = args.output if len(jobs) == 1 else f"{plural(len(jobs), 'file')} in {args.output}"
    note(f"wrote {plural(total, 'configuration')} x {plural(len(links), 'link')} to {where}")
    return EXIT_OK


def _on_dask(robot: Robot, args: argparse.Namespace, jobs: list[tuple[str, str, int]], columns: PoseColumns) -> int:
    """--dask: the same files, one Dask task each (:func:`kinfk.dask.pose_files`), written atomically."""
    if args.strict_limits:
        raise UsageError("--strict-limits: joint limits are not checked on Dask workers; drop it or --dask")
    try:
        from ... import dask as on_dask  # dask: only for --dask
    except ModuleNotFoundError as err:
        raise UsageError(f"--dask: install kinfk[data] ({err.name} is not installed)") from None
    logging.getLogger("distributed").setLevel(logging.CRITICAL)  # a failed task is our one-line error, not its log
    note(f"joint limits are not checked with --dask; {plural(len(jobs), 'file')} on {args.dask}")
    total = on_dask.pose_files(
        robot, [source for source, _, _ in jobs], args.output, targets=[target for _, target, _ in jobs],
        scheduler=args.dask, columns=columns,
    )  # fmt: skip
    note(
        f"wrote {plural(total, 'configuration')} x {plural(len(columns.links), 'link')} to {plural(len(jobs), 'file')} in {args.output}"
    )
    return EXIT_OK
