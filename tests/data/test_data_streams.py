"""kinfk.data.read_configs: CSV and .npy files of configurations streamed chunk by chunk from
Python, as Parquet is (kinfk/data/configs.py, csv_header.py, csv_rows.py, npy.py). Values are held
against numpy.loadtxt and numpy.load of the same files, reordered and converted by hand."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import kinfk
import kinfk.data

# A revolute joint 'a', a prismatic 'slide', a fixed 'tool_joint' and 'b', which mimics 'a': q is (a, slide).
URDF = """<robot name="streams">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tool"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="l1"/><child link="l2"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="b" type="revolute"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/><mimic joint="a"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool"/></joint>
</robot>
"""
ROWS = 7  # not a multiple of the chunk
CHUNK = 3


@pytest.fixture
def robot(tmp_path: Path) -> kinfk.Robot:
    path = tmp_path / "streams.urdf"
    path.write_text(URDF)
    return kinfk.load(path)


def values() -> np.ndarray:
    """(ROWS, 2): column 0 radians for 'a', column 1 metres for 'slide'."""
    rows = np.arange(ROWS, dtype=float)
    return np.column_stack([0.25 * rows - 0.5, 0.125 * rows])


def streamed(source: kinfk.data.ConfigSource) -> tuple[list[int], np.ndarray]:
    chunks = list(source)
    return [len(c) for c in chunks], np.concatenate(chunks)


def test_a_csv_streams_in_chunks_as_numpy_reads_it(robot: kinfk.Robot, tmp_path: Path) -> None:
    path = tmp_path / "log.csv"
    header = "time,slide,a"  # another order than q's, and a column that is not a joint
    lines = [f"{0.01 * k:.2f},{float(s)!r},{float(a)!r}" for k, (a, s) in enumerate(values())]
    path.write_text("\n".join([header, *lines]) + "\n")
    source = kinfk.data.read_configs(path, robot, chunk_rows=CHUNK)
    sizes, q = streamed(source)
    table = np.loadtxt(path, delimiter=",", skiprows=1)  # time, slide, a
    assert robot.joint_names == ("a", "slide")
    assert sizes == [3, 3, 1]
    assert np.array_equal(q, table[:, [2, 1]])
    assert source.extra_names == ("time",) and source.missing == ()
    copied = [cells for _, chunk in source.chunks() for cells in chunk]
    assert copied == [[f"{0.01 * k:.2f}"] for k in range(ROWS)]


def test_a_csv_in_degrees_leaves_metres_alone_and_a_missing_joint_sits_at_zero(robot: kinfk.Robot, tmp_path: Path) -> None:
    path = tmp_path / "deg.csv"
    path.write_text("a\n90\n-45\n30deg\n")
    with_deg = kinfk.data.read_configs(path, robot, all_degrees=True)
    assert with_deg.missing == ("slide",)
    expected = np.array([[math.pi / 2, 0.0], [-math.pi / 4, 0.0], [math.pi / 6, 0.0]])
    np.testing.assert_allclose(np.concatenate(list(with_deg)), expected, rtol=0, atol=1e-15)
    plain = np.concatenate(list(kinfk.data.read_configs(path, robot)))  # only the suffixed cell is degrees
    np.testing.assert_allclose(plain[:, 0], [90.0, -45.0, math.pi / 6], rtol=0, atol=1e-15)


def test_an_npy_streams_in_chunks_as_numpy_loads_it(robot: kinfk.Robot, tmp_path: Path) -> None:
    path = tmp_path / "q.npy"
    np.save(path, values().astype(np.float32))  # any numeric dtype; read as float64
    sizes, q = streamed(kinfk.data.read_configs(str(path), robot, chunk_rows=CHUNK))
    assert sizes == [3, 3, 1]
    assert q.dtype == np.float64 and np.array_equal(q, np.load(path).astype(np.float64))
    degrees = np.concatenate(list(kinfk.data.read_configs(path, robot, all_degrees=True)))
    assert np.array_equal(degrees[:, 0], np.radians(np.load(path)[:, 0].astype(np.float64)))
    assert np.array_equal(degrees[:, 1], np.load(path)[:, 1].astype(np.float64))  # metres stay metres


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("bad.csv", "a,slide\n0,0\n0,x\n", "bad.csv:3: 'x' is not a number; expected 2 numbers per row"),
        ("mimic.csv", "a,b\n0,0\n", "bad.csv:1: header: column 'b': joint 'b' mimics 'a'; give 'a' instead"),
        ("fixed.csv", "a,tool_joint\n0,0\n", "column 'tool_joint': joint 'tool_joint' is fixed, not a joint of q"),
        ("q.txt", "a\n0\n", "q.txt: configurations must be .csv or .npy, not '.txt'"),
    ],
)
def test_a_file_that_cannot_be_used_is_a_library_error_naming_it(
    robot: kinfk.Robot, tmp_path: Path, name: str, text: str, message: str
) -> None:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(kinfk.ConfigurationError) as raised:
        list(kinfk.data.read_configs(path, robot))
    assert type(raised.value).__module__ == "kinfk.errors"  # the library's error, not the command line's
    assert message.replace("bad.csv", name) in str(raised.value)


def test_a_wrong_width_npy_is_refused_before_any_row_is_read(robot: kinfk.Robot, tmp_path: Path) -> None:
    path = tmp_path / "wide.npy"
    np.save(path, np.zeros((4, 3)))
    with pytest.raises(kinfk.ConfigurationError, match=r"array of shape \(4, 3\); expected \(N, 2\)"):
        kinfk.data.read_configs(path, robot)
