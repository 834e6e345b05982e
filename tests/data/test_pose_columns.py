"""kinfk.data.columns.PoseColumns: which pose columns to write, as one frozen value. It is frozen,
it refuses what the keywords refused (bad quaternion order, unknown link) with the same one-line
messages, and kinfk.dask.fk and kinfk.data.pose_file give the same results from it as from the
keywords: robot.fk's poses (pinocchio's for one configuration)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk import data
from kinfk.data.columns import PoseColumns
from kinfk.errors import ArgumentError, ConfigurationError, UnknownNameError

from conftest import ORACLE_TOL, ROBOTS, SEED, pinocchio_poses

dask = pytest.importorskip("dask")
dd = pytest.importorskip("dask.dataframe")
pd = pytest.importorskip("pandas")
pq = pytest.importorskip("pyarrow.parquet")
pa = pytest.importorskip("pyarrow")
import kinfk.dask  # noqa: E402  (after the skips: it imports Dask)

UR5 = ROBOTS / "ur5.urdf"
LINKS = ("tool0", "wrist_1_link")
STATE = "observation.state"
BAD_QUAT = "quat='zyx'; expected one of wxyz, xyzw"  # the message pose_columns gave before the value existed
UNKNOWN = "robot 'ur5': unknown link 'tool'; did you mean 'tool0'?"  # robot.link's, as pose_file gave it


@pytest.fixture(scope="module")
def robot() -> kinfk.Robot:
    return kinfk.load(UR5)


def random_q(robot: kinfk.Robot, n: int) -> np.ndarray:
    return np.random.default_rng(SEED).uniform(-np.pi, np.pi, (n, robot.dof))


def test_the_value_is_frozen() -> None:
    columns = PoseColumns(LINKS, quat="xyzw")
    with pytest.raises(dataclasses.FrozenInstanceError):
        columns.quat = "wxyz"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        columns.links = ("tool0",)  # type: ignore[misc]
    given = ["tool0"]
    held = PoseColumns(given, state_order=["elbow_joint"])  # type: ignore[arg-type]
    given.append("base_link")
    assert held.links == ("tool0",) and held.state_order == ("elbow_joint",)  # copied as tuples, not the caller's list


@pytest.mark.parametrize(
    "make",
    [
        lambda r: PoseColumns(LINKS, quat="zyx"),
        lambda r: PoseColumns.build(r, links=LINKS, quat="zyx"),
        lambda r: data.pose_columns(LINKS, quat="zyx"),  # the function the keywords went through
    ],
    ids=["constructor", "build", "pose_columns"],
)
def test_a_bad_quaternion_order_is_the_same_one_line_error(robot: kinfk.Robot, make: object) -> None:
    with pytest.raises(ConfigurationError) as err:
        make(robot)  # type: ignore[operator]
    assert str(err.value) == BAD_QUAT


@pytest.mark.parametrize("keywords", [{"links": ["tool"]}, {"links": LINKS, "relative_to": "tool"}], ids=["link", "relative_to"])
def test_an_unknown_link_is_the_same_one_line_error(robot: kinfk.Robot, keywords: dict[str, object]) -> None:
    with pytest.raises(UnknownNameError) as err:
        PoseColumns.build(robot, **keywords)  # type: ignore[arg-type]
    assert str(err.value) == UNKNOWN
    with pytest.raises(UnknownNameError) as err:
        PoseColumns.build(robot, PoseColumns(**keywords))  # type: ignore[arg-type]
    assert str(err.value) == UNKNOWN


def test_the_value_or_the_keywords_not_both_nor_neither(robot: kinfk.Robot) -> None:
    with pytest.raises(ArgumentError, match="columns and quat: give the pose columns one way"):
        PoseColumns.build(robot, PoseColumns(LINKS), quat="xyzw")
    with pytest.raises(ArgumentError, match="no links"):
        PoseColumns.build(robot)
    with pytest.raises(ArgumentError, match="relative_to, floating and planar apply to pose_files"):
        kinfk.dask.fk(
            dd.from_pandas(pd.DataFrame({"elbow_joint": [0.0]}), npartitions=1),
            robot,
            columns=PoseColumns(LINKS, relative_to="base_link"),
        )


def rotation(wxyz: np.ndarray) -> np.ndarray:
    """(n, 3, 3) rotation matrices of unit quaternions (n, 4) w x y z (the Hamilton formula)."""
    w, x, y, z = wxyz.T
    return np.stack(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    ).transpose(2, 0, 1)


def frame_of(robot: kinfk.Robot, q: np.ndarray) -> object:
    table = pd.DataFrame({STATE: list(q), "t": np.arange(len(q), dtype=np.float64)})
    with dask.config.set({"dataframe.convert-string": False}):  # the lists stay lists, not their text
        return dd.from_pandas(table, npartitions=3)


@pytest.mark.parametrize("options", [{}, {"quat": "xyzw"}, {"matrix": True}], ids=["wxyz", "xyzw", "matrix"])
def test_dask_fk_with_the_value_equals_fk_with_the_keywords_and_robot_fk(robot: kinfk.Robot, options: dict[str, object]) -> None:
    q = random_q(robot, 25)
    frame = frame_of(robot, q)
    by_keywords = kinfk.dask.fk(frame, robot, links=LINKS, state_column=STATE, **options).compute(scheduler="synchronous")
    value = PoseColumns(LINKS, state_column=STATE, **options)  # type: ignore[arg-type]
    by_value = kinfk.dask.fk(frame, robot, columns=value).compute(scheduler="synchronous")
    pd.testing.assert_frame_equal(by_value, by_keywords, check_exact=True)
    poses = robot.fk(q, links=LINKS)
    for link in LINKS:
        T = poses[link]
        if options.get("matrix"):
            for r in range(4):
                for c in range(4):
                    assert np.array_equal(by_value[f"{link}.m{r}{c}"].to_numpy(), T[:, r, c])
        else:
            assert np.array_equal(by_value[[f"{link}.{a}" for a in "xyz"]].to_numpy(), T[:, :3, 3])
            order = "xyzw" if options.get("quat") == "xyzw" else "wxyz"
            quat = by_value[[f"{link}.q{a}" for a in order]].to_numpy()
            wxyz = quat if order == "wxyz" else quat[:, [3, 0, 1, 2]]
            assert np.array_equal(wxyz, kinfk.transforms.as_quaternion_wxyz(T[:, :3, :3]))  # the CSV output's
            assert np.allclose(rotation(wxyz), T[:, :3, :3], atol=ORACLE_TOL, rtol=0)


def test_one_pose_is_pinocchio_s(robot: kinfk.Robot) -> None:
    q = random_q(robot, 1)
    posed = kinfk.dask.fk(frame_of(robot, q), robot, columns=PoseColumns(("tool0",), state_column=STATE, matrix=True))
    table = posed.compute(scheduler="synchronous")
    T = np.array([[table[f"tool0.m{r}{c}"].iloc[0] for c in range(4)] for r in range(4)])
    (want,) = pinocchio_poses(UR5, robot.joint_names, ("tool0",), q)
    assert np.allclose(T, want["tool0"], atol=ORACLE_TOL, rtol=0)


def test_pose_file_with_the_value_equals_pose_file_with_the_keywords(robot: kinfk.Robot, tmp_path: Path) -> None:
    q = random_q(robot, 12)
    source = tmp_path / "in.parquet"
    pq.write_table(pa.table({name: q[:, k] for k, name in enumerate(robot.joint_names)}), source, row_group_size=5)
    keywords = {"links": list(LINKS), "quat": "xyzw", "relative_to": "shoulder_link"}
    data.pose_file(robot, source, tmp_path / "keywords.parquet", **keywords)  # type: ignore[arg-type]
    data.pose_file(
        robot, source, tmp_path / "value.parquet", columns=PoseColumns(LINKS, quat="xyzw", relative_to="shoulder_link")
    )
    by_keywords, by_value = pq.read_table(tmp_path / "keywords.parquet"), pq.read_table(tmp_path / "value.parquet")
    assert by_value.equals(by_keywords, check_metadata=True)
    T = robot.transform("shoulder_link", "tool0", q)  # T_shoulder_tool0
    assert np.array_equal(by_value.column("tool0.x").to_numpy(), T[:, 0, 3])


def test_a_link_twice_is_refused_when_the_value_is_made(robot: kinfk.Robot, tmp_path: Path) -> None:
    with pytest.raises(ArgumentError, match="links names 'tool0' twice"):
        PoseColumns(links=("tool0", "wrist_3_link", "tool0"))
    with pytest.raises(ArgumentError, match="links names 'tool0' twice"):
        data.pose_file(robot, tmp_path / "nowhere.parquet", tmp_path / "out.parquet", links=["tool0", "tool0"])
    assert not (tmp_path / "out.parquet").exists()
