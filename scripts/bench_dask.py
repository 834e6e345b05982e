"""scripts/bench.py --dask: Panda configurations from Parquet to Parquet, one process against Dask.

Writes a partitioned dataset (FILES Parquet files of row groups of ROW_GROUP rows: ``episode``
and ``frame`` int64 columns and an ``observation.state`` fixed-size list of Panda's 8 joint
values, seeded, within limits), then poses ``panda_hand`` for every row three ways, each through
the command line a user runs:

- ``kinfk pose PANDA --configs DATA -o OUT --state-column observation.state --link panda_hand``,
  one process (its kernel threads on every core);
- the same with ``--dask tcp://...`` against a ``distributed.LocalCluster`` of 1 worker process,
  then of 2 (one kernel thread each, one task per file), started here on 127.0.0.1.

Each run: wall time, rows per second, peak resident memory of the process (or of each worker,
sampled every 0.1 s with psutil), and a spot check of a few output rows against ``robot.pose``.
The output of each run is removed before the next; the dataset at the end.

    python scripts/bench.py --dask              # 10^8 rows: about 9 GB of temporary files, minutes
    python scripts/bench.py --dask --dask-rows 1e6
"""

from __future__ import annotations

import functools
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import kinfk

SEED = 20261215
FILES = 8  # input Parquet files (one Dask task each)
ROW_GROUP = 1_000_000  # rows per row group, as datasets of this size are written
STATE = "observation.state"
TIP = "panda_hand"
SAMPLE_S = 0.1  # how often worker memory is sampled


@dataclass
class Run:
    """One way of posing the dataset."""

    name: str
    wall_s: float = 0.0
    rows: int = 0
    peak_mb: list[float] = field(default_factory=list)  # per process: the CLI's, or each worker's
    max_diff: float = float("nan")  # spot check against robot.pose

    @property
    def rows_per_s(self) -> float:
        return self.rows / self.wall_s if self.wall_s else 0.0


def write_dataset(robot: kinfk.Robot, folder: pathlib.Path, rows: int) -> None:
    """FILES files of row groups of at most ROW_GROUP rows, seeded uniform joint values within limits."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rng = np.random.default_rng(SEED)
    lower, upper = robot.limits
    per_file = -(-rows // FILES)
    start = 0
    for f in range(FILES):
        n_file = min(per_file, rows - start)
        if n_file <= 0:
            break
        with pq.ParquetWriter(folder / f"part-{f:03d}.parquet", _schema(robot.dof)) as writer:
            for g in range(0, n_file, ROW_GROUP):
                n = min(ROW_GROUP, n_file - g)
                q = rng.uniform(lower, upper, (n, robot.dof))
                state = pa.FixedSizeListArray.from_arrays(pa.array(q.reshape(-1)), robot.dof)
                index = np.arange(start + g, start + g + n, dtype=np.int64)
                writer.write_table(
                    pa.table({"episode": index // 1000, "frame": index % 1000, STATE: state}, schema=_schema(robot.dof)),
                    row_group_size=ROW_GROUP,
                )
        start += n_file


def _schema(dof: int) -> Any:
    import pyarrow as pa

    return pa.schema([("episode", pa.int64()), ("frame", pa.int64()), (STATE, pa.list_(pa.float64(), dof))])


def pose_command(panda: pathlib.Path, data: pathlib.Path, out: pathlib.Path, scheduler: str | None) -> list[str]:
    command = [sys.executable, "-m", "kinfk", "pose", str(panda), "--configs", str(data), "-o", str(out)]
    command += ["--state-column", STATE, "--link", TIP]
    return command + (["--dask", scheduler] if scheduler else [])


def run_single(panda: pathlib.Path, data: pathlib.Path, out: pathlib.Path, rows: int) -> Run:
    """The CLI in one process, under /usr/bin/time for its peak resident memory."""
    run = Run("kinfk pose, one process")
    started = time.perf_counter()
    done = subprocess.run(["/usr/bin/time", "-f", "%M", *pose_command(panda, data, out, None)], capture_output=True, text=True)
    run.wall_s = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"bench --dask: kinfk pose failed: {done.stderr.strip()}")
    run.peak_mb = [int(done.stderr.strip().splitlines()[-1]) / 1024]
    run.rows = rows
    return run


def run_cluster(panda: pathlib.Path, data: pathlib.Path, out: pathlib.Path, rows: int, workers: int) -> Run:
    """The CLI with --dask against a LocalCluster of ``workers`` processes (one thread each), each
    worker's resident memory sampled while it runs."""
    import psutil
    from distributed import Client, LocalCluster

    run = Run(f"kinfk pose --dask, {workers} worker{'s' if workers > 1 else ''}")
    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        pids = list(client.run(os.getpid).values())
        peaks = dict.fromkeys(pids, 0.0)
        stop = threading.Event()

        def sample() -> None:
            while not stop.is_set():
                for pid in pids:
                    try:
                        peaks[pid] = max(peaks[pid], psutil.Process(pid).memory_info().rss / 2**20)
                    except psutil.NoSuchProcess:
                        pass
                stop.wait(SAMPLE_S)

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        started = time.perf_counter()
        done = subprocess.run(pose_command(panda, data, out, cluster.scheduler_address), capture_output=True, text=True)
        run.wall_s = time.perf_counter() - started
        stop.set()
        sampler.join()
    if done.returncode != 0:
        raise SystemExit(f"bench --dask: kinfk pose --dask failed: {done.stderr.strip()}")
    run.peak_mb = [peaks[pid] for pid in pids]
    run.rows = rows
    return run


def spot_check(robot: kinfk.Robot, data: pathlib.Path, out: pathlib.Path) -> float:
    """Max |output pose - robot.pose| over the first row group's first 1000 rows of each file."""
    import pyarrow.parquet as pq

    worst = 0.0
    for source in sorted(data.glob("*.parquet")):
        q = np.array(pq.ParquetFile(source).read_row_group(0).column(STATE).to_pylist()[:1000])
        posed = pq.ParquetFile(out / source.name).read_row_group(0).slice(0, len(q))
        T = robot.pose(TIP, q)
        xyz = np.stack([posed.column(f"{TIP}.{c}").to_numpy() for c in "xyz"], axis=1)
        worst = max(worst, float(np.abs(xyz - T[:, :3, 3]).max()))
    return worst


def bench_dask(panda: pathlib.Path, rows: int) -> list[Run]:
    """Every run, in order; prints the table."""
    robot = kinfk.load(panda)
    with tempfile.TemporaryDirectory(prefix="kinfk-bench-dask-") as tmp:
        data, out = pathlib.Path(tmp) / "data", pathlib.Path(tmp) / "out"
        data.mkdir()
        started = time.perf_counter()
        write_dataset(robot, data, rows)
        size_gb = sum(p.stat().st_size for p in data.glob("*.parquet")) / 1e9
        print(f"  dataset: {rows:,} rows in {FILES} files, {size_gb:.1f} GB, written in {time.perf_counter() - started:.0f} s")
        runs = []
        attempts = [functools.partial(run_single, panda, data, out, rows)]
        attempts += [functools.partial(run_cluster, panda, data, out, rows, workers) for workers in (1, 2)]
        for attempt in attempts:
            run = attempt()
            run.max_diff = spot_check(robot, data, out)
            runs.append(run)
            shutil.rmtree(out)
    print(f"\n{rows:,} Panda configurations, Parquet to Parquet ({TIP}: 7 pose columns; 2 CPUs)")
    print(f"{'':44s}{'wall s':>10s}{'rows/s':>14s}{'peak MB per process':>22s}{'max diff':>10s}")
    for run in runs:
        peaks = ", ".join(f"{p:.0f}" for p in run.peak_mb)
        print(f"{run.name:44s}{run.wall_s:10.1f}{run.rows_per_s:14,.0f}{peaks:>22s}{run.max_diff:10.1e}")
    return runs
