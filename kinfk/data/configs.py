"""Configurations read from a file, chunk by chunk: a CSV with a header of joint names, or a .npy
array of shape (N, dof) (:func:`read_configs`; Parquet files are streamed by :func:`kinfk.data.pose_file`).

Memory stays that of one chunk whatever the number of rows: a CSV is read a chunk of lines at a
time (:mod:`kinfk.data.csv_rows`), a .npy file a chunk of rows at a time after its header is
checked against the file's length (:mod:`kinfk.data.npy`). Numbers in a CSV follow the URDF
reader's grammar (:mod:`kinfk.numbers`: ASCII decimal, no ``1_0``), as the CLI's ``-q`` values do.

>>> for q in kinfk.data.read_configs("log.csv", robot):   # (n <= 16384, robot.dof) chunks
...     Ts_root_tool = robot.fk(q, links=["tool"])["tool"]
"""

from __future__ import annotations

import functools
import itertools
import os
from collections.abc import Collection, Iterator, Mapping, Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING

import numpy as np

from ..errors import ConfigurationError, InputFileError
from . import npy
from .csv_header import read_header
from .csv_rows import parse_rows

if TYPE_CHECKING:
    from ..robot import Robot

CHUNK_ROWS = 16_384
CONFIG_FORMATS = (".csv", ".npy")


class ConfigSource:
    """Configurations from ``path`` (.csv with a header of joint names, or .npy of shape (N, dof)).

    Iterating yields float arrays of shape (n <= chunk_rows, dof) in ``joint_names`` order (radians
    and metres); joints missing from a CSV header sit at 0 (listed in ``missing``). :meth:`chunks`
    also yields the cells of the CSV's columns that are not joints (``extra_names``), to copy.

    A CSV cell may carry a ``deg`` suffix (``90deg``); ``all_degrees`` reads every angle as
    degrees. Joints in ``prismatic`` take metres only. ``not_in_q`` names the robot's other joints
    with why they take no value; ``strict_columns`` refuses every column that is not a joint (see
    :mod:`kinfk.data.csv_header`).

    Raises:
        ConfigurationError: the file is not .csv or .npy, or its header or a row cannot be used
            (the message names the file and, for a CSV, the line).
        InputFileError: ``path`` is missing, not a file or unreadable.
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
        if os.path.isdir(path):
            holds = folder_holds(path)
            example = next((files[0] for files in holds.values() if files), None)
            raise ConfigurationError(
                f"{path}: is a folder, holding {holding(holds)}; expected one .csv or .npy file of configurations"
                + (f", e.g. {example}" if example else "")
            )
        if suffix not in CONFIG_FORMATS:
            raise ConfigurationError(f"{path}: configurations must be .csv or .npy, not '{suffix or 'no extension'}'")
        if not os.path.isfile(path):
            raise InputFileError(path, "no such file" if not os.path.exists(path) else "is not a file")
        if suffix == ".npy":
            self._npy = npy.read_header(path, len(self.joint_names))
            self.rows: int | None = self._npy[0]
            return
        with self._open() as handle:
            try:
                line = handle.readline()
            except MemoryError:  # a header line of gigabytes
                raise ConfigurationError(
                    f"{path}:1: the header line does not fit in memory; expected a line of joint names"
                ) from None
        self._header = read_header(path, line, self.joint_names, robot_name, not_in_q or {}, strict_columns)
        given = set(self._header.joints)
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

    def __iter__(self) -> Iterator[np.ndarray]:
        for q, _ in self.chunks():
            yield q

    def chunks(self) -> Iterator[tuple[np.ndarray, list[list[str]]]]:
        """Chunks of (n, dof) configurations, each with its rows' cells of the columns that are not
        joints (``extra_names``; an empty list when there are none)."""
        if hasattr(self, "_npy"):
            with self._open() as handle:
                for start, chunk in npy.read_rows(handle, self.path, self._npy, len(self.joint_names), self.chunk_rows):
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
                    raise ConfigurationError(
                        f"{self.path}: a chunk of {self.chunk_rows} rows does not fit in memory (a line too long?)"
                    ) from None
                if parsed is None:
                    return
                yield parsed

    def _parse(self, rows: list[tuple[int, bytes]]) -> tuple[np.ndarray, list[list[str]]]:
        return parse_rows(self.path, rows, self._header, self.joint_names, self._angular, self.all_degrees)

    def _finite(self, values: np.ndarray, first_row: int) -> None:
        bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
        if bad.size:
            raise ConfigurationError(
                f"{self.path}: row {first_row + int(bad[0])} (0-based) holds a NaN or infinite joint value; expected finite numbers"
            )


def read_configs(
    path: str | os.PathLike[str],
    robot: Robot,
    *,
    chunk_rows: int | None = None,
    strict_columns: bool = False,
    all_degrees: bool = False,
    not_in_q: Mapping[str, str] | None = None,
) -> ConfigSource:
    """The configurations in ``path`` (.csv or .npy) for ``robot``, to iterate chunk by chunk.

    Iterating yields (n <= ``chunk_rows``, ``robot.dof``) float arrays in ``robot.joint_names``
    order (radians, metres), ready for :meth:`~kinfk.Robot.fk`. A CSV's header names the joints of
    its columns, in any order; joints it leaves out sit at 0 (``.missing``), columns that are not
    joints are kept aside (``.extra_names``, their cells in :meth:`ConfigSource.chunks`) unless
    ``strict_columns``. A cell may carry a ``deg`` suffix; ``all_degrees`` reads every angle as
    degrees (prismatic joints stay metres). A .npy file holds one (N, dof) array of numbers.

    Args:
        path: the file, ``.csv`` or ``.npy``.
        robot: whose joints the columns name.
        chunk_rows: rows a chunk holds at most (default :data:`CHUNK_ROWS`).
        strict_columns: refuse a CSV column that is not a joint.
        all_degrees: read every angle as degrees.
        not_in_q: why each of the robot's joints that is not in q takes no value (a header naming
            one is refused with it); default: the joint's kind.

    Raises:
        ConfigurationError: the file, its header or a row cannot be used (the message names the
            file and, for a CSV, the line).
        InputFileError: ``path`` is missing, not a file or unreadable.
    """
    independent = set(robot.joint_names)
    if not_in_q is None:
        not_in_q = {j.name: _not_in_q(robot, j.name) for j in robot.joints if j.name not in independent}
    prismatic = {j.name for j in robot.joints if j.type == "prismatic"}
    # ConfigSource is looked up here, so tests can patch it; chunk_rows None leaves the class its default
    source = ConfigSource if chunk_rows is None else functools.partial(ConfigSource, chunk_rows=chunk_rows)
    return source(
        os.fspath(path), robot.joint_names, robot.name, prismatic=prismatic, not_in_q=not_in_q,
        strict_columns=strict_columns, all_degrees=all_degrees,
    )  # fmt: skip


FOLDER_FORMATS = (*CONFIG_FORMATS, ".parquet")


def folder_holds(path: str) -> dict[str, list[str]]:
    """The files of folder ``path`` (below it too) that hold configurations: suffix -> their paths,
    sorted, for each of :data:`FOLDER_FORMATS`; names starting with ``.`` or ``_`` are skipped, as a
    Parquet dataset's reader skips them."""
    found: dict[str, list[str]] = {suffix: [] for suffix in FOLDER_FORMATS}
    for top, folders, files in os.walk(path):
        folders[:] = [f for f in folders if not f.startswith((".", "_"))]
        for name in files:
            suffix = Path(name).suffix.lower()
            if suffix in found and not name.startswith((".", "_")):
                found[suffix].append(os.path.join(top, name))
    return {suffix: sorted(files) for suffix, files in found.items()}


def holding(holds: dict[str, list[str]]) -> str:
    """``3 .csv files and 1 .npy file`` (what :func:`folder_holds` found), or ``no .csv, .npy or .parquet file``."""
    counts = [f"{len(files)} {suffix} file{'s' if len(files) > 1 else ''}" for suffix, files in holds.items() if files]
    if not counts:
        return f"no {', '.join(FOLDER_FORMATS[:-1])} or {FOLDER_FORMATS[-1]} file"
    return ", ".join(counts[:-1]) + " and " + counts[-1] if len(counts) > 1 else counts[0]


def _not_in_q(robot: Robot, name: str) -> str:
    """Why joint ``name`` has no value in q, as the library says it (the CLI names its options)."""
    mimic = robot.model.mimic_of.get(name)
    if mimic is not None:
        return f"joint '{name}' mimics '{mimic.joint}'; give '{mimic.joint}' instead"
    return f"joint '{name}' is {robot.joint(name).type}, not a joint of q"
