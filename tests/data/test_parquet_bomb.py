"""Parquet compression bombs: a file of kilobytes whose row group decodes to gigabytes.

A row group is read whole (README, Limitations), so kinfk checks each row group's size from the
footer before reading any (:data:`kinfk.data.parquet.MAX_ROW_GROUP_ROWS`, ``MAX_ROW_GROUP_BYTES``),
and a row group under those bounds that still does not fit is one line too. The command runs in a
real process whose address space is capped (``RLIMIT_AS``), so running out of memory is certain
rather than the machine's luck: one stderr line naming the file and the row group, exit code 2, no
traceback, and nothing written.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import kinfk
from kinfk.cli import main
from kinfk.data import parquet

from conftest import REPO, ROBOTS, one_line

UR5 = ROBOTS / "ur5.urdf"
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
CAP_BYTES = 1 << 30  # the address space of the capped process: kinfk's imports need about 0.4 GiB
CHUNK = 1_000_000  # rows of the one zero array every bomb repeats (8 MB, shared by every chunk)


def bomb(path: Path, rows: int, groups: int = 1, good_first: bool = False) -> Path:
    """UR5 joint columns of zeros, ``rows`` a row group, zstd: a few kilobytes per million rows.
    ``good_first``: a 10-row group comes first (the bomb is row group 1). Written from one zero
    chunk repeated, so the test itself never holds the rows it claims."""
    zeros = pa.array(np.zeros(CHUNK))
    column = pa.chunked_array([zeros] * (rows // CHUNK) + [zeros.slice(0, rows % CHUNK)])
    table = pa.table(dict.fromkeys(UR5_JOINTS, column))
    with pq.ParquetWriter(path, table.schema, compression="zstd") as writer:
        if good_first:
            writer.write_table(table.slice(0, 10))
        for _ in range(groups):
            writer.write_table(table, row_group_size=rows)
    return path


def capped(limit: int) -> Callable[[], None]:
    def apply() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return apply


def pose_capped(*args: str | Path) -> subprocess.CompletedProcess[str]:
    """``kinfk pose UR5 --all ARGS`` in a process of :data:`CAP_BYTES` of address space (one Arrow
    and OpenMP thread: thread stacks count against the cap too)."""
    command = [sys.executable, "-m", "kinfk", "pose", str(UR5), "--all", *map(str, args)]
    env = os.environ | {"OMP_NUM_THREADS": "1"}
    return subprocess.run(command, capture_output=True, text=True, cwd=REPO, timeout=120, env=env, preexec_fn=capped(CAP_BYTES))


def test_a_120_kB_bomb_is_refused_from_its_footer(tmp_path: Path) -> None:
    """The issue's bomb: 5e6 rows of 6 joints in one row group, 120 kB on disk, 240 MB of values and
    gigabytes of poses once read (numpy's MemoryError traceback before)."""
    source = bomb(tmp_path / "in.parquet", 5_000_000)
    assert os.path.getsize(source) < 130_000
    done = pose_capped("--configs", source, "-o", tmp_path / "out.parquet")
    assert done.returncode == 2, done.stderr
    assert one_line(done.stderr), done.stderr
    assert f"{source}, row group 0: 5000000 rows, over the limit of {parquet.MAX_ROW_GROUP_ROWS}" in done.stderr
    assert sorted(os.listdir(tmp_path)) == ["in.parquet"]  # no output, no partial


def test_a_row_group_within_the_bounds_that_does_not_fit_is_one_line(tmp_path: Path) -> None:
    """4e6 rows pass the footer check but need gigabytes: the MemoryError (numpy's or Arrow's) is one line."""
    source = bomb(tmp_path / "in.parquet", 4_000_000, good_first=True)
    assert pq.ParquetFile(source).metadata.row_group(1).num_rows <= parquet.MAX_ROW_GROUP_ROWS
    done = pose_capped("--configs", source, "-o", tmp_path / "out.parquet")
    assert done.returncode == 2, done.stderr
    assert one_line(done.stderr), done.stderr
    assert f"{source}, row group 1: 4000000 rows do not fit in memory" in done.stderr
    assert sorted(os.listdir(tmp_path)) == ["in.parquet"]  # row group 0 was written to the partial file: gone


def test_a_bomb_in_a_folder_stops_the_run_before_any_file_is_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "in").mkdir()
    pq.write_table(pa.table(dict.fromkeys(UR5_JOINTS, np.zeros(10))), tmp_path / "in" / "a.parquet")
    bomb(tmp_path / "in" / "b.parquet", parquet.MAX_ROW_GROUP_ROWS + 1, good_first=True)
    code = main(["pose", str(UR5), "--configs", str(tmp_path / "in"), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err.splitlines()[-1] + "\n"
    assert code == 2 and one_line(err), err
    assert f"b.parquet, row group 1: {parquet.MAX_ROW_GROUP_ROWS + 1} rows, over the limit" in err
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())


def test_repeated_list_values_count_against_the_decoded_bound(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Few rows, long lists: the values of a list column count, not its rows (the bound lowered to
    1 MB so the file stays small: 2,000 rows of 100 values is 1.6 MB of doubles decoded)."""
    monkeypatch.setattr(parquet, "MAX_ROW_GROUP_BYTES", 1_000_000)
    values = pa.array(np.zeros(200_000))
    state = pa.ListArray.from_arrays(pa.array(np.arange(0, 200_001, 100, dtype=np.int32)), values)
    source = tmp_path / "lists.parquet"
    pq.write_table(pa.table({"observation.state": state}), source)
    robot = kinfk.load(UR5)
    with pytest.raises(
        kinfk.InputFileError, match=r"lists.parquet, row group 0: \d+ bytes of values decoded, over the limit of 1000000"
    ):
        parquet.pose_file(robot, source, tmp_path / "out.parquet", links=["tool0"], state_column="observation.state")
    assert sorted(os.listdir(tmp_path)) == ["lists.parquet"]


def test_the_footer_check_reads_no_row_group(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """pose_file refuses before a row group is read: reading one here is a failure of the test."""
    source = bomb(tmp_path / "in.parquet", parquet.MAX_ROW_GROUP_ROWS + 1)

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("a row group was read")

    monkeypatch.setattr(pq.ParquetFile, "read_row_group", never)
    with pytest.raises(kinfk.InputFileError, match="row group 0: 4194305 rows, over the limit of 4194304"):
        parquet.pose_file(kinfk.load(UR5), source, tmp_path / "out.parquet", links=["tool0"])
    assert not (tmp_path / "out.parquet").exists()


def test_row_groups_at_the_bound_are_read(tmp_path: Path) -> None:
    """The bound is not a guess at a smaller file: a row group of exactly MAX_ROW_GROUP_ROWS passes the check."""
    source = bomb(tmp_path / "in.parquet", parquet.MAX_ROW_GROUP_ROWS)
    reader = parquet.open_parquet(source)
    parquet.check_row_groups(reader, str(source))
    assert parquet.row_group_size(reader, 0) == (parquet.MAX_ROW_GROUP_ROWS, parquet.MAX_ROW_GROUP_ROWS * 8 * 6)
