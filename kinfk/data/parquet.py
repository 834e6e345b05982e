"""Parquet in, Parquet out: one file of joint states to one file of link poses, streamed row group
by row group (memory is one row group's, whatever the file's length), each input row group one
output row group, the output appearing under its name only when complete (:mod:`kinfk.data.files`).

The output schema: the input's other columns first, unchanged (same Arrow types, same field
metadata), then the pose columns (:func:`kinfk.data.pose_columns`), float64, not nullable, each
with field metadata ``unit`` (``m`` or ``1``) and ``frame`` (the link the poses are expressed in).
The file's metadata (:func:`schema_metadata`) names kinfk's version, the robot, its file, the
links, the frame, the quaternion order and whether the columns are matrices.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigurationError, InputFileError, OutputError
from .arrow import pyarrow
from .columns import PoseColumns, pose_units, poses_in
from .files import partial_file
from .states import Layout, states

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..robot import Robot

# A row group is read whole, so its size is checked from the footer before it is read: the rows,
# and its values decoded (each column chunk's value count times its width; a list's every entry
# counts). Compression and Parquet's own run-length and dictionary encodings let a small file
# claim a row group of gigabytes (a 120 kB column of zeros holds 1.5e7 rows), which would
# otherwise be allocated before anything else could be said.
MAX_ROW_GROUP_ROWS = 1 << 22  # 4x the row group pyarrow writes by default (2^20 rows)
MAX_ROW_GROUP_BYTES = 1 << 32  # 4 GiB of decoded values
_WIDTH = {"BOOLEAN": 1, "INT32": 4, "FLOAT": 4, "INT64": 8, "DOUBLE": 8, "INT96": 12}  # bytes a value, decoded


def _version() -> str:
    import importlib.metadata  # only when a file is written: the CLI imports this package at start

    try:
        return importlib.metadata.version("kinfk")
    except importlib.metadata.PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown"


def schema_metadata(
    robot: Robot, links: Sequence[str], frame: str, *, matrix: bool = False, quat: str = "wxyz"
) -> dict[str, str]:
    """The file-level metadata of a pose file: ``kinfk.version``, ``kinfk.robot`` (its name),
    ``kinfk.robot_file``, ``kinfk.links`` (a JSON list), ``kinfk.frame``, ``kinfk.quat``
    (``wxyz`` or ``xyzw``; also with ``matrix``, for the reader's sake) and ``kinfk.pose``
    (``xyz+quat`` or ``matrix``: row-major T_frame_link)."""
    return {
        "kinfk.version": _version(),
        "kinfk.robot": robot.name,
        "kinfk.robot_file": robot.model.file,
        "kinfk.links": json.dumps(list(links)),
        "kinfk.frame": frame,
        "kinfk.quat": quat,
        "kinfk.pose": "matrix" if matrix else "xyz+quat",
    }


def output_schema(source_schema: Any, plan: Layout, robot: Robot, columns: PoseColumns, *, where: str) -> Any:
    """The pyarrow schema of the output: the copied fields, then the pose fields (see the module)."""
    pa = pyarrow()[0]
    names = columns.names()
    clash = sorted(set(names) & set(plan.copied))
    if clash:
        raise ConfigurationError(f"{where}: column '{clash[0]}' would clash with a pose column; rename it")
    frame = columns.frame(robot)
    units = pose_units(columns.matrix) * len(columns.links)
    poses = [
        pa.field(name, pa.float64(), nullable=False, metadata={"unit": unit, "frame": frame})
        for name, unit in zip(names, units, strict=True)
    ]
    copied = [source_schema.field(name) for name in plan.copied]
    metadata = schema_metadata(robot, columns.links, frame, matrix=columns.matrix, quat=columns.quat)
    return pa.schema(copied + poses, metadata=metadata)


def open_parquet(source: str | os.PathLike[str]) -> Any:
    """A ``pyarrow.parquet.ParquetFile`` of ``source`` (its footer read, no data).

    Raises:
        InputFileError: missing, a folder, unreadable, or not Parquet.
        ArgumentError: pyarrow is not installed.
    """
    pa, _, pq = pyarrow()
    path = os.fspath(source)
    if not os.path.exists(path):
        raise InputFileError(path, "no such file")
    if not os.path.isfile(path):
        raise InputFileError(path, "is not a file")
    try:
        return pq.ParquetFile(path)
    except (pa.ArrowException, OSError, ValueError) as err:
        raise InputFileError(path, f"not a readable Parquet file ({_first(err)})") from None


def _first(err: BaseException) -> str:
    return (str(err).splitlines() or [type(err).__name__])[0][:200]


def row_group_size(reader: Any, group: int) -> tuple[int, int]:
    """``(rows, bytes)`` of row group ``group`` of a ``ParquetFile`` as its footer states them,
    ``bytes`` its values decoded: each column chunk's value count times its width (strings: an
    offset each plus their encoded size, a lower bound)."""
    meta = reader.metadata.row_group(group)
    size = 0
    for c in range(meta.num_columns):
        column = meta.column(c)
        width = _WIDTH.get(column.physical_type)
        size += column.num_values * (width or 4) + (0 if width else column.total_uncompressed_size)
    return int(meta.num_rows), int(size)


def check_row_groups(reader: Any, path: str) -> None:
    """Refuse a file one of whose row groups is over :data:`MAX_ROW_GROUP_ROWS` rows or
    :data:`MAX_ROW_GROUP_BYTES` of decoded values, from its footer, before any is read.

    Raises:
        InputFileError: naming the file, the row group and the limit.
    """
    for group in range(reader.num_row_groups):
        rows, size = row_group_size(reader, group)
        if rows > MAX_ROW_GROUP_ROWS or size > MAX_ROW_GROUP_BYTES:
            over = (
                f"{rows} rows, over the limit of {MAX_ROW_GROUP_ROWS}"
                if rows > MAX_ROW_GROUP_ROWS
                else f"{size} bytes of values decoded, over the limit of {MAX_ROW_GROUP_BYTES}"
            )
            raise InputFileError(
                f"{path}, row group {group}", f"{over} (a row group is read whole); split the file into smaller row groups"
            )


def pose_file(
    robot: Robot,
    source: str | os.PathLike[str],
    target: str | os.PathLike[str],
    *,
    links: Sequence[str] | None = None,
    state_column: str | None = None,
    state_order: Sequence[str] | None = None,
    matrix: bool = False,
    quat: str = "wxyz",
    relative_to: str | None = None,
    floating: Mapping[str, ArrayLike] | None = None,
    planar: Mapping[str, ArrayLike] | None = None,
    columns: PoseColumns | None = None,
    check: Callable[[np.ndarray], None] | None = None,
    progress: Callable[[int], None] | None = None,
) -> int:
    """Write the poses of ``links`` for every row of Parquet file ``source`` to Parquet file
    ``target``; returns the rows written.

    Read and written one row group at a time (one output row group per input row group). The
    joint values are read as :func:`kinfk.data.states` reads them; the other columns are copied
    in front. ``relative_to`` expresses the poses in that link's frame (default: the root's).
    ``floating`` and ``planar`` are as for :meth:`kinfk.Robot.fk` (one value for every row).
    ``columns`` (a :class:`kinfk.data.columns.PoseColumns`) gives ``links`` to ``planar`` as one
    value instead (not both).
    ``check(q)`` sees each row group's (n, dof) values before they are solved (a limit check),
    ``progress(n)`` the rows of each row group written. ``target`` appears only when complete
    (written as ``TARGET.kinfk-partial-PID``, removed on any error); its folder is created.

    Raises:
        InputFileError: ``source`` is missing, not Parquet, or a row group cannot be read.
        ConfigurationError: a column is missing, not numbers, of the wrong list length, or holds
            NaN, infinity or null (the message names the file, the row group and the column);
            ``quat`` is not one of the orders.
        UnknownNameError: a link, ``relative_to`` or ``state_order`` name is not the robot's.
        OutputError: ``target`` cannot be written.
        ArgumentError: pyarrow is not installed; ``columns`` and its keywords both given, or neither.
    """
    pa = pyarrow()[0]
    columns = PoseColumns.build(
        robot, columns, links=links, state_column=state_column, state_order=state_order, matrix=matrix, quat=quat,
        relative_to=relative_to, floating=floating, planar=planar,
    )  # fmt: skip
    path = os.fspath(source)
    reader = open_parquet(path)
    check_row_groups(reader, path)
    plan = columns.layout(reader.schema_arrow.names, robot, where=path)
    schema = output_schema(reader.schema_arrow, plan, robot, columns, where=path)
    names = [field.name for field in schema][len(plan.copied) :]
    frame = columns.frame(robot)
    if os.path.exists(target) and os.path.samefile(path, target):
        raise OutputError(os.fspath(target), "is the input file; write the poses to another file")
    rows = 0
    with partial_file(target) as tmp:
        writer = _writer(tmp, schema, target, plan.copied)
        try:
            for group in range(reader.num_row_groups):
                where = f"{path}, row group {group}"
                try:
                    table = _read(reader, group, where)
                    q = states(table, robot, plan=plan, where=where)
                    if check is not None:
                        check(q)
                    Ts = poses_in(robot, q, columns.links, frame, floating=columns.floating, planar=columns.planar)
                    values = columns.values(Ts)
                    arrays = [table.column(name) for name in plan.copied] + [pa.array(values[name]) for name in names]
                    _write(writer, pa.Table.from_arrays(arrays, schema=schema), target)
                except MemoryError:  # numpy's or Arrow's: what a row group takes is a stated limit (README)
                    raise InputFileError(where, _no_memory(reader, group)) from None
                rows += len(q)
                if progress is not None:
                    progress(len(q))
        finally:
            _close(writer, target)
    return rows


def _no_memory(reader: Any, group: int) -> str:
    rows = reader.metadata.row_group(group).num_rows
    return f"{rows} rows do not fit in memory (a row group is read whole); split it into smaller row groups"


def _read(reader: Any, group: int, where: str) -> Any:
    pa = pyarrow()[0]
    try:
        return reader.read_row_group(group)
    except MemoryError:  # Arrow's (a MemoryError and an ArrowException): the same one line as numpy's
        raise
    except (pa.ArrowException, OSError, ValueError) as err:
        raise InputFileError(where, f"cannot be read ({_first(err)})") from None


def _writer(tmp: os.PathLike[str], schema: Any, target: str | os.PathLike[str], copied: Sequence[str]) -> Any:
    pa, _, pq = pyarrow()
    try:
        # Dictionary encoding for the copied columns only, as pyarrow's default would have them:
        # tried on every pose column, whose values rarely repeat, it tripled the time of a write.
        return pq.ParquetWriter(os.fspath(tmp), schema, use_dictionary=list(copied))
    except (pa.ArrowException, OSError) as err:
        raise OutputError(os.fspath(target), _first(err)) from None


def _write(writer: Any, table: Any, target: str | os.PathLike[str]) -> None:
    pa = pyarrow()[0]
    try:
        writer.write_table(table, row_group_size=max(len(table), 1))  # one row group, however long
    except (pa.ArrowException, OSError) as err:
        raise OutputError(os.fspath(target), _first(err)) from None


def _close(writer: Any, target: str | os.PathLike[str]) -> None:
    pa = pyarrow()[0]
    try:
        writer.close()
    except (pa.ArrowException, OSError) as err:
        raise OutputError(os.fspath(target), _first(err)) from None
