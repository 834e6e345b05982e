"""What a Robot hands out cannot change it, and what it is handed cannot alias its output (issue 11).

Expected values come from the URDF files (limits as written, origins multiplied in the test).
"""

from __future__ import annotations

import numpy as np
import pytest

import kinfk

from conftest import ORACLE_TOL, ROBOTS, SEED

TWO_PI = 6.28318530717959  # ur5.urdf's bound on every joint, as written there
QUADRUPED_LEG = ([-0.8, -1.6, -2.6], [0.8, 1.6, 2.6])  # quadruped.urdf: hip roll, hip pitch, knee of each leg


def test_limits_are_the_files_bounds() -> None:
    lower, upper = kinfk.load(ROBOTS / "ur5.urdf").limits
    assert lower.tolist() == [-TWO_PI] * 6 and upper.tolist() == [TWO_PI] * 6
    lower, upper = kinfk.load(ROBOTS / "quadruped.urdf").limits
    assert lower.tolist() == QUADRUPED_LEG[0] * 4 and upper.tolist() == QUADRUPED_LEG[1] * 4


@pytest.mark.parametrize("name", ["ur5.urdf", "quadruped.urdf"])
def test_limits_cannot_be_written_through(name: str) -> None:
    robot = kinfk.load(ROBOTS / name)
    lower, upper = robot.limits
    before = (lower.tolist(), upper.tolist())
    with pytest.raises(ValueError, match="read-only"):
        lower[0] = 100.0
    with pytest.raises(ValueError, match="read-only"):
        upper[:] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        lower += 1.0
    assert ([b.tolist() for b in robot.limits]) == list(before)
    assert robot.limits[0][0] == before[0][0] != 100.0


def _q_inside(out: np.ndarray, dof: int) -> np.ndarray:
    """(N, dof) configurations viewing the first N * dof numbers of ``out``'s buffer."""
    n = out.shape[0]
    q = out.reshape(-1)[: n * dof].reshape(n, dof)
    q[:] = np.random.default_rng(SEED).uniform(-1.0, 1.0, size=(n, dof))
    return q


@pytest.mark.parametrize("name", ["ur5.urdf", "quadruped.urdf"])
def test_out_over_q_is_refused(name: str) -> None:
    robot = kinfk.load(ROBOTS / name)
    out = np.zeros((10, len(robot.link_names), 4, 4))
    q = _q_inside(out, robot.dof)
    given = q.copy()
    with pytest.raises(kinfk.ConfigurationError, match=r"^out shares memory with q; ") as error:
        robot.fk(q, out=out)
    assert "\n" not in str(error.value)
    assert np.array_equal(q, given), "nothing is written before the check"


def test_out_over_a_single_q_is_refused() -> None:
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    out = np.zeros((1, len(robot.link_names), 4, 4))
    with pytest.raises(kinfk.ConfigurationError, match=r"^out shares memory with q; "):
        robot.fk(out.reshape(-1)[: robot.dof], out=out)


def test_out_over_a_floating_joints_motion_is_refused() -> None:
    robot = kinfk.load(ROBOTS / "floating_base.urdf")
    out = np.zeros((4, len(robot.link_names), 4, 4))
    out[:, 0] = np.eye(4)
    motion = out[:, 0]  # (4, 4, 4) identities inside out
    with pytest.raises(kinfk.ConfigurationError, match=r"^out shares memory with floating joint 'base_joint'; "):
        robot.fk(np.zeros((4, robot.dof)), floating={"base_joint": motion}, out=out)


def _zero_pose_by_hand(robot: kinfk.Robot) -> np.ndarray:
    # ur5.urdf is one chain listed in order, so at q = 0 its last link's pose is the product of every C_i
    T = np.eye(4)
    for joint in robot.joints:
        T = T @ joint.origin
    return T


def test_out_of_its_own_is_written_and_returned() -> None:
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    q = np.random.default_rng(SEED).uniform(-TWO_PI, TWO_PI, size=(16, robot.dof))
    q[0] = 0.0
    out = np.full((16, len(robot.link_names), 4, 4), np.nan)
    poses = robot.fk(q, out=out)
    assert poses.array is out
    assert np.array_equal(out, robot.fk(q).array)
    tool = robot.link_names[-1]
    assert tool == "tool0"
    assert np.abs(poses[tool][0] - _zero_pose_by_hand(robot)).max() < ORACLE_TOL


def test_out_beside_q_in_one_buffer_is_accepted() -> None:
    # q's two rows lie on either side of out: their bounds span out but no number is shared, so
    # this is not an overlap (np.shares_memory, not the bounds-only np.may_share_memory).
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    size = 2 * len(robot.link_names) * 16
    buffer = np.zeros(robot.dof + size + robot.dof)
    out = buffer[robot.dof : robot.dof + size].reshape(2, len(robot.link_names), 4, 4)
    q = np.lib.stride_tricks.as_strided(buffer, shape=(2, robot.dof), strides=((robot.dof + size) * 8, 8))
    assert np.may_share_memory(out, q) and not np.shares_memory(out, q)
    poses = robot.fk(q, out=out)
    assert poses.array is out
    for T in poses["tool0"]:
        assert np.abs(T - _zero_pose_by_hand(robot)).max() < ORACLE_TOL
    assert not buffer[: robot.dof].any() and not buffer[-robot.dof :].any(), "q is left as it was"


def test_an_unpickled_robot_keeps_its_model_read_only() -> None:
    import pickle

    robot = pickle.loads(pickle.dumps(kinfk.load(ROBOTS / "planar_2r.urdf")))
    arrays = [j.origin for j in robot.joints] + [j.axis for j in robot.joints]
    arrays += [v.origin for link in robot.model.links for v in link.visuals]
    assert arrays and not any(a.flags.writeable for a in arrays)
    with pytest.raises(ValueError):
        robot.joints[0].origin[0, 3] = 1.0
