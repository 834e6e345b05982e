"""Batches of configurations read in (``pose --configs``, ``view --trajectory``): CSV or .npy, chunk by chunk;
for ``pose``, Parquet files too (:func:`parquet_jobs`; :mod:`kinfk.data` reads and writes them).

Memory stays that of one chunk whatever the number of rows: CSV is read a chunk of lines at a
time, .npy is read a chunk of rows at a time after its header is checked against the file's
length (the outputs, :mod:`kinfk.cli.output`, are appended per chunk too). Numbers in a CSV
follow the URDF reader's grammar (:mod:`kinfk.numbers`: ASCII decimal, no ``1_0``), as ``-q`` values do.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import operator
import os
import re
from collections.abc import Collection, Iterator, Mapping, Sequence
from pathlib import Path
from typing import IO

import numpy as np

from ..data.files import dataset_files
from ..data.parquet import check_row_groups, open_parquet
from ..data.states import layout
from ..errors import InputFileError, printable
from ..numbers import CELL, NUMBER_TEXT  # a cell: a number of the one grammar, XML blanks around it, maybe a deg suffix
from ..robot import Robot
from .args import note, why_not_in_q
from .command import UsageError
from .config_header import expected_csv, read_header

CHUNK_ROWS = 16_384
NUMBER = NUMBER_TEXT  # a CSV's number is kinfk.numbers' (tests/test_batch_failures.py holds it to the URDF reader's)
CONFIG_FORMATS = (".csv", ".npy")

_PLAIN = b"0123456789.eE+-, \t\r\n"  # a chunk of only these bytes needs no per-field check (see _parse)
_BLANKS = b" \t\r\n"  # around a cell, as around a number


class ConfigSource:
    """Configurations from ``path`` (.csv with a header of joint names, or .npy of shape (N, dof)).

    Iterating yields float arrays of shape (n <= chunk_rows, dof) in ``joint_names`` order (radians
    and metres); joints missing from a CSV header sit at 0 (listed in ``missing``). :meth:`chunks`
    also yields the cells of the CSV's columns that are not joints (``extra_names``), to copy.

    A CSV cell may carry a ``deg`` suffix (``90deg``), as ``-q`` values do; ``all_degrees`` (--deg)
    reads every angle as degrees. Joints in ``prismatic`` take metres only. ``not_in_q`` names the
    robot's other joints with why they take no value; ``strict_columns`` refuses every column that is
    not a joint (see :mod:`kinfk.cli.config_header`).
    """

    def __init__(
        self,
        path: str,
        joint_names: Sequence[str],
        robot_name: str,
        chunk_rows: int | None = None,
        *,
        prismatic: Collection[str] = (),
        not_in_q: Mapping[str, str] | None = None,
        strict_columns: bool = False,
        all_degrees: bool = False,
    ) -> None:
        self.path, self.joint_names = path, tuple(joint_names)
        self.chunk_rows = chunk_rows or CHUNK_ROWS  # read at call time, so tests can lower it
        self.missing: tuple[str, ...] = ()
        self.extra_names: tuple[str, ...] = ()
        self.all_degrees = all_degrees
        self._angular = np.array([name not in prismatic for name in self.joint_names], dtype=bool)  # per joint of q
        suffix = Path(path).suffix.lower()
        if suffix not in CONFIG_FORMATS:
            raise UsageError(f"{path}: configurations must be .csv or .npy, not '{suffix or 'no extension'}'")
        if not os.path.isfile(path):
            raise InputFileError(path, "no such file" if not os.path.exists(path) else "is not a file")
        if suffix == ".npy":
            self._npy = self._npy_header(path, len(self.joint_names))
            self.rows: int | None = self._npy[0]
            return
        with self._open() as handle:
            try:
                line = handle.readline()
            except MemoryError:  # a header line of gigabytes
                raise UsageError(f"{path}:1: the header line does not fit in memory; expected a line of joint names") from None
        self._header = read_header(path, line, self.joint_names, robot_name, not_in_q or {}, strict_columns)
        self._columns = list(self._header.joints)
        given = set(self._columns)
        self.missing = tuple(n for k, n in enumerate(self.joint_names) if k not in given)
        self.extra_names = self._header.extra_names
        self.rows = None  # counted only when an output needs it (see count())

    def _open(self) -> IO[bytes]:
        try:
            return open(self.path, "rb")  # bytes: line numbers and counts cannot disagree with a decoder's
        except OSError as err:
            raise InputFileError(self.path, err.strerror or "cannot be read") from None

    def count(self) -> int:
        """Number of configurations (for a CSV: one pass over the file)."""
        if self.rows is None:
            with self._open() as handle:
                next(handle, None)
                self.rows = sum(1 for line in handle if line.strip())
        return self.rows

    @staticmethod
    def _npy_header(path: str, dof: int) -> tuple[int, np.dtype, int]:
        """(rows, dtype, data offset) of a C-order (rows, dof) numeric .npy file, read without loading it.

        numpy's header reader evaluates literals only (no pickle); everything it lets through that
        would make a wrong or unreadable output is refused here: negative or non-integer dims, another
        width, non-numeric dtypes, Fortran order, and a data length other than the header's.
        """
        try:
            with open(path, "rb") as handle:
                version = np.lib.format.read_magic(handle)
                readers = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
                if version not in readers:
                    raise ValueError(f"format version {version} is not supported; save it with numpy.save")
                shape, fortran, dtype = readers[version](handle)
                offset = handle.tell()
            data_bytes = os.path.getsize(path) - offset
        except (ValueError, TypeError, OSError) as err:
            reason = re.sub(r"<ast\.(\w+) object at 0x[0-9a-f]+>", r"a \1", str(err).splitlines()[0] if str(err) else "")
            raise UsageError(f"{path}: not a readable .npy file ({reason[:200] or type(err).__name__})") from None
        if any(type(n) is not int or n < 0 for n in shape):
            raise UsageError(f"{path}: impossible shape {shape} in the header; expected (N, {dof}) with N >= 0")
        if len(shape) != 2 or shape[1] != dof:
            raise UsageError(f"{path}: array of shape {shape}; expected (N, {dof}), one row of joint values per configuration")
        if fortran or dtype.kind not in "fiu" or dtype.hasobject:
            raise UsageError(
                f"{path}: expected a C-order array of numbers, got dtype {dtype}{' (Fortran order)' if fortran else ''}"
            )
        if data_bytes != shape[0] * shape[1] * dtype.itemsize:
            raise UsageError(
                f"{path}: the header says {shape[0]} rows of {shape[1]} {dtype} ({shape[0] * shape[1] * dtype.itemsize}"
                f" bytes) but the file holds {data_bytes} bytes of data; expected a complete numpy.save file"
            )
        return shape[0], dtype, offset

    def __iter__(self) -> Iterator[np.ndarray]:
        for q, _ in self.chunks():
            yield q

    def chunks(self) -> Iterator[tuple[np.ndarray, list[list[str]]]]:
        """Chunks of (n, dof) configurations, each with its rows' cells of the columns that are not
        joints (``extra_names``; an empty list when there are none)."""
        if hasattr(self, "_npy"):
            # Read chunk by chunk rather than memory-mapping, so resident memory stays one chunk.
            rows, dtype, offset = self._npy
            width = len(self.joint_names)
            with self._open() as handle:
                handle.seek(offset)
                for start in range(0, rows, self.chunk_rows):
                    n = min(self.chunk_rows, rows - start)
                    chunk = np.fromfile(handle, dtype=dtype, count=n * width)
                    if chunk.size != n * width:  # the file shrank after its header was checked
                        raise UsageError(f"{self.path}: file ends after {start + chunk.size // max(width, 1)} of {rows} rows")
                    chunk = chunk.reshape(n, width).astype(float)  # binary numbers (dtype checked): no text to read
                    self._finite(chunk, start)
                    if self.all_degrees:
                        chunk[:, self._angular] = np.radians(chunk[:, self._angular])
                    yield chunk, []
            return
        with self._open() as handle:
            next(handle)
            numbered = ((n, line) for n, line in enumerate(handle, start=2) if line.strip())  # blank lines skipped
            while True:
                try:  # a line of gigabytes: one line naming the file, not numpy's MemoryError
                    lines = list(itertools.islice(numbered, self.chunk_rows))
                    parsed = self._parse(lines) if lines else None
                except MemoryError:
                    raise UsageError(
                        f"{self.path}: a chunk of {self.chunk_rows} rows does not fit in memory (a line too long?)"
                    ) from None
                if parsed is None:
                    return
                yield parsed

    def _parse(self, rows: list[tuple[int, bytes]]) -> tuple[np.ndarray, list[list[str]]]:
        """Rows of (line number, bytes) -> (n, dof) joint values and the other columns' cells; every
        problem names its line."""
        header = self._header
        width, extra = header.width, header.extra
        if extra and any(b'"' in line for _, line in rows):  # a quoted cell may hold a comma
            fields = [_split_quoted(self.path, n, line) if b'"' in line else line.split(b",") for n, line in rows]
        else:
            fields = [line.split(b",") for _, line in rows]
        for (line_no, _), row in zip(rows, fields, strict=True):
            if len(row) != width:
                what = f"{width} values per row (the header names {width} columns)" if extra else (
                    f"{width} numbers per row (the header names {width} joints)"
                )  # fmt: skip
                raise UsageError(f"{self.path}:{line_no}: {len(row)} values; expected {what}")
        copied: list[list[str]] = []
        if extra:
            places = [k for k, _ in extra]
            try:  # one decode per cell, no call: the common case of a valid UTF-8 file
                copied = [[row[k].strip(_BLANKS).decode() for k in places] for row in fields]
            except UnicodeDecodeError:  # find and name the line
                copied = [[_cell(self.path, n, row[k]) for k in places] for (n, _), row in zip(rows, fields, strict=True)]
        # Digits, signs, '.', 'e' and blanks alone can only spell what both the grammar and float()
        # take (or what float() refuses too); only other bytes (inf, nan, '_', 'deg', non-ASCII) need a check.
        text = b"".join(line for _, line in rows)
        plain = not text.translate(None, _PLAIN)
        if extra:
            pick = operator.itemgetter(*header.positions)
            fields = [[pick(row)] for row in fields] if len(header.positions) == 1 else list(map(pick, fields))
            if not plain:  # the other columns' text may be what is not plain: look at the joints' cells alone
                text = b",".join(b",".join(row) for row in fields)
                plain = not text.translate(None, _PLAIN)
        suffixed = None
        try:
            if not plain and not all(CELL.fullmatch(t) for row in fields for t in row):
                raise ValueError
            if not plain and b"deg" in text:
                suffixed = np.array([[t.rstrip().endswith(b"deg") for t in row] for row in fields], dtype=bool).reshape(
                    len(fields), len(self._columns)
                )
                fields = [[t.replace(b"deg", b"") for t in row] for row in fields]
            values = np.array(fields, dtype=float).reshape(len(fields), len(self._columns))
        except ValueError:
            # the grammar is a subset of float()'s, so a field numpy refused is one the grammar refuses
            line_no, c, t = next(
                (n, c, t) for (n, _), row in zip(rows, fields, strict=True) for c, t in enumerate(row) if not CELL.fullmatch(t)
            )
            expected = f"a number for joint '{self.joint_names[self._columns[c]]}'" if extra else f"{width} numbers per row"
            raise UsageError(f"{self.path}:{line_no}: '{_shown(t)}' is not a number; expected {expected}") from None
        bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
        if bad.size:
            raise UsageError(f"{self.path}:{rows[int(bad[0])][0]}: NaN or infinite joint value; expected finite numbers")
        angular = self._angular[self._columns]  # per joint column
        if suffixed is not None:
            wrong = suffixed & ~angular
            if wrong.any():
                r, c = (int(i) for i in np.argwhere(wrong)[0])
                joint = self.joint_names[self._columns[c]]
                raise UsageError(f"{self.path}:{rows[r][0]}: joint '{joint}' is prismatic; give metres, not degrees")
        degrees = suffixed
        if self.all_degrees:
            degrees = np.broadcast_to(angular, values.shape) if degrees is None else degrees | angular
        if degrees is not None:
            values = np.where(degrees, np.radians(values), values)
        q = np.zeros((values.shape[0], len(self.joint_names)))
        q[:, self._columns] = values
        return q, copied

    def _finite(self, values: np.ndarray, first_row: int) -> None:
        bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
        if bad.size:
            raise UsageError(
                f"{self.path}: row {first_row + int(bad[0])} (0-based) holds a NaN or infinite joint value; expected finite numbers"
            )


def _shown(text: bytes) -> str:
    """A cell as a message shows it: at most 60 characters, escaped as every output is (printable)."""
    return printable(text.strip()[:60].decode("utf-8", "backslashreplace"), None)


def _split_quoted(path: str, line_no: int, line: bytes) -> list[bytes]:
    """The cells of a line holding a quoted cell, read as RFC 4180 (a quoted cell may hold commas)."""
    try:
        text = line.decode("utf-8")
    except UnicodeDecodeError:
        raise UsageError(f"{path}:{line_no}: not UTF-8; expected a UTF-8 CSV") from None
    try:
        return [cell.encode("utf-8") for cell in next(csv.reader([text.rstrip("\r\n")]), [])]
    except csv.Error as err:  # a cell over the csv module's field limit, a bare CR
        raise UsageError(f"{path}:{line_no}: not CSV ({err}); {expected_csv()}") from None


def _cell(path: str, line_no: int, cell: bytes) -> str:
    """A cell of a column that is not a joint, as text (blanks around it dropped)."""
    try:
        return cell.strip(_BLANKS).decode("utf-8")
    except UnicodeDecodeError:
        raise UsageError(f"{path}:{line_no}: '{_shown(cell)}' is not UTF-8; expected a UTF-8 CSV") from None


def add_strict_columns_option(parser: argparse.ArgumentParser, extra_use: str) -> None:
    parser.add_argument(
        "--strict-columns",
        action="store_true",
        help=f"refuse a batch CSV column that is not a joint (default: listed on stderr and {extra_use}; a column"
        " named close to a joint the header lacks is refused either way, as a likely typo)",
    )


def read_configs(
    path: str, robot: Robot, *, strict_columns: bool = False, all_degrees: bool = False, extra_use: str = "not used"
) -> ConfigSource:
    """The configurations in ``path`` for ``robot``; joints its CSV header leaves out (they sit at 0)
    and columns that are not joints (``extra_use`` says what becomes of them) are said once on stderr."""
    independent = set(robot.joint_names)
    not_in_q = {j.name: why_not_in_q(robot, j.name) for j in robot.joints if j.name not in independent}
    prismatic = {j.name for j in robot.joints if j.type == "prismatic"}
    source = ConfigSource(  # looked up here, so tests can patch it
        path, robot.joint_names, robot.name, prismatic=prismatic, not_in_q=not_in_q,
        strict_columns=strict_columns, all_degrees=all_degrees,
    )  # fmt: skip
    if source.extra_names:
        names = ", ".join(f'"{n}"' if not n or n != n.strip() or "," in n else n for n in source.extra_names)
        note(f"columns of {path} that are not joints, {extra_use}: {names} (--strict-columns refuses them)")
    if source.missing:
        note(f"joints not in {path} sit at 0: {', '.join(source.missing)}")
    return source


def is_parquet(path: str) -> bool:
    """Whether ``--configs path`` means Parquet: a .parquet file, a folder, or a glob pattern."""
    if os.path.isfile(path):
        return path.lower().endswith(".parquet")
    return os.path.isdir(path) or path.lower().endswith(".parquet") or any(c in path for c in "*?[")


def parquet_jobs(
    configs: str, output: str | None, robot: Robot, state_column: str | None, state_order: list[str] | None, strict_columns: bool
) -> list[tuple[str, str, int]]:
    """``(input, output, rows)`` of every Parquet file of ``configs`` (a file, a folder, a glob),
    each file's columns checked for ``robot`` (a bad one is an error before anything is written);
    joints they leave at 0 and the columns they copy are said once on stderr, as for a CSV."""
    if output is None:
        raise UsageError("Parquet --configs needs -o OUT.parquet or -o FOLDER (Parquet is not printed)")
    files = dataset_files(configs)
    one = os.path.isfile(configs)
    folder = os.path.isdir(output) or output.endswith(("/", os.sep))
    if not one and not folder and os.path.exists(output):
        raise UsageError(f"-o {output}: is a file; a folder or a glob of Parquet files is written to a folder")
    if not one and output.lower().endswith(".parquet") and not folder:
        raise UsageError(f"-o {output}: {configs} holds {len(files)} file(s); give a folder, one output per input")
    if one and not folder and not output.lower().endswith(".parquet"):
        raise UsageError(f"-o {output}: Parquet output must be OUT.parquet or a folder")
    said: dict[tuple[tuple[str, ...], tuple[str, ...]], list[str]] = {}
    jobs = []
    for source, relative in files:
        reader = open_parquet(source)
        check_row_groups(reader, str(source))  # every file's row groups within the limit before any is written
        plan = layout(reader.schema_arrow.names, robot, state_column=state_column, state_order=state_order, where=str(source))
        if strict_columns and plan.copied:
            raise UsageError(f"{source}: columns that are not joints: {', '.join(plan.copied)} (--strict-columns)")
        said.setdefault((plan.copied, plan.missing), []).append(str(source))
        target = os.path.join(output, *relative.parts) if (folder or not one) else output
        jobs.append((str(source), target, int(reader.metadata.num_rows)))
    for (copied, missing), sources in said.items():
        where = sources[0] if len(sources) == 1 else configs if len(said) == 1 else f"{sources[0]} (and {len(sources) - 1} more)"
        if copied:
            names = ", ".join(f'"{n}"' if not n or n != n.strip() or "," in n else n for n in copied)
            note(f"columns of {where} that are not joints, copied to the output: {names} (--strict-columns refuses them)")
        if missing:
            note(f"joints not in {where} sit at 0: {', '.join(missing)}")
    return jobs
