"""Streaming batches of configurations: CSV or .npy in, CSV, .npy or JSON Lines out, chunk by chunk.

Memory stays that of one chunk whatever the number of rows: CSV is read a chunk of lines at a
time, .npy is read a chunk of rows at a time after its header is checked against the file's
length, and outputs are appended per chunk (an .npy header is written first, for which a CSV
input is counted once). An output file is written as ``OUT.kinfk-partial-PID`` next to it and
renamed only when complete, so a failure leaves nothing half-written (see :func:`atomic_output`).
Numbers in a CSV follow the URDF reader's grammar (ASCII decimal, no ``1_0``); CSV output is
RFC 4180 (csv module) and JSON output is strict JSON (non-finite numbers are ``null``).
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import IO, Any

import numpy as np

from .. import transforms
from ..errors import InputFileError, OutputError, UnknownNameError, UsageError

CHUNK_ROWS = 16_384
CONFIG_FORMATS = (".csv", ".npy")
OUTPUT_FORMATS = (".csv", ".npy", ".jsonl")
PARTIAL = ".kinfk-partial-"  # OUT + PARTIAL + PID: an output being written

# The URDF reader's number grammar (kinfk.urdf.safexml): plain ASCII decimal, where float() would also
# take '1_0' as 10 and Arabic-Indic or fullwidth digits; inf and nan parse, to be refused as such.
_NUMBER = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?(?:inf|infinity|nan)"
NUMBER = re.compile(_NUMBER, re.IGNORECASE)
_FIELD = re.compile(rb"[ \t\r\n]*(?:" + _NUMBER.encode() + rb")[ \t\r\n]*", re.IGNORECASE)  # blanks as in XML
_PLAIN = b"0123456789.eE+-, \t\r\n"  # a chunk of only these bytes needs no per-field check (see _parse)
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")  # what spreadsheets read as the start of a formula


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


class _Sink:
    """A file handle whose write failures are :class:`OutputError` naming ``name``."""

    def __init__(self, handle: IO, name: str) -> None:
        self._handle, self.name = handle, name

    def write(self, data: Any) -> int:
        try:
            return self._handle.write(data)
        except OSError as err:
            raise OutputError(self.name, err.strerror or str(err)) from None

    def flush(self) -> None:
        try:
            self._handle.flush()
        except OSError as err:
            raise OutputError(self.name, err.strerror or str(err)) from None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. another user's process: alive
        return True
    return True


def _remove_stale_partials(target: Path) -> None:
    """Remove ``TARGET.kinfk-partial-PID`` files left by runs that were killed (their PID is gone)."""
    prefix = target.name + PARTIAL
    try:
        entries = [e.name for e in os.scandir(target.parent) if e.name.startswith(prefix)]
    except OSError:
        return  # an unreadable folder: creating the temporary file will say what is wrong
    for name in entries:
        pid = name[len(prefix) :]
        if pid.isascii() and pid.isdigit() and int(pid) > 0 and (int(pid) == os.getpid() or not _alive(int(pid))):
            try:
                os.unlink(target.parent / name)
            except OSError:
                pass  # another run removed it first, or it is not ours to remove: leave it visible


@contextmanager
def atomic_output(path: str | None, binary: bool) -> Iterator[Any]:
    """A handle for ``path`` (stdout when None) that appears under its name only on success.

    The data goes to ``PATH.kinfk-partial-PID`` in the output's folder (the rename needs the same
    file system), removed on any error and on SIGINT, SIGTERM and SIGHUP (the CLI turns these into
    exceptions). kill -9 cannot be caught, so the name is visible (no leading dot), says what it is,
    and holds the PID: the next run writing the same output removes it once that PID is gone. (An
    O_TMPFILE file, which the kernel reclaims, is Linux-only and unsupported on some file systems.
    The PID is this machine's: a live run on another machine sharing the folder could look dead,
    and then fails at its rename with exit code 3 rather than leaving a wrong file.)
    Created with mode 0666 & ~umask, like any new file. An existing device or FIFO (say a link to
    /dev/null) is written in place: renaming over it would replace it with a plain file.
    """
    if path is None:
        yield sys.stdout.buffer if binary else sys.stdout
        return
    target = Path(path)
    if target.is_dir():
        raise UsageError(f"{path}: is a folder; expected an output file name")
    if not target.parent.is_dir():
        raise InputFileError(str(target.parent), "no such folder for the output")
    options: dict[str, Any] = {"mode": "wb"} if binary else {"mode": "w", "newline": "", "encoding": "utf-8"}
    tmp = None
    if not target.exists() or target.is_file():
        _remove_stale_partials(target)
        tmp = target.with_name(f"{target.name}{PARTIAL}{os.getpid()}")
    try:
        try:
            if tmp is None:
                handle = open(target, **options)
            else:
                handle = os.fdopen(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), **options)
        except OSError as err:
            raise OutputError(path, err.strerror or str(err)) from None
        try:
            sink = _Sink(handle, path)
            yield sink
            sink.flush()
            try:
                handle.close()
                if tmp is not None:
                    os.replace(tmp, target)
            except OSError as err:
                raise OutputError(path, err.strerror or str(err)) from None
        finally:
            with suppress(OSError):
                handle.close()  # after an error: the buffered data goes nowhere, the descriptor is freed
    except BaseException:
        if tmp is not None:
            with suppress(FileNotFoundError):
                os.unlink(tmp)
        raise


def json_safe(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None, so ``json.dumps`` writes valid JSON
    (``null``, as JavaScript's JSON.stringify and pandas do) instead of ``Infinity`` or ``NaN``."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def csv_text(name: str) -> str:
    """A name for a CSV cell: one starting like a formula (= + - @) gets a leading ' so spreadsheets
    show it as text (quotes alone do not stop Excel evaluating it; OWASP's CSV injection advice)."""
    return "'" + name if name.startswith(_FORMULA_START) else name


def write_poses(
    source: ConfigSource,
    links: Sequence[str],
    solve: Callable[[np.ndarray], list[np.ndarray]],
    out: str | None,
    progress: Callable[[int], None] = lambda n: None,
    stdout_format: str = ".csv",
) -> int:
    """Solve every chunk of ``source`` and write each configuration's link poses; returns rows written.

    ``solve(q)`` returns one (n, 4, 4) array per link. CSV and JSON Lines hold per link
    ``x, y, z, qw, qx, qy, qz``; .npy holds the (N, len(links), 4, 4) matrices. The format is
    ``out``'s extension, or ``stdout_format`` (.csv or .jsonl) when ``out`` is None.
    """
    suffix = Path(out).suffix.lower() if out else stdout_format
    if suffix not in OUTPUT_FORMATS:
        raise UsageError(f"-o {out}: output must be .csv, .npy or .jsonl")
    rows = 0
    with atomic_output(out, binary=suffix == ".npy") as handle:
        if suffix == ".npy":
            expected = source.count()
            header = {"descr": "<f8", "fortran_order": False, "shape": (expected, len(links), 4, 4)}
            np.lib.format.write_array_header_2_0(handle, header)
        elif suffix == ".csv":
            fields = ("x", "y", "z", "qw", "qx", "qy", "qz")
            csv.writer(handle, lineterminator="\n").writerow([csv_text(f"{link}.{c}") for link in links for c in fields])
        for q in source:
            Ts = np.stack(solve(q), axis=1)  # (n, L, 4, 4)
            if suffix == ".npy":
                handle.write(np.ascontiguousarray(Ts, dtype="<f8").tobytes())
            else:
                flat = np.concatenate([Ts[..., :3, 3], transforms.as_quaternion_wxyz(Ts[..., :3, :3])], axis=-1)  # (n, L, 7)
                if suffix == ".csv":
                    np.savetxt(handle, flat.reshape(len(q), -1), delimiter=",", fmt="%.17g")  # numbers need no quotes
                else:
                    finite = np.isfinite(flat).all(axis=(1, 2))
                    for row, ok in zip(flat.tolist(), finite, strict=True):
                        record = {link: {"xyz": r[:3], "quat_wxyz": r[3:]} for link, r in zip(links, row, strict=True)}
                        handle.write(json.dumps({"poses": record if ok else json_safe(record)}, allow_nan=False) + "\n")
            rows += len(q)
            progress(len(q))
        if suffix == ".npy" and rows != expected:  # the header's shape must be what was written
            raise UsageError(f"{source.path}: changed while being read ({rows} configurations, {expected} counted before)")
    return rows
