"""``kinfk ik --targets FILE``: every row of a targets file solved (:class:`kinfk.data.ik_targets.TargetFile`
reads it, chunk by chunk), q written by joint name with each row's success and residuals, the
file appearing only when complete (as pose's outputs do)."""

from __future__ import annotations

import argparse
import csv
import io
import os
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np

from ... import transforms
from ...data.arrow import pyarrow
from ...data.files import partial_file
from ...data.ik_targets import TargetFile
from ...data.parquet import _close, _write, _writer
from ...robot import Robot
from ..command import EXIT_OK, EXIT_UNSOLVED, UsageError
from ..messages import note, plural
from ..options.free_joints import FIELDS, free_joints, note_unset
from ..options.seed import note_seed, seed
from ..output import atomic_output, copied_csv, csv_text
from .pose import _progress

CHUNK_ROWS = 1024  # targets a robot.ik call solves together (and a progress step)
RESULT_COLUMNS = ("success", "position_error", "rotation_error", "iterations")
ROWS_SHOWN = 20  # rows not solved that the message lists


def solve_file(robot: Robot, args: argparse.Namespace, link: str, tolerance: float) -> int:
    """Solve every target of ``args.targets`` for ``link``; write ``args.output`` (None: CSV on
    stdout). Returns :data:`EXIT_UNSOLVED` when a target was not solved (its rows said on stderr)."""
    out = args.output
    suffix = os.path.splitext(out)[1].lower() if out else ".csv"
    if suffix not in (".csv", ".npy", ".parquet"):
        raise UsageError(f"-o {out}: output must be .csv, .npy or .parquet")
    free = free_joints(robot, args)
    q0, unset = seed(robot, args)
    source = TargetFile(args.targets, link, args.position_only, CHUNK_ROWS)
    if (source.suffix == ".parquet") != (suffix == ".parquet"):
        raise UsageError(
            f"-o {out or '(stdout)'}: Parquet targets are written to OUT.parquet, CSV and .npy targets to OUT.csv or OUT.npy"
        )
    names = [*robot.joint_names, *_free_columns(robot, args.free_base), *RESULT_COLUMNS]
    clash = sorted(set(names) & set(source.copied))
    if clash and suffix != ".npy":
        raise UsageError(f"{args.targets}: its column '{clash[0]}' would clash with an output column; rename it")
    note_seed(unset)
    if not args.free_base:
        note_unset(robot, free)
    unsolved: list[int] = []
    unsolved_count = 0
    progress, close = _progress(source.count() if sys.stderr.isatty() else None)  # a CSV is counted for the bar only

    def solve(Ts: np.ndarray) -> tuple[Any, list[np.ndarray]]:
        nonlocal unsolved_count
        result = robot.ik(
            link, Ts, q0, position_only=args.position_only,
            floating=free.floating, planar=free.planar, free_base=args.free_base,
            position_tolerance=tolerance, rotation_tolerance=tolerance,
        )  # fmt: skip
        q = np.asarray(result.q, dtype=np.float64).reshape(len(Ts), robot.dof)
        columns = [q[:, k] for k in range(robot.dof)]
        if args.free_base:
            for name in robot.floating_joints:
                T = np.asarray(result.floating[name]).reshape(len(Ts), 4, 4)
                columns += [*T[:, :3, 3].T, *transforms.as_rpy(T[:, :3, :3]).T]
            for name in robot.planar_joints:
                columns += list(np.asarray(result.planar[name]).reshape(len(Ts), 3).T)
        success = np.asarray(result.success, dtype=bool).reshape(len(Ts))
        unsolved_count += int((~success).sum())
        return success, [
            *columns, success,
            *(np.asarray(getattr(result, n), dtype=np.float64).reshape(len(Ts)) for n in RESULT_COLUMNS[1:3]),
            np.asarray(result.iterations, dtype=np.int64).reshape(len(Ts)),
        ]  # fmt: skip

    def chunks() -> Iterator[tuple[Any, list[np.ndarray]]]:
        for start, Ts, copied in source.chunks():
            success, columns = solve(Ts)
            if len(unsolved) < ROWS_SHOWN:
                unsolved.extend(start + int(k) for k in np.flatnonzero(~success)[: ROWS_SHOWN - len(unsolved)])
            yield copied, columns
            progress(len(Ts))

    try:
        if suffix == ".parquet":
            assert out is not None
            units = {n: "m" if robot.joint(n).type == "prismatic" else "rad" for n in robot.joint_names}
            rows = _write_parquet(out, source, names, {**units, "position_error": "m", "rotation_error": "rad"}, chunks())
        else:
            rows = _write_text(out, suffix, source, names, robot.dof, chunks())
    finally:
        close()
    if out:
        note(f"wrote {plural(rows, 'target')} to {out}")
    if unsolved_count:
        more = f", ... ({unsolved_count - len(unsolved)} more)" if unsolved_count > len(unsolved) else ""
        note(
            f"{unsolved_count} of {plural(rows, 'target')} not solved: row{'s' if unsolved_count > 1 else ''}"
            f" {', '.join(map(str, unsolved))}{more}"
            " (0-based data rows; success is false there)"
        )
        return EXIT_UNSOLVED
    return EXIT_OK


def _free_columns(robot: Robot, free_base: bool) -> list[str]:
    """With ``free_base``: the solved free joints' columns, NAME.x .. NAME.yaw and NAME.u NAME.v NAME.angle."""
    if not free_base:
        return []
    return [f"{name}.{f}" for kind in ("floating", "planar") for name in getattr(robot, f"{kind}_joints") for f in FIELDS[kind]]


def _write_text(
    out: str | None, suffix: str, source: TargetFile, names: list[str], dof: int, chunks: Iterator[tuple[Any, list[np.ndarray]]]
) -> int:
    rows = 0
    with atomic_output(out, binary=suffix == ".npy") as handle:
        if suffix == ".npy":
            expected = source.count()
            np.lib.format.write_array_header_2_0(handle, {"descr": "<f8", "fortran_order": False, "shape": (expected, dof)})
        else:
            csv.writer(handle, lineterminator="\n").writerow([csv_text(n) for n in (*source.copied, *names)])
        for copied, columns in chunks:
            n = len(columns[-1])
            if suffix == ".npy":
                handle.write(np.ascontiguousarray(np.stack(columns[:dof], axis=1).reshape(n, dof), dtype="<f8").tobytes())
            else:
                text = [
                    ["true" if v else "false" for v in c.tolist()] if c.dtype == bool else [repr(v) for v in c.tolist()]
                    for c in columns
                ]
                lines = io.StringIO()
                writer = csv.writer(lines, lineterminator="\n")
                for k in range(n):
                    writer.writerow(
                        [*(copied_csv(cell) for cell in (copied[k] if copied else ())), *(cells[k] for cells in text)]
                    )
                handle.write(lines.getvalue())
            rows += n
        if suffix == ".npy" and rows != expected:
            raise UsageError(f"{source.path}: changed while being read ({rows} targets, {expected} counted before)")
    return rows


def _write_parquet(
    out: str, source: TargetFile, names: list[str], units: dict[str, str], chunks: Iterator[tuple[Any, list[np.ndarray]]]
) -> int:
    """Parquet in, Parquet out: the copied columns unchanged (types, field metadata), then ``names``
    (field metadata ``unit`` where ``units`` has one)."""
    pa = pyarrow()[0]
    if os.path.exists(out) and os.path.samefile(source.path, out):
        raise UsageError(f"-o {out}: is the targets file; write the results to another file")
    kinds = {"success": pa.bool_(), "iterations": pa.int64()}
    fields = [source.schema.field(n) for n in source.copied] + [
        pa.field(n, kinds.get(n, pa.float64()), nullable=False, metadata={"unit": units[n]} if n in units else None)
        for n in names
    ]
    schema = pa.schema(fields, metadata={"kinfk.ik.link": source.link})
    rows = 0
    with partial_file(out) as tmp:
        writer = _writer(tmp, schema, out, source.copied)
        try:
            for table, columns in chunks:
                arrays = [table.column(n) for n in source.copied] + [pa.array(c) for c in columns]
                _write(writer, pa.Table.from_arrays(arrays, schema=schema), out)
                rows += len(columns[-1])
        finally:
            _close(writer, out)
    return rows
