""":func:`kinfk.data.read_configs` on the files a ROS user hands it first (issue 25 item 4): a CSV
with no header line (numbers where the joint names should be), and a folder of logs."""

from __future__ import annotations

from pathlib import Path

import pytest

import kinfk
from kinfk.data import read_configs
from kinfk.errors import ConfigurationError

from conftest import ROBOTS

UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")


@pytest.fixture(scope="module")
def ur5() -> kinfk.Robot:
    return kinfk.load(ROBOTS / "ur5.urdf")


@pytest.mark.parametrize(
    ("first", "width"),
    [("0,0.5,-1.2,0,0,0", 6), ("0, 0.5, -1.2", 3), ("1e-3,90deg,inf", 3), ("0.5", 1), ('"0","1"', 2)],
)
def test_numbers_on_line_1_are_no_header(ur5: kinfk.Robot, tmp_path: Path, first: str, width: int) -> None:
    path = tmp_path / "log.csv"
    path.write_text(f"{first}\n0,0,0,0,0,0\n")
    with pytest.raises(ConfigurationError) as err:
        read_configs(path, ur5)
    assert str(err.value) == (
        f"{path}:1: no header: line 1 is {width} number{'s' if width > 1 else ''}; a CSV of configurations starts"
        f" with a line naming the joint of each column, e.g. {','.join(UR5_JOINTS)} (the 6 joints of robot 'ur5', in order)"
    )


def test_a_header_with_an_unnamed_column_is_still_a_header(ur5: kinfk.Robot, tmp_path: Path) -> None:
    """pandas' unnamed index column, then numbers: a column without a name is not a number."""
    path = tmp_path / "log.csv"
    path.write_text(",0,1\n")
    with pytest.raises(ConfigurationError, match="no column of the header is a joint") as err:
        read_configs(path, ur5)
    assert "no header" not in str(err.value)


def test_a_long_robot_lists_twelve_joints(tmp_path: Path) -> None:
    links = "".join(f'<link name="l{k}"/>' for k in range(21))
    joints = "".join(
        f'<joint name="j{k}" type="revolute"><parent link="l{k}"/><child link="l{k + 1}"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for k in range(20)
    )
    robot = kinfk.load_string(f'<robot name="snake">{links}{joints}</robot>')
    path = tmp_path / "log.csv"
    path.write_text(",".join(["0"] * 20) + "\n")
    with pytest.raises(ConfigurationError, match=r"e\.g\. j0,j1,j2,j3,j4,j5,j6,j7,j8,j9,j10,j11,\.\.\. \(the 20 joints"):
        read_configs(path, robot)


def test_a_folder_is_refused_saying_what_it_holds(ur5: kinfk.Robot, tmp_path: Path) -> None:
    from kinfk.data.configs import folder_holds  # here: on code without it, the other tests still run

    logs = tmp_path / "logs"
    (logs / "run=2").mkdir(parents=True)
    (logs / "_meta").mkdir()
    for name in ("b.csv", "a.CSV", "run=2/q.npy", "run=2/t.parquet", "_meta/x.csv", ".x.csv", "_y.csv", "read.me"):
        (logs / name).write_text("")
    holds = folder_holds(str(logs))
    assert holds == {
        ".csv": [str(logs / "a.CSV"), str(logs / "b.csv")],
        ".npy": [str(logs / "run=2" / "q.npy")],
        ".parquet": [str(logs / "run=2" / "t.parquet")],
    }
    with pytest.raises(ConfigurationError) as err:
        read_configs(logs, ur5)
    assert str(err.value) == (
        f"{logs}: is a folder, holding 2 .csv files, 1 .npy file and 1 .parquet file; expected one .csv or .npy"
        f" file of configurations, e.g. {logs / 'a.CSV'}"
    )
    (tmp_path / "empty").mkdir()
    with pytest.raises(ConfigurationError, match=r"empty: is a folder, holding no \.csv, \.npy or \.parquet file; expected one"):
        read_configs(tmp_path / "empty", ur5)
