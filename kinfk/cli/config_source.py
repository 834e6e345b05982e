"""Batches of configurations read in (``pose --configs``, ``view --trajectory``): CSV or .npy, chunk by chunk.

Memory stays that of one chunk whatever the number of rows: CSV is read a chunk of lines at a
time, .npy is read a chunk of rows at a time after its header is checked against the file's
length (the outputs, :mod:`kinfk.cli.output`, are appended per chunk too). Numbers in a CSV
follow the URDF reader's grammar (ASCII decimal, no ``1_0``), as ``-q`` values do.
"""

from __future__ import annotations

import csv
import itertools
import os
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO

import numpy as np

from ..errors import InputFileError, UnknownNameError
from ..robot import Robot
from .args import note
from .command import UsageError

CHUNK_ROWS = 16_384
CONFIG_FORMATS = (".csv", ".npy")

# The URDF reader's number grammar (kinfk.urdf.safexml): plain ASCII decimal, where float() would also
# take '1_0' as 10 and Arabic-Indic or fullwidth digits; inf and nan parse, to be refused as such.
_NUMBER = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?(?:inf|infinity|nan)"
NUMBER = re.compile(_NUMBER, re.IGNORECASE)
_FIELD = re.compile(rb"[ \t\r\n]*(?:" + _NUMBER.encode() + rb")[ \t\r\n]*", re.IGNORECASE)  # blanks as in XML
_PLAIN = b"0123456789.eE+-, \t\r\n"  # a chunk of only these bytes needs no per-field check (see _parse)


class ConfigSource:
    """Configurations from ``path`` (.csv with a header of joint names, or .npy of shape (N, dof)).

    Iterating yields float arrays of shape (n <= chunk_rows, dof) in ``joint_names`` order; joints
    missing from a CSV header sit at 0 (listed in ``missing``).
    """

    def __init__(self, path: str, joint_names: Sequence[str], robot_name: str, chunk_rows: int | None = None) -> None:
        self.path, self.joint_names = path, tuple(joint_names)
        self.chunk_rows = chunk_rows or CHUNK_ROWS  # read at call time, so tests can lower it
        self.missing: tuple[str, ...] = ()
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
            header = handle.readline()
        self._columns = self._header(header, robot_name)
        given = set(self._columns)
        self.missing = tuple(n for k, n in enumerate(self.joint_names) if k not in given)
        self.rows = None  # counted only when an output needs it (see count())

    def _open(self) -> IO[bytes]:
        try:
            return open(self.path, "rb")  # bytes: line numbers and counts cannot disagree with a decoder's
        except OSError as err:
            raise InputFileError(self.path, err.strerror or "cannot be read") from None

    def _header(self, header: bytes, robot_name: str) -> list[int]:
        """The CSV header line -> the joint index of each column; every problem names line 1."""
        if header.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in header:
            raise UsageError(f"{self.path}:1: UTF-16 text; expected a UTF-8 (or ASCII) CSV")
        body = header.removeprefix(b"\xef\xbb\xbf")
        try:
            text = body.decode("utf-8")
        except UnicodeDecodeError as err:
            raise UsageError(f"{self.path}:1: not UTF-8 (byte 0x{body[err.start]:02x}, Latin-1?); expected a UTF-8 CSV") from None
        row = next(csv.reader([text.rstrip("\r\n")], skipinitialspace=True), [])  # RFC 4180: "a,b" is one name
        columns = [c.strip() for c in row]
        if not text.strip() or any(not c for c in columns):
            raise UsageError(f"{self.path}:1: expected a header of joint names, e.g. {','.join(self.joint_names[:3])}")
        index = {name: k for k, name in enumerate(self.joint_names)}
        seen: dict[str, int] = {}  # name -> its column (1-based): one pass, however long the header
        for number, column in enumerate(columns, start=1):
            if column not in index:
                raise UsageError(f"{self.path}:1: header: {UnknownNameError('joint', column, self.joint_names, robot_name)}")
            if column in seen:
                raise UsageError(
                    f"{self.path}:1: joint '{column}' appears twice in the header (columns {seen[column]} and {number})"
                )
            seen[column] = number
        return [index[c] for c in columns]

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
                    chunk = chunk.reshape(n, width).astype(float)
                    self._finite(chunk, start)
                    yield chunk
            return
        with self._open() as handle:
            next(handle)
            numbered = ((n, line) for n, line in enumerate(handle, start=2) if line.strip())  # blank lines skipped
            while lines := list(itertools.islice(numbered, self.chunk_rows)):
                yield self._parse(lines)

    def _parse(self, rows: list[tuple[int, bytes]]) -> np.ndarray:
        """Rows of (line number, bytes) -> (n, dof) joint values; every problem names its line."""
        width = len(self._columns)
        fields = [line.split(b",") for _, line in rows]
        for (line_no, _), row in zip(rows, fields, strict=True):
            if len(row) != width:
                raise UsageError(
                    f"{self.path}:{line_no}: {len(row)} values; expected {width} numbers per row (the header names {width} joints)"
                )
        # Digits, signs, '.', 'e' and blanks alone can only spell what both the grammar and float()
        # take (or what float() refuses too); only other bytes (inf, nan, '_', non-ASCII) need a check.
        plain = not b"".join(line for _, line in rows).translate(None, _PLAIN)
        try:
            if not plain and not all(_FIELD.fullmatch(text) for row in fields for text in row):
                raise ValueError
            values = np.array(fields, dtype=float)
        except ValueError:
            # the grammar is a subset of float()'s, so a field numpy refused is one the grammar refuses
            line_no, text = next((n, t) for (n, _), row in zip(rows, fields, strict=True) for t in row if not _FIELD.fullmatch(t))
            shown = "".join(
                c if c.isprintable() else repr(c)[1:-1] for c in text.strip()[:60].decode("utf-8", "backslashreplace")
            )
            raise UsageError(f"{self.path}:{line_no}: '{shown}' is not a number; expected {width} numbers per row") from None
        bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
        if bad.size:
            raise UsageError(f"{self.path}:{rows[int(bad[0])][0]}: NaN or infinite joint value; expected finite numbers")
        q = np.zeros((values.shape[0], len(self.joint_names)))
        q[:, self._columns] = values
        return q

    def _finite(self, values: np.ndarray, first_row: int) -> None:
        bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
        if bad.size:
            raise UsageError(
                f"{self.path}: row {first_row + int(bad[0])} (0-based) holds a NaN or infinite joint value; expected finite numbers"
            )


def read_configs(path: str, robot: Robot) -> ConfigSource:
    """The configurations in ``path`` for ``robot``; joints its CSV header leaves out (they sit at 0)
    are said once on stderr."""
    source = ConfigSource(path, robot.joint_names, robot.name)  # looked up here, so tests can patch it
    if source.missing:
        note(f"joints not in {path} sit at 0: {', '.join(source.missing)}")
    return source
