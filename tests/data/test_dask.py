"""kinfk.dask on a real engine: a distributed.LocalCluster of two worker processes (127.0.0.1,
no dashboard) over partitioned Parquet datasets written here, compared bit for bit with the
single-process library; a worker killed mid-file; bad input; how often the robot is pickled."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import dask
import dask.array as da
import dask.dataframe as dd
import numpy as np
import psutil
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from distributed import Client, LocalCluster

import kinfk
import kinfk.dask
from kinfk.data import pose_columns, pose_values

from conftest import REPO, ROBOTS, SEED

LINKS = ("tool0", "wrist_1_link")
STATE = "observation.state"
FILES, GROUPS, ROWS = 3, 3, 40  # a dataset: FILES files of GROUPS row groups of ROWS rows
MARKERS = "KINFK_TEST_DASK_MARKERS"  # env: the folder SlowRobot marks each solve in (workers inherit it)
SLOW_S = 0.4  # SlowRobot's pause a solve: long enough to kill a worker inside a file
WAIT_S = 120.0  # a bound on waiting for the cluster, never an assertion on speed


class SlowRobot(kinfk.Robot):
    """Marks ``PID-UUID`` in $KINFK_TEST_DASK_MARKERS and pauses before each batch: a worker can be
    seen inside a file and killed there. Pickled as its class and model (Robot.__reduce__)."""

    def fk(self, q: Any, **options: Any) -> kinfk.Poses:
        if np.ndim(q) == 2 and len(q):
            (Path(os.environ[MARKERS]) / f"{os.getpid()}-{uuid.uuid4().hex}").touch()
            time.sleep(SLOW_S)
        return super().fk(q, **options)


COUNTS = {"pickled": 0, "unpickled": 0}  # CountingRobot's, per process


class CountingRobot(kinfk.Robot):
    """Counts its pickles in the process that pickles it and its unpickles in the one that loads it."""

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        COUNTS["pickled"] += 1
        return _counted, (self.model,)


def _counted(model: kinfk.RobotModel) -> CountingRobot:
    COUNTS["unpickled"] += 1
    return CountingRobot(model)


def _reset_counts() -> None:
    COUNTS.update(pickled=0, unpickled=0)


def _counts() -> dict[str, int]:
    return dict(COUNTS)


class ThreadsRobot(kinfk.Robot):
    """Records the threads each batch runs on (the robot's setting)."""

    seen: list[int] = []  # noqa: RUF012 (a test's record, in one process)

    def fk(self, q: Any, **options: Any) -> kinfk.Poses:
        ThreadsRobot.seen.append(self.threads)
        return super().fk(q, **options)


@pytest.fixture(scope="module")
def robot() -> kinfk.Robot:
    return kinfk.load(ROBOTS / "ur5.urdf")


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[LocalCluster, Client]]:
    os.environ[MARKERS] = str(tmp_path_factory.mktemp("markers"))  # before the workers start: they inherit it
    try:
        with (
            LocalCluster(
                n_workers=2, processes=True, threads_per_worker=1, host="127.0.0.1", **kinfk.dask.LOOPBACK_ONLY
            ) as local,
            Client(local) as client,
        ):
            yield local, client
    finally:
        del os.environ[MARKERS]


def _q(robot: kinfk.Robot, n: int, seed: int) -> np.ndarray:
    lower, upper = robot.limits
    return np.random.default_rng(seed).uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi), size=(n, robot.dof))


def _write(path: Path, q: np.ndarray, robot: kinfk.Robot, state: str, first: int) -> None:
    """One Parquet file of ``q`` in row groups of ROWS: the state column (fixed-size list) or one
    column a joint, beside episode, frame and timestamp columns."""
    n = len(q)
    columns: dict[str, pa.Array] = {
        "episode": pa.array(np.full(n, first // 1000, dtype=np.int64)),
        "frame": pa.array(np.arange(first, first + n, dtype=np.int64)),
    }
    if state == "list":
        columns[STATE] = pa.FixedSizeListArray.from_arrays(pa.array(q.ravel()), robot.dof)
    else:
        columns.update({name: pa.array(q[:, k]) for k, name in enumerate(robot.joint_names)})
    columns["timestamp"] = pa.array(np.arange(n) / 30.0)
    pq.write_table(pa.table(columns), path, row_group_size=ROWS)


def _dataset(
    folder: Path, robot: kinfk.Robot, state: str, files: int = FILES, groups: int = GROUPS
) -> tuple[list[Path], np.ndarray]:
    """``files`` Parquet files of ``groups`` row groups in ``folder``, and every row's q in file order."""
    folder.mkdir()
    paths, qs = [], []
    for f in range(files):
        q = _q(robot, groups * ROWS, SEED + f)
        paths.append(folder / f"part-{f}.parquet")
        _write(paths[-1], q, robot, state, 1000 * f)
        qs.append(q)
    return paths, np.concatenate(qs)


def _expected(robot: kinfk.Robot, q: np.ndarray, **options: Any) -> dict[str, np.ndarray]:
    poses = robot.fk(q, links=LINKS)  # the single-process library, the whole table at once
    return pose_values([poses[link] for link in LINKS], LINKS, **options)


def _assert_poses(table: Any, robot: kinfk.Robot, q: np.ndarray, **options: Any) -> None:
    """``table`` (pandas) holds q's poses bit for bit, after episode, frame and timestamp."""
    names = pose_columns(LINKS, **options)
    assert list(table.columns)[-len(names) :] == names
    assert {"episode", "frame", "timestamp"} <= set(table.columns)
    for name, values in _expected(robot, q, **options).items():
        assert np.array_equal(table[name].to_numpy(), values), name


def _no_partials(folder: Path, names: list[str]) -> None:
    assert sorted(os.listdir(folder)) == sorted(names)


@pytest.mark.parametrize(
    ("state", "options"),
    [("list", {}), ("named", {}), ("list", {"matrix": True}), ("named", {"quat": "xyzw"})],
    ids=["state-column", "named-columns", "matrix", "xyzw"],
)
def test_frame_equals_the_library_bit_for_bit(
    cluster: tuple[LocalCluster, Client], robot: kinfk.Robot, tmp_path: Path, state: str, options: dict[str, Any]
) -> None:
    _, client = cluster
    _dataset(tmp_path / "in", robot, state)
    frame = dd.read_parquet(tmp_path / "in", split_row_groups=True)  # a partition a row group
    assert frame.npartitions == FILES * GROUPS
    posed = kinfk.dask.fk(frame, robot, links=LINKS, state_column=STATE if state == "list" else None, **options)
    assert list(posed.columns) == [*frame.columns, *pose_columns(LINKS, **options)]  # the declared meta
    table = client.compute(posed).result()
    q = np.stack(table[STATE].to_numpy()) if state == "list" else table[list(robot.joint_names)].to_numpy()
    assert len(table) == FILES * GROUPS * ROWS
    assert np.array_equal(
        table["frame"].to_numpy(), np.concatenate([np.arange(1000 * f, 1000 * f + GROUPS * ROWS) for f in range(FILES)])
    )
    _assert_poses(table, robot, q, **options)


def test_array_equals_the_library_bit_for_bit(cluster: tuple[LocalCluster, Client], robot: kinfk.Robot) -> None:
    _, client = cluster
    q = _q(robot, 300, SEED)
    blocks = da.from_array(q, chunks=(70, 4))  # split along the joints too: fk rechunks those
    posed = kinfk.dask.fk(blocks, robot, links=LINKS)
    assert posed.shape == (300, len(LINKS), 4, 4)
    assert posed.chunks[0] == blocks.chunks[0]
    assert np.array_equal(client.compute(posed).result(), robot.fk(q, links=LINKS).array)


def test_the_robot_is_unpickled_once_per_worker_not_once_per_partition(
    cluster: tuple[LocalCluster, Client], robot: kinfk.Robot, tmp_path: Path
) -> None:
    _, client = cluster
    counting = CountingRobot(robot.model)
    _dataset(tmp_path / "in", robot, "list")
    frame = dd.read_parquet(tmp_path / "in", split_row_groups=True)
    posed = kinfk.dask.fk(frame, counting, links=LINKS, state_column=STATE)
    robot_keys = [key for key in posed.__dask_graph__() if "kinfk-robot" in str(key)]
    assert len(robot_keys) == 1, robot_keys  # one key, not one a partition
    _reset_counts()
    client.run(_reset_counts)
    table = client.compute(posed).result()
    workers = client.run(_counts)
    pickled = COUNTS["pickled"] + sum(c["pickled"] for c in workers.values())
    assert len(table) == FILES * GROUPS * ROWS
    assert all(c["unpickled"] <= 1 for c in workers.values()), workers
    assert sum(c["unpickled"] for c in workers.values()) >= 1, "the robot reached the workers as CountingRobot"
    assert pickled <= 1 + len(workers) < frame.npartitions, (COUNTS, workers)


def test_pose_files_equals_the_library_and_leaves_only_complete_files(
    cluster: tuple[LocalCluster, Client], robot: kinfk.Robot, tmp_path: Path
) -> None:
    local, _ = cluster
    paths, q = _dataset(tmp_path / "in", robot, "list")
    rows = kinfk.dask.pose_files(
        robot, paths, tmp_path / "out", scheduler=local.scheduler_address, links=LINKS, state_column=STATE
    )
    assert rows == FILES * GROUPS * ROWS
    _no_partials(tmp_path / "out", [p.name for p in paths])
    written = [pq.ParquetFile(tmp_path / "out" / p.name) for p in paths]
    assert [f.num_row_groups for f in written] == [GROUPS] * FILES  # streamed by row group
    _assert_poses(pa.concat_tables([f.read() for f in written]).to_pandas(), robot, q)


def test_a_worker_killed_mid_file_is_retried_and_the_output_is_complete(
    cluster: tuple[LocalCluster, Client], robot: kinfk.Robot, tmp_path: Path
) -> None:
    local, client = cluster
    paths, q = _dataset(tmp_path / "in", robot, "named", files=4, groups=2)
    markers = Path(os.environ[MARKERS])
    for old in markers.iterdir():
        old.unlink()
    pids = set(client.run(os.getpid).values())
    done: dict[str, Any] = {}

    def run() -> None:
        try:
            done["rows"] = kinfk.dask.pose_files(
                SlowRobot(robot.model), paths, tmp_path / "out", scheduler=local.scheduler_address, links=LINKS
            )
        except Exception as err:  # handed to the test's thread
            done["error"] = err

    runner = threading.Thread(target=run)
    runner.start()
    deadline = time.monotonic() + WAIT_S
    while not any(markers.iterdir()) and time.monotonic() < deadline:
        time.sleep(0.02)
    victim = int(next(markers.iterdir()).name.split("-")[0])
    assert victim in pids, "a worker of the cluster was solving a row group"
    os.kill(victim, signal.SIGKILL)  # inside a file: its first row group is sleeping in fk
    runner.join(WAIT_S)
    assert not runner.is_alive()
    assert "error" not in done, done
    assert done["rows"] == 4 * 2 * ROWS
    _no_partials(tmp_path / "out", [p.name for p in paths])
    _assert_poses(pa.concat_tables([pq.read_table(tmp_path / "out" / p.name) for p in paths]).to_pandas(), robot, q)
    solves = [m.name.split("-")[0] for m in markers.iterdir()]
    assert len(solves) > 4 * 2, "the killed worker's file was solved again"
    assert str(victim) in solves
    client.wait_for_workers(2, timeout=WAIT_S)  # the nanny restarted it


def _bad(folder: Path, robot: kinfk.Robot, problem: str) -> tuple[list[Path], str]:
    """A dataset whose part-1 has ``problem`` in its row group 2; the message's expected start."""
    paths, _ = _dataset(folder, robot, "list", files=2)
    q = _q(robot, GROUPS * ROWS, SEED)
    states = pa.FixedSizeListArray.from_arrays(pa.array(q.ravel()), robot.dof)
    if problem == "nan":
        q[2 * ROWS + 5, 3] = np.nan
        states = pa.FixedSizeListArray.from_arrays(pa.array(q.ravel()), robot.dof)
    elif problem == "list-length":
        entries = [list(row) for row in q]
        entries[2 * ROWS + 5].append(0.0)
        states = pa.array(entries, type=pa.list_(pa.float64()))
    table = pa.table({"frame": pa.array(np.arange(len(q))), STATE: states})
    if problem == "missing-column":
        table = table.rename_columns(["frame", "observation.states"])
    pq.write_table(table, paths[1], row_group_size=ROWS)
    return paths, f"{paths[1]}, row group 2" if problem != "missing-column" else str(paths[1])


@pytest.mark.parametrize("problem", ["missing-column", "list-length", "nan"])
def test_bad_input_is_one_error_naming_the_file_and_row_group(
    cluster: tuple[LocalCluster, Client], robot: kinfk.Robot, tmp_path: Path, problem: str
) -> None:
    local, _ = cluster
    paths, where = _bad(tmp_path / "in", robot, problem)
    with pytest.raises(kinfk.ConfigurationError) as caught:
        kinfk.dask.pose_files(robot, paths, tmp_path / "out", scheduler=local.scheduler_address, links=LINKS, state_column=STATE)
    message = str(caught.value)
    assert message.startswith(where), message
    assert "\n" not in message
    assert {"missing-column": STATE, "list-length": "a list of 7 values", "nan": "NaN"}[problem] in message
    _no_partials(tmp_path / "out", [paths[0].name])  # the good file complete, nothing of the bad one


def test_a_bad_partition_is_one_error_naming_it(cluster: tuple[LocalCluster, Client], robot: kinfk.Robot, tmp_path: Path) -> None:
    _, client = cluster
    paths, _ = _bad(tmp_path / "in", robot, "nan")
    frame = dd.read_parquet(paths[1], split_row_groups=True)
    with pytest.raises(kinfk.ConfigurationError, match=r"^partition 2: .*NaN"):
        client.compute(kinfk.dask.fk(frame, robot, links=LINKS, state_column=STATE)).result()


def test_columns_are_checked_when_the_graph_is_built(robot: kinfk.Robot, tmp_path: Path) -> None:
    _dataset(tmp_path / "in", robot, "list", files=1)
    frame = dd.read_parquet(tmp_path / "in")
    with pytest.raises(kinfk.ConfigurationError, match=r"^the Dask DataFrame: no column 'observation\.stat'"):
        kinfk.dask.fk(frame, robot, links=LINKS, state_column="observation.stat")
    with pytest.raises(kinfk.ConfigurationError, match=r"already has a column 'tool0\.x'"):
        kinfk.dask.fk(frame.assign(**{"tool0.x": 1.0}), robot, links=LINKS, state_column=STATE)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda r: kinfk.dask.fk(np.zeros((3, 6)), r, links=LINKS), "a Dask DataFrame or a Dask array"),
        (lambda r: kinfk.dask.fk(da.zeros((3, 5)), r, links=LINKS), r"shape \(3, 5\); expected \(N, 6\)"),
        (lambda r: kinfk.dask.fk(da.zeros((3, 6)), r, links=LINKS, state_column=STATE), "apply to a Dask DataFrame"),
        (lambda r: kinfk.dask.fk(da.zeros((3, 6)), r, links=["tool0", "tool0"]), "'tool0' twice"),
        (lambda r: kinfk.dask.fk(da.zeros((3, 6)), r, links=[]), "links is empty"),
        (lambda r: kinfk.dask.fk(da.zeros((3, 6)), r, links=LINKS, threads=0), "threads=0"),
        (lambda r: kinfk.dask.pose_files(r, [], "out", scheduler="local", links=LINKS), "no input files"),
        (
            lambda r: kinfk.dask.pose_files(r, ["a/x.parquet", "b/x.parquet"], "out", scheduler="local", links=LINKS),
            "both would write",
        ),
        (lambda r: kinfk.dask.pose_files(r, ["x.parquet"], ".", scheduler="local", links=LINKS), "holds this input"),
    ],
    ids=["numpy", "shape", "array-options", "repeated-link", "no-links", "threads", "no-inputs", "same-name", "in-place"],
)
def test_unusable_arguments_are_refused_before_anything_runs(robot: kinfk.Robot, call: Any, message: str) -> None:
    with pytest.raises((kinfk.ArgumentError, kinfk.ConfigurationError), match=message):
        call(robot)


def test_an_unknown_link_lists_close_names(robot: kinfk.Robot) -> None:
    with pytest.raises(kinfk.UnknownNameError, match="tool0"):
        kinfk.dask.fk(da.zeros((3, 6)), robot, links=["tool"])


def test_a_scheduler_that_is_not_an_address_is_refused(robot: kinfk.Robot, tmp_path: Path) -> None:
    with pytest.raises(kinfk.ArgumentError, match="expected a scheduler address"):
        kinfk.dask.pose_files(robot, [tmp_path / "x.parquet"], tmp_path / "out", scheduler="localhost:8786", links=LINKS)


def test_an_unreachable_scheduler_is_one_error_naming_it(robot: kinfk.Robot, tmp_path: Path) -> None:
    paths, _ = _dataset(tmp_path / "in", robot, "list", files=1, groups=1)
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}), pytest.raises(kinfk.ArgumentError) as caught:
        kinfk.dask.pose_files(robot, paths, tmp_path / "out", scheduler="tcp://127.0.0.1:1", links=LINKS)
    assert str(caught.value).startswith("scheduler 'tcp://127.0.0.1:1': cannot reach it"), caught.value
    assert os.listdir(tmp_path / "out") == []


def test_pose_files_starts_and_closes_its_own_local_cluster(robot: kinfk.Robot, tmp_path: Path) -> None:
    paths, q = _dataset(tmp_path / "in", robot, "named", files=2, groups=1)
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    rows = kinfk.dask.pose_files(robot, paths, tmp_path / "out", scheduler="local", links=LINKS, quat="xyzw")
    assert rows == len(q)
    _no_partials(tmp_path / "out", [p.name for p in paths])
    _assert_poses(pa.concat_tables([pq.read_table(tmp_path / "out" / p.name) for p in paths]).to_pandas(), robot, q, quat="xyzw")
    left = [p for p in psutil.Process().children(recursive=True) if p.pid not in before and p.status() != psutil.STATUS_ZOMBIE]
    left = [p for p in left if "multiprocessing.resource_tracker" not in " ".join(p.cmdline())]  # the process's one helper
    assert not left, f"the call's worker processes are still running: {left}"


def test_tasks_run_the_kernel_on_the_threads_asked_and_put_the_setting_back(robot: kinfk.Robot) -> None:
    ThreadsRobot.seen.clear()
    q = da.from_array(_q(robot, 30, SEED), chunks=(10, 6))
    given = ThreadsRobot(robot.model, threads=2)
    with dask.config.set(scheduler="sync"):  # in this process, where the record can be read
        kinfk.dask.fk(q, given, links=LINKS).compute()
        assert ThreadsRobot.seen == [1, 1, 1]
        kinfk.dask.fk(q, given, links=LINKS, threads=3).compute()
    assert ThreadsRobot.seen[3:] == [3, 3, 3]
    assert given.threads == 2


def test_import_kinfk_and_kinfk_data_load_no_dask() -> None:
    code = (
        "import json, sys, kinfk, kinfk.data\n"
        "before = [m for m in ('dask', 'distributed', 'kinfk.dask') if m in sys.modules]\n"
        "import kinfk.dask\n"
        "print(json.dumps([before, [m for m in ('dask', 'distributed') if m in sys.modules]]))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=WAIT_S)
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.splitlines()[-1]) == [[], ["dask"]]  # distributed only once pose_files runs


def test_a_file_that_is_not_parquet_is_an_input_file_error_naming_it(
    cluster: tuple[LocalCluster, Client], robot: kinfk.Robot, tmp_path: Path
) -> None:
    local, _ = cluster
    (tmp_path / "notes.parquet").write_text("not Parquet")  # raised on a worker, rebuilt on the client
    with pytest.raises(
        kinfk.InputFileError, match="^" + re.escape(f"{tmp_path / 'notes.parquet'}: not a readable Parquet file")
    ) as caught:
        kinfk.dask.pose_files(
            robot, [tmp_path / "notes.parquet"], tmp_path / "out", scheduler=local.scheduler_address, links=LINKS
        )
    assert caught.value.file == str(tmp_path / "notes.parquet")  # its fields came back too


def test_the_cluster_listens_on_loopback_only(cluster: tuple[LocalCluster, Client]) -> None:
    processes = [psutil.Process(), *psutil.Process().children(recursive=True)]
    listening = [c.laddr for p in processes for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]
    assert len(listening) >= 5, listening  # the scheduler, its HTTP server, two nannies, two workers
    assert all(address.ip == "127.0.0.1" for address in listening), listening
