"""Files that appear under their name only when complete: written as ``NAME.kinfk-partial-PID``
beside it, renamed at the end, removed on any error (and, after a kill -9, by the next run that
writes the same name once that PID is gone). The CLI's outputs (:mod:`kinfk.cli.output`) and
:func:`kinfk.data.pose_file` share this.
"""

from __future__ import annotations

import glob
import os
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path, PurePosixPath

from ..errors import InputFileError, OutputError
from ..numbers import whole

PARTIAL = ".kinfk-partial-"  # OUT + PARTIAL + PID: an output being written
_MAX_PID = 2**31 - 1  # pid_t: os.kill raises OverflowError past it, and no process of ours has such a PID


def alive(pid: int) -> bool:
    """Whether process ``pid`` runs on this machine (another user's counts as running)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. another user's process: alive
        return True
    return True


def remove_stale_partials(target: Path) -> None:
    """Remove ``TARGET.kinfk-partial-PID`` files left by runs that were killed (their PID is gone)."""
    prefix = target.name + PARTIAL
    try:
        entries = [e.name for e in os.scandir(target.parent) if e.name.startswith(prefix)]
    except OSError:
        return  # an unreadable folder: creating the temporary file will say what is wrong
    for name in entries:
        pid = whole(name[len(prefix) :])  # the one number grammar's: ASCII digits only, no '+' or '_'
        if pid is not None and 0 < pid <= _MAX_PID and (pid == os.getpid() or not alive(pid)):
            try:
                os.unlink(target.parent / name)
            except OSError:
                pass  # another run removed it first, or it is not ours to remove: leave it visible


def partial_name(target: Path) -> Path:
    """``TARGET.kinfk-partial-PID``, beside ``target`` (the rename needs the same file system)."""
    return target.with_name(f"{target.name}{PARTIAL}{os.getpid()}")


@contextmanager
def partial_file(target: str | os.PathLike[str]) -> Iterator[Path]:
    """The path to write ``target``'s data to; renamed to ``target`` when the block ends without
    an error, removed when it raises (or is interrupted). ``target``'s folder is created if needed.

    Raises:
        OutputError: the folder cannot be made, or the rename fails.
    """
    final = Path(target)
    if os.path.isdir(final):  # os.path's: Path.is_dir raises for a name over 255 bytes
        raise OutputError(str(final), "is a folder; expected an output file name")
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(str(final), err.strerror or str(err)) from None
    remove_stale_partials(final)
    tmp = partial_name(final)
    try:
        yield tmp
        try:
            os.replace(tmp, final)
        except OSError as err:
            raise OutputError(str(final), err.strerror or str(err)) from None
    except BaseException:
        with suppress(OSError):  # never created (a name too long, say): the error that got here is the one to say
            os.unlink(tmp)
        raise


_MAGIC = "*?["  # what makes a path a glob pattern


def dataset_files(spec: str) -> list[tuple[Path, PurePosixPath]]:
    """The Parquet files of ``spec`` with their names relative to it, sorted: a file (its own
    name), a folder (every ``*.parquet`` below it, subfolders such as ``episode=3/`` included;
    names starting with ``.`` or ``_`` skipped, as Spark and Dask write them for other things) or
    a glob pattern (``data/*.parquet``, ``**`` recursive; names relative to its fixed part).

    Raises:
        InputFileError: ``spec`` does not exist, or names no Parquet file.
    """
    if any(c in spec for c in _MAGIC):
        parts = Path(spec).parts
        fixed = next((k for k, part in enumerate(parts) if any(c in part for c in _MAGIC)), len(parts))
        base = Path(*parts[:fixed]) if fixed else Path(".")
        found = [Path(p) for p in glob.glob(spec, recursive=True) if os.path.isfile(p)]
        if not found:
            raise InputFileError(spec, "no file matches the pattern")
        return [(p, PurePosixPath(p.relative_to(base).as_posix())) for p in sorted(found)]
    path = Path(spec)
    if os.path.isfile(path):  # os.path's: Path.is_file raises for a name over 255 bytes
        return [(path, PurePosixPath(path.name))]
    if not os.path.isdir(path):
        raise InputFileError(spec, "no such file or folder")
    found = [
        p
        for p in sorted(path.rglob("*.parquet"))
        if p.is_file() and not any(part.startswith((".", "_")) for part in p.relative_to(path).parts)
    ]
    if not found:
        raise InputFileError(spec, "no Parquet files (*.parquet) in the folder")
    return [(p, PurePosixPath(p.relative_to(path).as_posix())) for p in found]
