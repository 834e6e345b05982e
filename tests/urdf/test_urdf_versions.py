"""URDF 1.1 and 1.2 (quat_xyzw, capsule, limit acceleration/deceleration/jerk), read as urdfdom 6 reads
them: poses against pinocchio (urdfdom inside) and hand-derived rotations, versions as urdfdom
accepts them, and each feature only from the version that brings it (urdfdom ignores it before)."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest

import kinfk

from conftest import ORACLE_TOL, ROBOTS, SEED, pinocchio_poses

WRIST = ROBOTS / "wrist_quat.urdf"  # version 1.2: quat_xyzw origins, a capsule, limit acceleration/jerk


def with_version(tmp_path: pathlib.Path, version: str | None) -> pathlib.Path:
    """wrist_quat.urdf with its ``<robot version>`` replaced (None: removed)."""
    attribute = f' version="{version}"' if version is not None else ""
    path = tmp_path / "wrist.urdf"
    path.write_text(WRIST.read_text().replace(' version="1.2"', attribute))
    return path


def configurations(robot: kinfk.Robot, n: int = 6) -> np.ndarray:
    lower, upper = robot.limits
    return np.random.default_rng(SEED).uniform(lower, upper, size=(n, robot.dof))


@pytest.mark.parametrize("version", ["1.1", "1.2", None, "1.0"])
def test_poses_equal_pinocchio_for_each_version(version: str | None, tmp_path: pathlib.Path) -> None:
    """From 1.1 on the quaternions turn the frames; before, urdfdom ignores them, and so does kinfk."""
    path = with_version(tmp_path, version)
    robot = kinfk.load(path)
    qs = configurations(robot)
    batch = robot.fk(qs)
    for i, expected in enumerate(pinocchio_poses(path, robot.joint_names, robot.link_names, qs)):
        for link in robot.link_names:
            np.testing.assert_allclose(batch[link][i], expected[link], rtol=0, atol=ORACLE_TOL, err_msg=f"{version} {link}")
    features = [f for f in robot.findings if f.code == "urdf-version-feature"]
    if version in ("1.1", "1.2"):
        assert [f.location.line for f in features] == ([] if version == "1.2" else [line_of(path, "acceleration=")])
    else:
        assert {f.message.split(" is URDF")[0] for f in features} == {
            "quat_xyzw",
            "<capsule>",
            "<limit> acceleration, deceleration or jerk",
        }
        assert all(f.severity == "warning" for f in features)  # the visual's quaternion: no pose depends on it
        ignored = [f for f in robot.findings if f.code == "joint-quat-ignored"]  # the joints': the poses do
        assert sorted(f.location.line for f in ignored) == [22, 30, 38, 45]
        assert all(f.severity == "error" and not f.blocking for f in ignored)


def line_of(path: pathlib.Path, text: str) -> int:
    return next(n for n, line in enumerate(path.read_text().splitlines(), start=1) if text in line)


def test_quaternion_origins_are_the_rotations_they_write() -> None:
    """Hand-derived: 30 degrees about x; 120 degrees about (1, 1, 1), which cycles the axes x -> y -> z."""
    robot = kinfk.load(WRIST)
    c, s = math.cos(math.pi / 6), math.sin(math.pi / 6)
    shoulder = np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0.1], [0, 0, 0, 1]])
    np.testing.assert_allclose(robot.joint("shoulder").origin, shoulder, rtol=0, atol=1e-15)
    cycle = np.array([[0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, 0.3], [0, 0, 0, 1]])
    np.testing.assert_allclose(robot.joint("elbow").origin, cycle, rtol=0, atol=1e-15)


def test_urdf_1_2_limits_are_read() -> None:
    limit = kinfk.load(WRIST).joint("shoulder").limit
    assert limit is not None
    assert (limit.acceleration, limit.deceleration, limit.jerk) == (8.0, 10.0, 100.0)
    assert kinfk.load(WRIST).joint("slide").limit.acceleration is None  # type: ignore[union-attr]


def test_urdf_1_2_limits_are_ignored_before_1_2(tmp_path: pathlib.Path) -> None:
    robot = kinfk.load(with_version(tmp_path, "1.1"))
    limit = robot.joint("shoulder").limit
    assert limit is not None and (limit.acceleration, limit.deceleration, limit.jerk) == (None, None, None)


def test_a_negative_acceleration_is_an_error_that_does_not_block(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "r.urdf"
    path.write_text(WRIST.read_text().replace('acceleration="8"', 'acceleration="-8"'))
    robot = kinfk.load(path)
    assert [(f.code, f.severity, f.blocking) for f in robot.findings] == [("limit-negative", "error", False)]
    with pytest.raises(kinfk.InvalidRobotError, match=r"acceleration -8\.0 is negative"):
        kinfk.load(path, strict=True)


# urdfdom's version parse (measured on pinocchio 4.1 / urdfdom 6): "x.y", each an unsigned integer
# that may start with spaces or '+', from 1.0 to 1.2.
VERSIONS = [" 1.1", "+1.1", "01.1", "1.01", "1. 1", "1.2", "1", "1.0.0", "1.1 ", "1.10", "2.0", "1.3", "0.9", "-1.0", "abc", ""]


@pytest.mark.parametrize("version", VERSIONS)
def test_versions_are_accepted_as_urdfdom_accepts_them(version: str, tmp_path: pathlib.Path) -> None:
    pin = pytest.importorskip("pinocchio")
    path = with_version(tmp_path, version)
    try:
        pin.buildModelFromUrdf(str(path))
        pinocchio_reads = True
    except ValueError:
        pinocchio_reads = False
    try:
        kinfk.load(path)
        kinfk_reads = True
    except kinfk.InvalidRobotError as err:
        kinfk_reads = False
        assert [f.code for f in err.findings] == ["robot-version"]
        assert f'version="{version}"' in str(err)
    assert kinfk_reads == pinocchio_reads


def test_rpy_and_quat_together_are_refused_in_a_joint_and_drop_a_visual(tmp_path: pathlib.Path) -> None:
    text = WRIST.read_text()
    joint = tmp_path / "joint.urdf"
    joint.write_text(text.replace('<origin xyz="0 0 0.1" quat_xyzw=', '<origin xyz="0 0 0.1" rpy="0 0 1" quat_xyzw='))
    with pytest.raises(kinfk.InvalidRobotError) as info:
        kinfk.load(joint)
    assert [(f.code, f.location.element) for f in info.value.findings] == [("origin-rpy-and-quat", "joint 'shoulder'")]
    visual = tmp_path / "visual.urdf"
    visual.write_text(text.replace('quat_xyzw="0 0 0 1"', 'quat_xyzw="0 0 0 1" rpy="0 0 0"'))
    robot = kinfk.load(visual)  # as urdfdom: the visual cannot be read, the robot can
    assert robot.link("upper_arm").visuals == ()
    assert [(f.code, f.blocking) for f in robot.findings] == [("origin-rpy-and-quat", False)]


def test_a_quaternion_that_is_not_unit_is_normalised_with_its_length_said(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "r.urdf"
    path.write_text(WRIST.read_text().replace('quat_xyzw="0 0 0 1"', 'quat_xyzw="0 0 2 0"'))  # 180 degrees about z
    robot = kinfk.load(path)
    (finding,) = robot.findings
    assert (finding.code, finding.severity) == ("quat-not-unit", "warning") and "length 2" in finding.message
    np.testing.assert_allclose(robot.link("upper_arm").visuals[0].origin[:3, :3], np.diag([-1.0, -1.0, 1.0]), atol=1e-15)


def test_a_capsule_is_drawn_with_its_length_between_the_centres() -> None:
    """URDF's capsule length is the cylinder's, between the two half-sphere centres: 0.3 + 2 * 0.04."""
    from kinfk.urdf.packages import PackageSearch
    from kinfk.view.scene import link_parts

    robot = kinfk.load(WRIST)
    warn: list[str] = []
    (part,) = link_parts(robot.model, robot.link("upper_arm"), False, PackageSearch(), warn)
    vertices = np.asarray(part.geometry.vertices) @ part.T_link_part[:3, :3].T + part.T_link_part[:3, 3]
    np.testing.assert_allclose(vertices.min(axis=0), [-0.04, -0.04, 0.15 - 0.19], atol=1e-3)
    np.testing.assert_allclose(vertices.max(axis=0), [0.04, 0.04, 0.15 + 0.19], atol=1e-3)
    assert warn == []
