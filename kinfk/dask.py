"""Forward kinematics on Dask: a Dask DataFrame or array in, poses out; one task per Parquet file.

:func:`fk` maps a Dask DataFrame (joint values in named columns or one list column, as
:mod:`kinfk.data` reads them) to the same frame with pose columns appended, or a Dask array of
joint vectors (N, dof) to an array (N, len(links), 4, 4). :func:`pose_files` runs
:func:`kinfk.data.pose_file` once per input file on a ``distributed`` scheduler (``kinfk pose
--dask``). Only ``import kinfk.dask`` loads Dask; ``import kinfk`` never does.

The robot enters a graph once, as one key (``dask.delayed``), and travels pickled by its model
(:meth:`kinfk.Robot.__reduce__`): each worker unpickles it once and compiles it once, and every
partition it runs uses that copy. Each task runs the kernel on ``threads`` threads (default 1:
Dask already runs a task per worker thread, and OpenMP threads on top would oversubscribe),
the robot's own setting for that task (:meth:`kinfk.Robot.with_settings`), so tasks with
different ``threads`` never share one.
"""

from __future__ import annotations

import logging
import signal
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import dask
import dask.array as da
import dask.dataframe as dd
import numpy as np
import pandas as pd
from dask.delayed import delayed

from .data import pose_file, states
from .data.columns import PoseColumns
from .data.files import remove_stale_partials
from .data.states import column_names
from .errors import ArgumentError, ConfigurationError, InputFileError, KinfkError, OutputError
from .robot import Robot

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["fk", "pose_files"]

LOCAL = "local"  # pose_files(scheduler=LOCAL): a LocalCluster of processes for the one call
# No dashboard; the scheduler's HTTP server (health and metrics routes, there even without the
# dashboard) on a free loopback port rather than 8787, which another cluster may hold.
LOOPBACK_ONLY: dict[str, Any] = {"dashboard_address": None, "scheduler_kwargs": {"dashboard_address": "127.0.0.1:0"}}


def fk(
    data: dd.DataFrame | da.Array,
    robot: Robot,
    *,
    links: Iterable[str] | None = None,
    state_column: str | None = None,
    state_order: Sequence[str] | None = None,
    matrix: bool = False,
    quat: str = "wxyz",
    columns: PoseColumns | None = None,
    threads: int = 1,
) -> dd.DataFrame | da.Array:
    """Poses ``T_root_link`` of ``links`` for every row of ``data``, lazily (nothing runs until computed).

    Args:
        data: a Dask DataFrame whose joint values are in columns named like ``robot.joint_names``
            (radians, metres; a joint without a column sits at 0) or in one list column
            ``state_column``; or a Dask array of shape (N, dof) in ``joint_names`` order (chunks
            along axis 1 are merged: a block must hold whole joint vectors).
        robot: the robot; it enters the graph as one key, pickled by its model.
        links: the links whose poses to compute, in the order of the output.
        state_column: the list column holding each row's joint values (DataFrames only).
        state_order: the joints of ``state_column``'s entries, in order (default ``robot.joint_names``).
        matrix: pose columns ``LINK.m00 ... LINK.m33`` (row-major ``T_root_link``) instead of
            ``LINK.x LINK.y LINK.z`` (metres) and the quaternion (DataFrames only; arrays hold matrices).
        quat: the quaternion's column order, ``wxyz`` or ``xyzw`` (DataFrames only).
        columns: ``links`` to ``quat`` as one :class:`kinfk.data.columns.PoseColumns` instead
            (not both); its ``relative_to``, ``floating`` and ``planar`` must be unset.
        threads: kernel threads per task (batches of at least ``kinfk.solver.run.THREADED_FROM`` rows).

    Returns:
        a Dask DataFrame: ``data``'s columns copied through, then :func:`kinfk.data.pose_columns`
        (float64), same partitions and index; or a Dask array (N, len(links), 4, 4) float64,
        chunked like ``data`` along axis 0.

    Raises:
        ArgumentError: ``data`` is neither, ``links`` is empty or repeats a link, ``threads`` is
            not a positive integer, an option that applies to DataFrames is given with an array,
            ``columns`` and its keywords are both given (or neither), or ``columns`` sets
            ``relative_to``, ``floating`` or ``planar``.
        ConfigurationError: the frame's columns hold no joint values as asked (as
            :func:`kinfk.data.states` reports), a pose column is already a column, ``quat`` is not
            an order, or the array's shape is not (N, dof); at compute time, a partition's values
            (naming the partition).
        UnknownNameError: ``links`` or ``state_order`` names what the robot does not have.
    """
    _robot(robot)
    wanted = _distinct(
        PoseColumns.build(
            robot, columns, links=_one(links), state_column=state_column, state_order=state_order, matrix=matrix, quat=quat
        )
    )
    if wanted.relative_to is not None or wanted.floating is not None or wanted.planar is not None:
        raise ArgumentError(
            "relative_to, floating and planar apply to pose_files; fk gives T_root_link with free joints at identity"
        )
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ArgumentError(f"threads={threads!r}; expected a positive integer")
    if isinstance(data, da.Array):
        if wanted.state_column is not None or wanted.state_order is not None or wanted.quat != "wxyz":
            raise ArgumentError(
                "state_column, state_order and quat apply to a Dask DataFrame; an array's rows are q in joint_names order"
            )
        return _fk_array(data, robot, wanted.links, threads)
    if isinstance(data, dd.DataFrame):
        return _fk_frame(data, robot, wanted, threads)
    raise ArgumentError(f"kinfk.dask.fk takes a Dask DataFrame or a Dask array of shape (N, dof); got {type(data).__name__}")


def _robot(robot: Robot) -> None:
    if not isinstance(robot, Robot):
        raise ArgumentError(f"robot must be a kinfk.Robot; got {type(robot).__name__}")


def _one(links: Iterable[str] | None) -> Iterable[str] | None:
    """One link's name as a list of it (not of its letters)."""
    return (links,) if isinstance(links, str) else links


def _distinct(columns: PoseColumns) -> PoseColumns:
    """``columns``, its links at least one (each once: :class:`PoseColumns` refuses a link twice)."""
    if not columns.links:
        raise ArgumentError("links is empty; name at least one link")
    return columns


def _shipped(robot: Robot) -> Any:
    """The robot as one graph key: every task that takes it depends on that key, so each worker
    receives it (pickled by its model) once, not once a partition."""
    return delayed(robot, name=f"kinfk-robot-{dask.base.tokenize(robot.model)}")


def _fk_array(q: da.Array, robot: Robot, links: tuple[str, ...], threads: int) -> da.Array:
    if q.ndim != 2 or q.shape[1] != robot.dof:
        raise ConfigurationError(f"a Dask array of shape {q.shape}; expected (N, {robot.dof}), joint values in joint_names order")
    if not np.issubdtype(q.dtype, np.number) or np.issubdtype(q.dtype, np.complexfloating):
        raise ConfigurationError(f"a Dask array of dtype {q.dtype}; expected real numbers")
    if len(q.chunks[1]) > 1:
        q = q.rechunk({1: -1})  # a block must hold whole joint vectors
    poses: da.Array = da.map_blocks(
        _array_block, q, _shipped(robot), links, threads,
        dtype=np.float64, chunks=(q.chunks[0], (len(links),), (4,), (4,)), drop_axis=1, new_axis=[1, 2, 3],
        meta=np.empty((0, 0, 0, 0)),
    )  # fmt: skip
    return poses


def _array_block(q: np.ndarray, robot: Robot, links: tuple[str, ...], threads: int) -> np.ndarray:
    return robot.with_settings(threads=threads).fk(np.ascontiguousarray(q, dtype=np.float64), links=links).array


def _fk_frame(frame: dd.DataFrame, robot: Robot, columns: PoseColumns, threads: int) -> dd.DataFrame:
    names = columns.names()
    taken = [name for name in names if name in frame.columns]
    if taken:
        raise ConfigurationError(f"the Dask DataFrame already has a column '{taken[0]}', a pose column; drop or rename it")
    # The columns are checked now, with the messages a partition would give later.
    columns.layout([str(c) for c in frame.columns], robot, where="the Dask DataFrame")
    meta = pd.concat([frame._meta, pd.DataFrame({name: np.empty(0) for name in names}, index=frame._meta.index)], axis=1)
    posed: dd.DataFrame = frame.map_partitions(_frame_partition, _shipped(robot), meta=meta, columns=columns, threads=threads)
    return posed


def _frame_partition(
    part: pd.DataFrame,
    robot: Robot,
    *,
    columns: PoseColumns,
    threads: int,
    partition_info: dict[str, Any] | None = None,
) -> pd.DataFrame:
    where = f"partition {partition_info['number']}" if partition_info else "a partition"
    q = states(part, robot, plan=columns.layout(column_names(part), robot, where), where=where)
    poses = robot.with_settings(threads=threads).fk(q, links=columns.links)
    values = columns.values([poses[link] for link in columns.links])
    return pd.concat([part, pd.DataFrame(values, index=part.index)], axis=1)  # one concat: no fragmented frame


def pose_files(
    robot: Robot,
    inputs: Iterable[str | Path],
    output_dir: str | Path,
    *,
    scheduler: str,
    links: Iterable[str] | None = None,
    state_column: str | None = None,
    state_order: Sequence[str] | None = None,
    matrix: bool = False,
    quat: str = "wxyz",
    relative_to: str | None = None,
    floating: Mapping[str, ArrayLike] | None = None,
    planar: Mapping[str, ArrayLike] | None = None,
    columns: PoseColumns | None = None,
    threads: int = 1,
    targets: Iterable[str | Path] | None = None,
) -> int:
    """Write ``output_dir/NAME`` for every input Parquet file ``NAME``, one Dask task a file; returns the rows written.

    Each task is :func:`kinfk.data.pose_file` (streamed by row group, written under a partial name
    and renamed when complete), so a worker lost mid-file is retried by Dask (up to
    ``distributed.scheduler.allowed-failures`` times, 3 by default) and leaves no partial output.

    Args:
        robot: the robot; one graph key, so each worker receives it once.
        inputs: the Parquet files (their names must differ: they name the outputs).
        output_dir: the folder for the outputs (created if missing; not an input's folder).
        scheduler: a scheduler's address (``tcp://host:port``), or ``"local"`` for a
            ``distributed.LocalCluster`` of one-thread worker processes on 127.0.0.1, started
            and closed by this call, its workers' logs silenced; when the call is interrupted
            (Ctrl-C, SIGTERM), the partial files its workers were writing are removed.
        links, state_column, state_order, matrix, quat, relative_to, floating, planar: as
            :func:`kinfk.data.pose_file` takes them, checked before any task starts.
        columns: those as one :class:`kinfk.data.columns.PoseColumns` instead (not both).
        threads: kernel threads per task.
        targets: the output files instead, one per input in order (``kinfk pose --dask`` keeps
            a folder's relative names); ``output_dir`` is then only checked not to be an input's.

    Raises:
        ArgumentError: no inputs, two inputs of one name, an output folder holding an input, a
            scheduler that is not an address or ``local``, or one that cannot be reached;
            ``links`` empty or repeating a link; ``columns`` and its keywords both given, or neither.
        ConfigurationError: ``quat`` is not one of the orders.
        UnknownNameError: a link or ``relative_to`` is not the robot's.
        KinfkError: the first file (in ``inputs`` order) whose task failed, raised once every task
            has finished (none is cut off mid-write): pose_file's own error (a ConfigurationError
            naming the file and row group, say); a KinfkError naming it when Dask gave up after
            its workers died; an InputFileError naming it for anything else.
    """
    sources = [Path(p) for p in ([inputs] if isinstance(inputs, (str, Path)) else inputs)]
    _robot(robot)
    wanted = _distinct(
        PoseColumns.build(
            robot, columns, links=_one(links), state_column=state_column, state_order=state_order, matrix=matrix,
            quat=quat, relative_to=relative_to, floating=floating, planar=planar,
        )
    )  # fmt: skip
    if not sources:
        raise ArgumentError("no input files")
    folder = Path(output_dir)
    outputs = [Path(t) for t in targets] if targets is not None else [folder / source.name for source in sources]
    if len(outputs) != len(sources):
        raise ArgumentError(f"{len(outputs)} targets for {len(sources)} inputs; expected one target per input")
    seen: dict[Path, Path] = {}
    for source, target in zip(sources, outputs, strict=True):
        if target in seen:
            raise ArgumentError(f"{seen[target]} and {source}: both would write {target}")
        seen[target] = source
    inside = [s for s in sources if s.resolve().parent == folder.resolve()]
    if inside:
        raise ArgumentError(f"{inside[0]}: the output folder {folder} holds this input; its output would replace it")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(str(folder), err.strerror or str(err)) from None
    robot_key = _shipped(robot)
    tasks = [
        delayed(_pose_one, pure=False)(robot_key, str(source), str(target), threads, wanted)
        for source, target in zip(sources, outputs, strict=True)
    ]
    try:
        with _client(scheduler) as client:
            futures = client.compute(tasks)
            client.gather(futures, errors="skip")  # wait for every task: none is cut off by an early error
            rows = 0
            for source, future in zip(sources, futures, strict=True):
                if future.status == "error":
                    raise _failure(source, future.exception()) from None
                result = future.result()  # rows, or the kinfk error _pose_one returned
                if isinstance(result, BaseException):
                    raise _failure(source, result) from None
                rows += int(result)
            return rows
    finally:
        if scheduler == LOCAL:  # its workers are gone: a file one was writing when stopped (SIGTERM) is removed
            for target in outputs:
                remove_stale_partials(target)


def _pose_one(robot: Robot, source: str, target: str, threads: int, columns: PoseColumns) -> int | KinfkError:
    # A kinfk error is the task's result, not its exception: a failed task would have the worker
    # log a many-line "Compute Failed" of its own, and the one-line error is the caller's to give.
    try:
        return int(pose_file(robot.with_settings(threads=threads), source, target, columns=columns))
    except KinfkError as err:
        return err


def _failure(source: Path, error: BaseException | None) -> KinfkError:
    """One error naming ``source`` for a failed task's ``error`` (a kinfk error keeps its type)."""
    from distributed import KilledWorker

    if isinstance(error, KinfkError):
        if source.name not in str(error) and error.args:
            error.args = (f"{source}: {error.args[0]}", *error.args[1:])
        return error
    if isinstance(error, KilledWorker):  # its workers died more often than allowed-failures (3 by default)
        return KinfkError(f"{source}: Dask gave up on it, its workers died: {error}")
    return InputFileError(str(source), f"{type(error).__name__}: {error}")


def _block_sigint() -> Callable[[], None]:
    """Block SIGINT in this thread while a LocalCluster starts; returns what unblocks it.

    A terminal's Ctrl-C goes to the whole process group, and a worker process that receives it
    prints its KeyboardInterrupt traceback. The cluster's event-loop thread, started now, keeps
    this thread's signal mask, and so does every worker process spawned from it: they never
    receive SIGINT, and this process, once unblocked, gets it (a Ctrl-C during the start is held,
    not lost) and closes the cluster. Only the main thread takes signals: elsewhere, nothing."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "pthread_sigmask"):
        return lambda: None
    from multiprocessing import resource_tracker

    # multiprocessing starts its resource tracker with the first spawned process and then unblocks
    # SIGINT in the thread that started it; started here first, it leaves the mask alone later.
    resource_tracker.ensure_running()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})

    def unblock() -> None:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)

    return unblock


@contextmanager
def _client(scheduler: str) -> Iterator[Any]:
    """A ``distributed.Client`` of ``scheduler`` (an address, or ``local``), closed on leaving."""
    from distributed import Client, LocalCluster

    if scheduler == LOCAL:
        # Its workers' logs silenced (the nannies' and the workers' own, as distributed does it, for
        # the cluster's life): a failure comes back as a kinfk error, and a stopped run would
        # otherwise print the workers' cancelled tasks and kills before kinfk's one line.
        quiet = {"silence_logs": logging.CRITICAL}
        unblock = _block_sigint()
        try:
            cluster = LocalCluster(processes=True, threads_per_worker=1, host="127.0.0.1", **quiet, **LOOPBACK_ONLY)
        except BaseException:
            unblock()
            raise
        with cluster:
            unblock()  # a Ctrl-C held while the cluster started arrives here, and the cluster is closed
            with Client(cluster) as client:
                yield client
        return
    if "://" not in scheduler:
        raise ArgumentError(f"scheduler {scheduler!r}: expected a scheduler address (tcp://HOST:PORT) or '{LOCAL}'")
    try:
        client = Client(scheduler, timeout=dask.config.get("distributed.comm.timeouts.connect"))
    except (OSError, ValueError) as err:
        raise ArgumentError(f"scheduler {scheduler!r}: cannot reach it: {err}") from None
    with client:
        yield client
