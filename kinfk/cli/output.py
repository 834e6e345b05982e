"""Outputs written out: a file that appears only when complete, CSV cells and JSON values that stay
safe, and the poses of a batch (CSV, .npy or JSON Lines), appended chunk by chunk.

An output file is written as ``OUT.kinfk-partial-PID`` next to it and renamed only when complete,
so a failure leaves nothing half-written (see :func:`atomic_output`). Memory stays that of one
chunk whatever the number of rows (an .npy header is written first, for which a CSV input is
counted once). CSV output is RFC 4180 (csv module) and JSON output is strict JSON (non-finite
numbers are ``null``).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import IO, Any

import numpy as np

from ..data.configs import ConfigSource
from ..data.files import PARTIAL, remove_stale_partials
from ..errors import InputFileError, OutputError, printable
from ..numbers import JSON_NUMBER, NUMBER_TEXT
from .command import UsageError
from .options.orientation import DEFAULT_ORIENTATION, Orientation

OUTPUT_FORMATS = (".csv", ".npy", ".jsonl")
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")  # what spreadsheets read as the start of a formula


class _Sink:
    """A file handle whose write failures are :class:`OutputError` naming ``name``."""

    def __init__(self, handle: IO[Any], name: str) -> None:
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
    if os.path.isdir(target):  # os.path's: Path.is_dir raises for a name over 255 bytes
        raise UsageError(f"{path}: is a folder; expected an output file name")
    if not os.path.isdir(target.parent):
        raise InputFileError(str(target.parent), "no such folder for the output")
    options: dict[str, Any] = {"mode": "wb"} if binary else {"mode": "w", "newline": "", "encoding": "utf-8"}
    tmp = None
    if not os.path.exists(target) or os.path.isfile(target):
        remove_stale_partials(target)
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
            with suppress(OSError):  # never created (a name too long, say): the error that got here is the one to say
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
    """A name for a CSV cell: its control, bidi and invisible characters escaped (:func:`printable`:
    a CSV is read in terminals and CI logs too, and a cell then holds no line break), and one
    starting like a formula (= + - @) with a leading ' so spreadsheets show it as text (quotes
    alone do not stop Excel evaluating it; OWASP's CSV injection advice)."""
    name = printable(name, None)
    return "'" + name if name.startswith(_FORMULA_START) else name


def copied_csv(cell: str) -> str:
    """A copied cell (of an input column that is not a joint) for a CSV output: a number as it was
    written, any other text escaped and made safe for spreadsheets (:func:`csv_text`)."""
    if cell.startswith(_FORMULA_START) and NUMBER_TEXT.fullmatch(cell):  # only such a start needs the grammar
        return cell
    return csv_text(cell)


def copied_json(cell: str) -> str:
    """A copied cell as a JSON value: a finite number in JSON's grammar as written (a nanosecond time
    stamp keeps every digit), another finite number as its float, an empty cell null, other text (and
    ``nan``, ``inf`` or ``1e999``, which JSON readers would take as infinite) a string."""
    if NUMBER_TEXT.fullmatch(cell) and math.isfinite(float(cell)):
        return cell if JSON_NUMBER.fullmatch(cell) else repr(float(cell))
    return "null" if not cell else json.dumps(cell)


def _csv_lines(rows: list[list[str]]) -> list[str]:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(rows)
    return buffer.getvalue().split("\n")[:-1]  # cells hold no newline: copied_csv escaped any


def write_poses(
    source: ConfigSource,
    links: Sequence[str],
    solve: Callable[[np.ndarray], list[np.ndarray]],
    out: str | None,
    progress: Callable[[int], None] = lambda n: None,
    stdout_format: str = ".csv",
    orientation: Orientation = DEFAULT_ORIENTATION,
) -> int:
    """Solve every chunk of ``source`` and write each configuration's link poses; returns rows written.

    ``solve(q)`` returns one (n, 4, 4) array per link. CSV and JSON Lines hold per link
    ``x, y, z`` and the quaternion in ``orientation``'s order (``qw, qx, qy, qz`` by default);
    .npy holds the (N, len(links), 4, 4) matrices. The format is ``out``'s extension, or
    ``stdout_format`` (.csv or .jsonl) when ``out`` is None. The source's columns that are not
    joints are copied to CSV (first, as in the input) and JSON Lines (keys before ``poses``).
    """
    suffix = Path(out).suffix.lower() if out else stdout_format
    if suffix not in OUTPUT_FORMATS:
        raise UsageError(f"-o {out}: output must be .csv, .npy or .jsonl")
    extra = source.extra_names if suffix != ".npy" else ()
    if suffix == ".jsonl" and "poses" in extra:
        raise UsageError(f"{source.path}: its column 'poses' would clash with the JSON Lines key 'poses'; rename it")
    keys = [f"{json.dumps(name)}: " for name in extra]
    rows, quat = 0, orientation.quat_key
    with atomic_output(out, binary=suffix == ".npy") as handle:
        if suffix == ".npy":
            expected = source.count()
            header = {"descr": "<f8", "fortran_order": False, "shape": (expected, len(links), 4, 4)}
            np.lib.format.write_array_header_2_0(handle, header)
        elif suffix == ".csv":
            fields = ("x", "y", "z", *orientation.quat_columns)
            names = [*(csv_text(name) for name in extra), *(csv_text(f"{link}.{c}") for link in links for c in fields)]
            csv.writer(handle, lineterminator="\n").writerow(names)
        for q, copied in source.chunks():
            Ts = np.stack(solve(q), axis=1)  # (n, L, 4, 4)
            if suffix == ".npy":
                handle.write(np.ascontiguousarray(Ts, dtype="<f8").tobytes())
            else:
                flat = np.concatenate([Ts[..., :3, 3], orientation.quaternion(Ts[..., :3, :3])], axis=-1)  # (n, L, 7)
                if suffix == ".csv" and not extra:
                    np.savetxt(handle, flat.reshape(len(q), -1), delimiter=",", fmt="%.17g")  # numbers need no quotes
                elif suffix == ".csv":
                    numbers = io.StringIO()
                    np.savetxt(numbers, flat.reshape(len(q), -1), delimiter=",", fmt="%.17g")
                    cells = _csv_lines([[copied_csv(cell) for cell in row] for row in copied])
                    handle.write("".join(f"{c},{n}\n" for c, n in zip(cells, numbers.getvalue().splitlines(), strict=True)))
                else:
                    finite = np.isfinite(flat).all(axis=(1, 2))
                    for k, (row, ok) in enumerate(zip(flat.tolist(), finite, strict=True)):
                        record = {link: {"xyz": r[:3], quat: r[3:]} for link, r in zip(links, row, strict=True)}
                        head = (
                            "".join(f"{key}{copied_json(cell)}, " for key, cell in zip(keys, copied[k], strict=True))
                            if extra
                            else ""
                        )
                        handle.write(
                            "{" + head + json.dumps({"poses": record if ok else json_safe(record)}, allow_nan=False)[1:] + "\n"
                        )
            rows += len(q)
            progress(len(q))
        if suffix == ".npy" and rows != expected:  # the header's shape must be what was written
            raise UsageError(f"{source.path}: changed while being read ({rows} configurations, {expected} counted before)")
    return rows
