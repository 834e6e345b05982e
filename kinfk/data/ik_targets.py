"""Inverse-kinematics targets read from a table: one link's poses, in the columns a pose table has
for it (:func:`kinfk.data.pose_columns`), so what ``kinfk pose -o`` wrote is what ``kinfk ik
--targets`` reads.

A link's target columns are, in one of these forms (found by name, in any column order):

- ``LINK.x LINK.y LINK.z`` and the quaternion ``LINK.qw LINK.qx LINK.qy LINK.qz`` (either order);
- ``LINK.x LINK.y LINK.z`` and ``LINK.roll LINK.pitch LINK.yaw`` (radians; ``LINK.roll_deg ...``: degrees);
- the 16 entries ``LINK.m00 ... LINK.m33`` of ``T_root_link``, row-major;
- for a position-only target, ``LINK.x LINK.y LINK.z`` alone (or ``LINK.m03 LINK.m13 LINK.m23``).

A quaternion within :data:`UNIT_TOL` of unit length is normalised (six printed decimals leave
about 1e-6), a rotation matrix within :data:`UNIT_TOL` of orthonormal is replaced by its nearest
rotation; anything further off, a NaN or an infinity is refused naming the row.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import IO, Any

import numpy as np

from .. import transforms
from ..errors import ConfigurationError, InputFileError
from ..numbers import NUMBER_TEXT
from .arrow import pyarrow
from .columns import MATRIX_FIELDS
from .configs import CHUNK_ROWS
from .parquet import check_row_groups, open_parquet

UNIT_TOL = 1e-5  # |norm - 1| of a quaternion, max |R^T R - I| of a matrix, taken as rounding
FORMS = {
    "quaternion": ("x", "y", "z", "qw", "qx", "qy", "qz"),
    "rpy": ("x", "y", "z", "roll", "pitch", "yaw"),
    "rpy_deg": ("x", "y", "z", "roll_deg", "pitch_deg", "yaw_deg"),
    "matrix": MATRIX_FIELDS,
}
POSITION = {"position": ("x", "y", "z"), "matrix": ("m03", "m13", "m23")}


@dataclass(frozen=True)
class TargetLayout:
    """Where a table holds one link's targets: ``form`` (a key of :data:`FORMS`, or ``position``),
    ``columns`` (the names read, in the form's field order) and ``copied`` (every other column, in
    the table's order)."""

    link: str
    form: str
    columns: tuple[str, ...]
    copied: tuple[str, ...]

    @property
    def position_only(self) -> bool:
        return len(self.columns) == 3


def target_layout(names: Sequence[str], link: str, position_only: bool, where: str) -> TargetLayout:
    """The columns of ``names`` that hold ``link``'s targets (see the module).

    Raises:
        ConfigurationError: none of the forms is complete, or two are (``where`` names the table).
    """
    present = set(names)
    forms = POSITION if position_only else FORMS
    complete = [form for form, fields in forms.items() if all(f"{link}.{f}" in present for f in fields)]
    if position_only and len(complete) == 2:
        complete = ["position"]  # x y z beside a matrix: the same position twice, x y z read
    if len(complete) > 1:
        raise ConfigurationError(f"{where}: holds {link}'s target as {' and as '.join(complete)}; keep the columns of one form")
    if not complete:
        ours = [n for n in names if n.startswith(f"{link}.")]
        links = sorted({n.rsplit(".", 1)[0] for n in names if "." in n and n.rsplit(".", 1)[1] in FORMS["quaternion"]})
        has = f"its columns of {link} are {', '.join(ours)}" if ours else f"it has no column of {link}"
        others = f" (pose columns of {', '.join(links[:10])})" if links and not ours else ""
        need = f"{link}.x {link}.y {link}.z" + ("" if position_only else f" and {link}.qw .. {link}.qz, {link}.roll ..")
        raise ConfigurationError(f"{where}: {has}{others}; expected {need} or {link}.m00 .. {link}.m33")
    fields = forms[complete[0]]
    columns = tuple(f"{link}.{f}" for f in fields)
    return TargetLayout(link, complete[0], columns, tuple(n for n in names if n not in set(columns)))


def target_poses(layout: TargetLayout, values: np.ndarray, where: str, first_row: int = 0) -> np.ndarray:
    """The (n, 4, 4) targets of ``values`` (n, len(layout.columns)), the columns in layout order;
    rows are numbered from ``first_row`` (0-based) in messages.

    Raises:
        ConfigurationError: a value is NaN or infinite, a quaternion or matrix is not a rotation.
    """
    values = np.asarray(values, dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
    if bad.size:
        raise ConfigurationError(f"{where}: row {first_row + int(bad[0])} (0-based) holds a NaN or infinite target value")
    n = len(values)
    T = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    form = layout.form
    if form == "matrix" and not layout.position_only:
        T[:] = values.reshape(n, 4, 4)
        T[:, :3, :3] = _nearest_rotations(T, where, first_row)
        return T
    T[:, :3, 3] = values[:, :3]
    if layout.position_only:
        return T
    if form == "quaternion":
        quat_wxyz = values[:, 3:7]
        norm = np.linalg.norm(quat_wxyz, axis=1)
        off = np.flatnonzero(np.abs(norm - 1.0) > UNIT_TOL)
        if off.size:
            k = int(off[0])
            raise ConfigurationError(
                f"{where}: row {first_row + k} (0-based): quaternion of length {norm[k]:.6g}; expected a unit quaternion"
            )
        T[:, :3, :3] = transforms.rotations_from_quat_wxyz(quat_wxyz / norm[:, None])
        return T
    rpy = np.radians(values[:, 3:6]) if form == "rpy_deg" else values[:, 3:6]
    T[:, :3, :3] = [transforms.from_rpy(angles) for angles in rpy]
    return T


def _nearest_rotations(T: np.ndarray, where: str, first_row: int) -> np.ndarray:
    """The rotations nearest to ``T``'s upper-left 3x3 blocks (polar decomposition, by SVD), each
    checked to be within :data:`UNIT_TOL` of it, its last row ``0 0 0 1``."""
    R = T[:, :3, :3]
    U, _, Vt = np.linalg.svd(R)
    nearest = U @ Vt
    off = np.abs(R - nearest).max(axis=(1, 2)) > UNIT_TOL
    off |= np.linalg.det(nearest) < 0
    off |= np.abs(T[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1) > UNIT_TOL
    if off.any():
        k = int(np.flatnonzero(off)[0])
        raise ConfigurationError(
            f"{where}: row {first_row + k} (0-based) is not a rigid transform (rotation part not orthonormal"
            " with determinant +1, or last row not 0 0 0 1)"
        )
    rotations: np.ndarray = nearest
    return rotations


class TargetFile:
    """The targets of ``link`` in file ``path``, chunk by chunk: a CSV with a header (the columns
    of a pose table; every other column copied), a Parquet file (row group by row group), or a .npy
    array of shape (N, 4, 4) or (N, 1, 4, 4) (what ``kinfk pose -o OUT.npy`` writes for one link).

    :meth:`chunks` yields ``(first_row, Ts, copied)``: the 0-based number of the chunk's first row,
    its (n, 4, 4) targets, and the other columns' values (a CSV's cells as text, a Parquet row
    group's pyarrow table, nothing for .npy).

    Raises:
        ConfigurationError: the header lacks the link's columns, a cell is not a number, a row is
            not a target (the message names the file and the line or row).
        InputFileError: ``path`` is missing or unreadable, or not Parquet.
    """

    def __init__(self, path: str, link: str, position_only: bool, chunk_rows: int = CHUNK_ROWS) -> None:
        self.path, self.link, self.chunk_rows = path, link, chunk_rows
        self.suffix = os.path.splitext(path)[1].lower()
        if self.suffix not in (".csv", ".npy", ".parquet"):
            raise ConfigurationError(f"{path}: targets must be .csv, .npy or .parquet, not '{self.suffix or 'no extension'}'")
        if not os.path.isfile(path):
            raise InputFileError(path, "no such file" if not os.path.exists(path) else "is not a file")
        if self.suffix == ".npy":
            self._array = _npy(path)
            self.rows = len(self._array)
            fields = POSITION["matrix"] if position_only else FORMS["matrix"]
            self.layout = TargetLayout(link, "matrix", tuple(f"{link}.{f}" for f in fields), ())
        elif self.suffix == ".parquet":
            self._reader = open_parquet(path)
            check_row_groups(self._reader, path)
            self.schema = self._reader.schema_arrow  # the copied columns' fields, for the output
            self.rows = int(self._reader.metadata.num_rows)
            self.layout = target_layout(self._reader.schema_arrow.names, link, position_only, path)
        else:
            with self._open() as handle:
                header = next(csv.reader(handle), [])
            self.rows = -1  # counted when asked (count())
            self._names = header
            self.layout = target_layout(header, link, position_only, path)
        self.copied = self.layout.copied

    def _open(self) -> IO[str]:
        try:
            return open(self.path, newline="", encoding="utf-8")
        except OSError as err:
            raise InputFileError(self.path, err.strerror or "cannot be read") from None

    def count(self) -> int:
        """The number of targets (a CSV: its rows that are not blank, one pass)."""
        if self.rows < 0:
            with self._open() as handle:
                self.rows = sum(1 for row in csv.reader(handle) if row) - 1
        return self.rows

    def chunks(self) -> Iterator[tuple[int, np.ndarray, Any]]:
        if self.suffix == ".npy":
            for start in range(0, self.rows, self.chunk_rows):
                block = np.asarray(self._array[start : start + self.chunk_rows], dtype=np.float64).reshape(-1, 16)
                yield (
                    start,
                    target_poses(self.layout, block[:, _MATRIX_INDEX[self.layout.columns[-1][-3:]]], self.path, start),
                    [],
                )
        elif self.suffix == ".parquet":
            start = 0
            for group in range(self._reader.num_row_groups):
                where = f"{self.path}, row group {group}"
                try:
                    table = self._reader.read_row_group(group)
                except (OSError, ValueError) as err:
                    raise InputFileError(where, f"cannot be read ({str(err).splitlines()[0][:200]})") from None
                values = np.stack([_numbers(table.column(name), where, name) for name in self.layout.columns], axis=1)
                yield start, target_poses(self.layout, values, where, 0), table
                start += len(table)
        else:
            yield from self._csv_chunks()

    def _csv_chunks(self) -> Iterator[tuple[int, np.ndarray, Any]]:
        index = {name: k for k, name in enumerate(self._names)}
        read = [index[name] for name in self.layout.columns]
        other = [index[name] for name in self.copied]
        with self._open() as handle:
            rows = csv.reader(handle)
            next(rows, None)
            start, line = 0, 1
            while True:
                values, copied = [], []
                for row in rows:
                    line += 1
                    if not row:
                        continue
                    if len(row) != len(self._names):
                        raise ConfigurationError(f"{self.path}:{line}: {len(row)} cells; the header names {len(self._names)}")
                    values.append([_cell(row[k], self.path, line, self._names[k]) for k in read])
                    copied.append([row[k] for k in other])
                    if len(values) == self.chunk_rows:
                        break
                if not values:
                    return
                yield start, target_poses(self.layout, np.array(values), self.path, start), copied
                start += len(values)


_MATRIX_INDEX = {"m33": list(range(16)), "m23": [3, 7, 11]}  # the flat matrix's entries a layout reads


def _cell(text: str, path: str, line: int, column: str) -> float:
    if NUMBER_TEXT.fullmatch(text.strip(" \t")) is None:
        raise ConfigurationError(f"{path}:{line}: column '{column}': '{text[:60]}' is not a number")
    return float(text)


def _numbers(column: Any, where: str, name: str) -> np.ndarray:
    """A Parquet column of numbers as float64; nulls and other types are refused."""
    pa = pyarrow()[0]
    if not (pa.types.is_floating(column.type) or pa.types.is_integer(column.type)):
        raise ConfigurationError(f"{where}: column '{name}' is {column.type}; expected numbers")
    if column.null_count:
        raise ConfigurationError(f"{where}: column '{name}' holds null; expected numbers")
    return np.asarray(column.to_numpy(), dtype=np.float64)


def _npy(path: str) -> np.ndarray:
    try:
        array: np.ndarray = np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError) as err:
        raise ConfigurationError(f"{path}: not a readable .npy file ({str(err).splitlines()[0][:200]})") from None
    if array.ndim == 4 and array.shape[1] == 1:
        array = array[:, 0]
    if array.ndim != 3 or array.shape[1:] != (4, 4) or array.dtype.kind not in "fiu":
        raise ConfigurationError(
            f"{path}: array of shape {array.shape}, dtype {array.dtype}; expected (N, 4, 4) or (N, 1, 4, 4) numbers"
        )
    return array
