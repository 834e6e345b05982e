"""robot.jacobian(..., out=buffer): written into the caller's array, checked as fk's out= is (issue 28).

Expected values: the closed form of robots/planar_2r.urdf derived by hand in tests/solver/test_jacobian.py
(imported from there), and the same call without ``out`` (the values must not depend on where
they are written). The refusals are fk's, with the Jacobian's shape (N, 6, columns).
"""

from __future__ import annotations

import numpy as np
import pytest
from test_jacobian import POINT, _planar_2r_expected

import kinfk

from conftest import ORACLE_TOL, ROBOTS, SEED

SHAPE_MESSAGE = r"^out must be a writeable C-contiguous float64 array of shape \({}\)$"


def _planar_2r() -> tuple[kinfk.Robot, np.ndarray]:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    q = np.random.default_rng(SEED).uniform(-np.pi, np.pi, size=(7, robot.dof))
    q[0] = 0.0
    return robot, q


@pytest.mark.parametrize("frame", ["world", "local"])
@pytest.mark.parametrize("point", [None, POINT])
def test_a_batch_is_written_into_out_and_out_is_returned(kernel: str, frame: str, point: np.ndarray | None) -> None:
    robot, q = _planar_2r()
    out = np.full((len(q), 6, robot.dof), np.nan)
    J = robot.jacobian("tool", q, frame=frame, point=point, out=out)  # type: ignore[arg-type]
    assert J is out
    for n in range(len(q)):
        expected = _planar_2r_expected(q[n, 0], q[n, 1], np.zeros(3) if point is None else point)[frame]
        np.testing.assert_allclose(out[n], expected, rtol=0, atol=ORACLE_TOL)
    assert np.array_equal(out, robot.jacobian("tool", q, frame=frame, point=point)), "the same values as a fresh result"  # type: ignore[arg-type]


def test_a_single_configuration_is_written_into_out_of_one_row(kernel: str) -> None:
    robot, q = _planar_2r()
    out = np.full((1, 6, robot.dof), np.nan)
    J = robot.jacobian("tool", q[3], out=out)
    assert J.shape == (6, robot.dof) and np.shares_memory(J, out) and J.base is out
    np.testing.assert_allclose(out[0], _planar_2r_expected(q[3, 0], q[3, 1], np.zeros(3))["world"], rtol=0, atol=ORACLE_TOL)
    assert np.array_equal(J, robot.jacobian("tool", q[3]))


def test_repeated_batches_reuse_the_buffer(kernel: str) -> None:
    robot, q = _planar_2r()
    out = np.empty((len(q), 6, robot.dof))
    first = robot.jacobian("tool", q, out=out).copy()
    second = robot.jacobian("tool", q[::-1].copy(), out=out)
    assert second is out and np.array_equal(second, first[::-1])


def test_free_joint_columns_are_written_into_out(kernel: str) -> None:
    robot = kinfk.load(ROBOTS / "floating_base.urdf")
    columns = robot.dof + len(robot.free_column_names)
    assert columns == robot.dof + 6
    q = np.random.default_rng(SEED + 1).uniform(-1.0, 1.0, size=(5, robot.dof))
    motion = np.tile(np.eye(4), (5, 1, 1))
    motion[:, :3, 3] = np.random.default_rng(SEED + 2).uniform(-1.0, 1.0, size=(5, 3))
    out = np.full((5, 6, columns), np.nan)
    J = robot.jacobian("camera", q, floating={"base_joint": motion}, free_joints=True, out=out)
    assert J is out
    fresh = robot.jacobian("camera", q, floating={"base_joint": motion}, free_joints=True)
    assert np.array_equal(out, fresh)
    # The floating joint's linear columns at an unrotated base: the unit axes of the root frame.
    np.testing.assert_allclose(out[:, :3, robot.dof : robot.dof + 3], np.tile(np.eye(3), (5, 1, 1)), rtol=0, atol=ORACLE_TOL)
    with pytest.raises(kinfk.ConfigurationError, match=SHAPE_MESSAGE.format(f"5, 6, {columns}")):
        robot.jacobian("camera", q, free_joints=True, out=np.empty((5, 6, robot.dof)))


@pytest.mark.parametrize(
    "make",
    [
        lambda n, dof: np.empty((n, 6, dof + 1)),  # a column too many
        lambda n, dof: np.empty((n + 1, 6, dof)),  # a row too many
        lambda n, dof: np.empty((6, dof)),  # a single Jacobian's shape for a batch
        lambda n, dof: np.empty((n, 6, dof), dtype=np.float32),
        lambda n, dof: np.empty((n, dof, 6)).transpose(0, 2, 1),  # the shape, not C-contiguous
        lambda n, dof: np.zeros((n, 6, dof)).tolist(),  # not an ndarray
    ],
    ids=["columns", "rows", "2-d", "float32", "transposed", "list"],
)
def test_an_unfit_out_is_refused(kernel: str, make: object) -> None:
    robot, q = _planar_2r()
    out = make(len(q), robot.dof)  # type: ignore[operator]
    with pytest.raises(kinfk.ConfigurationError, match=SHAPE_MESSAGE.format(f"{len(q)}, 6, {robot.dof}")):
        robot.jacobian("tool", q, out=out)


def test_a_read_only_out_is_refused(kernel: str) -> None:
    robot, q = _planar_2r()
    out = np.zeros((len(q), 6, robot.dof))
    out.setflags(write=False)
    with pytest.raises(kinfk.ConfigurationError, match=SHAPE_MESSAGE.format(f"{len(q)}, 6, {robot.dof}")):
        robot.jacobian("tool", q, out=out)
    assert not out.any()


def test_a_single_configuration_wants_out_of_one_row(kernel: str) -> None:
    robot, q = _planar_2r()
    with pytest.raises(kinfk.ConfigurationError, match=SHAPE_MESSAGE.format(f"1, 6, {robot.dof}")):
        robot.jacobian("tool", q[0], out=np.empty((6, robot.dof)))


def test_out_over_q_is_refused_before_anything_is_written(kernel: str) -> None:
    robot, _ = _planar_2r()
    out = np.zeros((4, 6, robot.dof))
    q = out.reshape(-1)[: 4 * robot.dof].reshape(4, robot.dof)
    q[:] = np.random.default_rng(SEED).uniform(-1.0, 1.0, size=q.shape)
    given = out.copy()
    with pytest.raises(kinfk.ConfigurationError, match=r"^out shares memory with q; ") as error:
        robot.jacobian("tool", q, out=out)
    assert "\n" not in str(error.value)
    assert np.array_equal(out, given)


def test_out_over_a_single_q_is_refused(kernel: str) -> None:
    robot, _ = _planar_2r()
    out = np.zeros((1, 6, robot.dof))
    with pytest.raises(kinfk.ConfigurationError, match=r"^out shares memory with q; "):
        robot.jacobian("tool", out.reshape(-1)[: robot.dof], out=out)


def test_out_over_the_point_is_refused(kernel: str) -> None:
    robot, q = _planar_2r()
    out = np.zeros((len(q), 6, robot.dof))
    point = out.reshape(-1)[:3]
    point[:] = POINT
    with pytest.raises(kinfk.ConfigurationError, match=r"^out shares memory with point; "):
        robot.jacobian("tool", q, point=point, out=out)
    assert np.array_equal(point, POINT)


def test_out_over_a_floating_joints_motion_is_refused(kernel: str) -> None:
    robot = kinfk.load(ROBOTS / "floating_base.urdf")
    out = np.zeros((2, 6, robot.dof + 6))  # with the floating joint's columns: room for two motions
    motions = out.reshape(-1)[:32].reshape(2, 4, 4)
    motions[:] = np.eye(4)
    q = np.zeros((2, robot.dof))
    with pytest.raises(kinfk.ConfigurationError, match=r"^out shares memory with floating joint 'base_joint'; "):
        robot.jacobian("camera", q, floating={"base_joint": motions}, free_joints=True, out=out)
    buffer = np.zeros(64)  # the dof columns only: out and the motions overlap in part
    motions = buffer[16:48].reshape(2, 4, 4)
    motions[:] = np.eye(4)
    with pytest.raises(kinfk.ConfigurationError, match=r"^out shares memory with floating joint 'base_joint'; "):
        robot.jacobian("camera", q, floating={"base_joint": motions}, out=buffer[: 12 * robot.dof].reshape(2, 6, robot.dof))
