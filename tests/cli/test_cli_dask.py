"""``kinfk pose --configs DATA --dask SCHEDULER``: the same output files as one process, one-line errors.

A real ``distributed.LocalCluster`` of two worker processes on 127.0.0.1, started and closed here;
the command line runs in a subprocess, as a user runs it.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from distributed import LocalCluster

from conftest import REPO, ROBOTS, SEED

UR5 = ROBOTS / "ur5.urdf"
STATE = "observation.state"


@pytest.fixture(scope="module")
def scheduler() -> Iterator[str]:
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None) as cluster:
        yield cluster.scheduler_address


def _write(path: Path, q: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    state = pa.FixedSizeListArray.from_arrays(pa.array(q.reshape(-1)), q.shape[1])
    pq.write_table(pa.table({"episode": np.arange(len(q)), STATE: state}), path, row_group_size=400)


def _pose(*args: str) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "kinfk", "pose", str(UR5), "--state-column", STATE, "--link", "tool0", *args]
    return subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=120)


def test_dask_writes_the_files_one_process_writes(scheduler: str, tmp_path: Path) -> None:
    rng = np.random.default_rng(SEED)
    for name in ("a.parquet", "sub/b.parquet", "sub/c.parquet"):
        _write(tmp_path / "in" / name, rng.uniform(-3, 3, (1000, 6)))
    alone = _pose("--configs", str(tmp_path / "in"), "-o", str(tmp_path / "alone"))
    assert alone.returncode == 0, alone.stderr
    spread = _pose("--configs", str(tmp_path / "in"), "-o", str(tmp_path / "dask"), "--dask", scheduler)
    assert spread.returncode == 0, spread.stderr
    assert "joint limits are not checked with --dask" in spread.stderr
    written = sorted(p.relative_to(tmp_path / "dask").as_posix() for p in (tmp_path / "dask").rglob("*") if p.is_file())
    assert written == ["a.parquet", "sub/b.parquet", "sub/c.parquet"]  # the folder's relative names, nothing else
    for name in written:
        assert pq.read_table(tmp_path / "dask" / name).equals(pq.read_table(tmp_path / "alone" / name)), name


@pytest.mark.parametrize("where", ["address", "local"])
def test_a_bad_file_is_one_line_naming_it_and_nothing_of_it_is_left(scheduler: str, tmp_path: Path, where: str) -> None:
    """With ``local`` the workers are the command's own processes: their logs would reach its stderr."""
    q = np.zeros((1000, 6))
    q[650, 3] = np.nan  # row group 1 (400 rows each), its row 250
    _write(tmp_path / "in" / "bad.parquet", q)
    done = _pose(
        "--configs", str(tmp_path / "in"), "-o", str(tmp_path / "out"), "--dask", scheduler if where == "address" else "local"
    )
    assert done.returncode == 2
    notes = ("joint limits are not checked", "that are not joints, copied to the output")
    errors = [line for line in done.stderr.splitlines() if not any(note in line for note in notes)]
    assert len(errors) == 1, done.stderr  # no worker log ("Compute Failed"), no traceback
    assert errors[0].startswith("kinfk: ") and "bad.parquet, row group 1" in errors[0] and "NaN" in errors[0]
    assert not [p for p in (tmp_path / "out").rglob("*") if p.is_file()]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--strict-limits"], "--strict-limits: joint limits are not checked on Dask workers"),
        (["--dask", "scheduler-host:8786"], "expected a scheduler address (tcp://HOST:PORT) or 'local'"),
    ],
)
def test_what_dask_cannot_do_is_usage(tmp_path: Path, extra: list[str], message: str) -> None:
    _write(tmp_path / "in" / "a.parquet", np.zeros((10, 6)))
    dask = [] if "--dask" in extra else ["--dask", "local"]
    done = _pose("--configs", str(tmp_path / "in"), "-o", str(tmp_path / "out"), *dask, *extra)
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_dask_applies_to_parquet_only(tmp_path: Path) -> None:
    (tmp_path / "q.csv").write_text("shoulder_pan_joint\n0.5\n")
    command = [sys.executable, "-m", "kinfk", "pose", str(UR5), "--configs", str(tmp_path / "q.csv"), "--dask", "local"]
    done = subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=60)
    assert done.returncode == 2 and done.stderr.strip() == "kinfk: --dask applies to Parquet --configs"
