"""kinfk.transforms against formulas written out here: the lecture's eqs. (17)-(19), Rodrigues,
the expanded URDF roll-pitch-yaw product and the standard quaternion-to-matrix formula.

Samples are seeded random rotations plus the awkward ones: identity, near-identity, 180 degrees
and near-180 degrees, and pitch at and near +-pi/2 (gimbal lock).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kinfk import transforms as tf

from conftest import ORACLE_TOL, SEED

N_RANDOM = 200


# --- the oracles, written out --------------------------------------------------------------------
def lecture_R_x(phi: float) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)  # eq. (17)


def lecture_R_y(phi: float) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=float)  # eq. (18)


def lecture_R_z(phi: float) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)  # eq. (19)


def rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    """R = I + sin(a) K + (1 - cos(a)) K^2, K the cross-product matrix of the unit axis."""
    x, y, z = axis
    K = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], dtype=float)
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def rpy_written_out(roll: float, pitch: float, yaw: float, exact_pitch: tuple[float, float] | None = None) -> np.ndarray:
    """R_z(yaw) R_y(pitch) R_x(roll), multiplied out by hand; ``exact_pitch`` gives (cos, sin) of pitch exactly."""
    cr, sr, cy, sy = math.cos(roll), math.sin(roll), math.cos(yaw), math.sin(yaw)
    cp, sp = exact_pitch or (math.cos(pitch), math.sin(pitch))
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def quaternion_to_matrix(q: np.ndarray) -> np.ndarray:
    """The standard formula for a unit quaternion (w, x, y, z)."""
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


# --- samples -------------------------------------------------------------------------------------
def random_unit_vectors(n: int, rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def sample_rotations() -> list[np.ndarray]:
    """Random rotations, plus rotations by 0, 1e-9, pi - 1e-9 and pi about random and principal axes."""
    rng = np.random.default_rng(SEED)
    axes = np.vstack([np.eye(3), -np.eye(3), random_unit_vectors(N_RANDOM, rng)])
    angles = rng.uniform(0.0, math.pi, size=len(axes))
    out = [rodrigues(a, t) for a, t in zip(axes, angles, strict=True)]
    for a in axes[::10]:
        out += [rodrigues(a, t) for t in (0.0, 1e-9, math.pi - 1e-9, math.pi - 1e-6, math.pi)]
    return out


ROTATIONS = sample_rotations()
ANGLES = [0.0, 1e-12, -1e-12, 0.3, -1.2, math.pi / 2, math.pi - 1e-12, -math.pi, 2.5 * math.pi]


# --- rot_x / rot_y / rot_z -----------------------------------------------------------------------
@pytest.mark.parametrize("angle", ANGLES)
@pytest.mark.parametrize(("ours", "lecture"), [(tf.rot_x, lecture_R_x), (tf.rot_y, lecture_R_y), (tf.rot_z, lecture_R_z)])
def test_principal_rotations_equal_the_lecture_matrices(ours, lecture, angle: float) -> None:
    np.testing.assert_allclose(ours(angle), lecture(angle), rtol=0, atol=ORACLE_TOL)


@pytest.mark.parametrize(("ours", "lecture"), [(tf.rot_x, lecture_R_x), (tf.rot_y, lecture_R_y), (tf.rot_z, lecture_R_z)])
def test_principal_rotations_batch_over_any_leading_shape(ours, lecture) -> None:
    angles = np.random.default_rng(SEED).uniform(-4, 4, size=(2, 3))
    batch = ours(angles)
    assert batch.shape == (2, 3, 3, 3)
    for index in np.ndindex(2, 3):
        np.testing.assert_allclose(batch[index], lecture(angles[index]), rtol=0, atol=ORACLE_TOL)


# --- rot_axis ------------------------------------------------------------------------------------
@pytest.mark.parametrize("angle", ANGLES)
@pytest.mark.parametrize(("axis", "principal"), [((1, 0, 0), lecture_R_x), ((0, 1, 0), lecture_R_y), ((0, 0, 1), lecture_R_z)])
def test_rot_axis_about_principal_axes_is_rot_x_y_z(axis, principal, angle: float) -> None:
    np.testing.assert_allclose(tf.rot_axis(axis, angle), principal(angle), rtol=0, atol=ORACLE_TOL)
    np.testing.assert_allclose(tf.rot_axis(-np.array(axis, dtype=float), angle), principal(-angle), rtol=0, atol=ORACLE_TOL)


def test_rot_axis_about_random_axes_is_rodrigues_and_orthonormal() -> None:
    rng = np.random.default_rng(SEED)
    for axis, angle in zip(random_unit_vectors(N_RANDOM, rng), rng.uniform(-2 * math.pi, 2 * math.pi, N_RANDOM), strict=True):
        R = tf.rot_axis(axis, angle)
        np.testing.assert_allclose(R, rodrigues(axis, angle), rtol=0, atol=ORACLE_TOL)
        np.testing.assert_allclose(R.T @ R, np.eye(3), rtol=0, atol=ORACLE_TOL)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=ORACLE_TOL)
        np.testing.assert_allclose(R @ axis, axis, rtol=0, atol=ORACLE_TOL)  # the axis is left in place


def test_rot_axis_batches_over_angles() -> None:
    rng = np.random.default_rng(SEED)
    axis = random_unit_vectors(1, rng)[0]
    angles = rng.uniform(-4, 4, size=(4, 5))
    batch = tf.rot_axis(axis, angles)
    assert batch.shape == (4, 5, 3, 3)
    for index in np.ndindex(4, 5):
        np.testing.assert_allclose(batch[index], rodrigues(axis, angles[index]), rtol=0, atol=ORACLE_TOL)


# --- roll, pitch, yaw ----------------------------------------------------------------------------
def test_from_rpy_is_rz_ry_rx_written_out() -> None:
    rng = np.random.default_rng(SEED)
    for roll, pitch, yaw in rng.uniform(-math.pi, math.pi, size=(N_RANDOM, 3)):
        expected = rpy_written_out(roll, pitch, yaw)
        np.testing.assert_allclose(tf.from_rpy([roll, pitch, yaw]), expected, rtol=0, atol=ORACLE_TOL)
        np.testing.assert_allclose(expected, lecture_R_z(yaw) @ lecture_R_y(pitch) @ lecture_R_x(roll), rtol=0, atol=ORACLE_TOL)


def test_from_xyz_rpy_is_a_homogeneous_transform() -> None:
    T = tf.from_xyz_rpy([0.1, -2.0, 3.5], [0.4, -0.5, 0.6])
    np.testing.assert_allclose(T[:3, :3], rpy_written_out(0.4, -0.5, 0.6), rtol=0, atol=ORACLE_TOL)
    np.testing.assert_array_equal(T[:3, 3], [0.1, -2.0, 3.5])
    np.testing.assert_array_equal(T[3], [0, 0, 0, 1])


def test_as_rpy_inverts_from_rpy_away_from_gimbal_lock() -> None:
    rng = np.random.default_rng(SEED)
    margin = 1e-3  # keeps roll and yaw off the +-pi wrap and pitch off +-pi/2
    roll_yaw = rng.uniform(-math.pi + margin, math.pi - margin, size=(N_RANDOM, 2))
    pitch = rng.uniform(-math.pi / 2 + margin, math.pi / 2 - margin, size=N_RANDOM)
    rpy = np.column_stack([roll_yaw[:, 0], pitch, roll_yaw[:, 1]])
    back = tf.as_rpy(np.array([rpy_written_out(*row) for row in rpy]))
    assert back.shape == (N_RANDOM, 3)
    np.testing.assert_allclose(back, rpy, rtol=0, atol=1e-9)  # angles from atan2 of O(1) entries


@pytest.mark.parametrize("pitch", [math.pi / 2, -math.pi / 2])
@pytest.mark.parametrize("distance", [None, 0.0, 1e-15, 1e-13, 1e-10, 1e-6])
def test_as_rpy_at_and_near_gimbal_lock_gives_the_same_rotation(pitch: float, distance: float | None) -> None:
    rng = np.random.default_rng(SEED)
    # None: cos(pitch) exactly 0, so R[0, 0] = R[1, 0] = R[2, 1] = R[2, 2] = 0 and only roll -+ yaw is defined
    exact = (0.0, math.copysign(1.0, pitch)) if distance is None else None
    pitch -= math.copysign(distance or 0.0, pitch)
    for roll, yaw in rng.uniform(-math.pi, math.pi, size=(50, 2)):
        R = rpy_written_out(roll, pitch, yaw, exact)
        rpy = tf.as_rpy(R)
        assert -math.pi / 2 <= rpy[1] <= math.pi / 2
        np.testing.assert_allclose(rpy_written_out(*rpy), R, rtol=0, atol=ORACLE_TOL)


# --- quaternions ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("R", "quat_wxyz"),
    [
        (np.eye(3), (1, 0, 0, 0)),
        (lecture_R_x(math.pi), (0, 1, 0, 0)),
        (lecture_R_y(math.pi), (0, 0, 1, 0)),
        (lecture_R_z(math.pi), (0, 0, 0, 1)),
        (lecture_R_z(math.pi / 2), (math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4))),
        (lecture_R_x(-math.pi / 2), (math.cos(math.pi / 4), -math.sin(math.pi / 4), 0, 0)),
    ],
)
def test_as_quaternion_wxyz_known_values(R: np.ndarray, quat_wxyz) -> None:
    np.testing.assert_allclose(tf.as_quaternion_wxyz(R), quat_wxyz, rtol=0, atol=ORACLE_TOL)


def test_as_quaternion_wxyz_round_trips_with_w_non_negative() -> None:
    for R in ROTATIONS:
        q = tf.as_quaternion_wxyz(R)
        assert q.shape == (4,)
        assert q[0] >= 0.0
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=ORACLE_TOL)
        np.testing.assert_allclose(quaternion_to_matrix(q), R, rtol=0, atol=ORACLE_TOL)


def test_as_quaternion_wxyz_batches() -> None:
    stack = np.array(ROTATIONS[:12]).reshape(3, 4, 3, 3)
    batch = tf.as_quaternion_wxyz(stack)
    assert batch.shape == (3, 4, 4)
    for index in np.ndindex(3, 4):
        np.testing.assert_array_equal(batch[index], tf.as_quaternion_wxyz(stack[index]))


# --- inverse -------------------------------------------------------------------------------------
def test_inverse_of_rigid_transforms() -> None:
    rng = np.random.default_rng(SEED)
    Ts = np.zeros((len(ROTATIONS), 4, 4))
    Ts[:, :3, :3] = ROTATIONS
    Ts[:, :3, 3] = rng.uniform(-5, 5, size=(len(ROTATIONS), 3))
    Ts[:, 3, 3] = 1.0
    inv = tf.inverse(Ts)
    assert inv.shape == Ts.shape
    for T, T_inv in zip(Ts, inv, strict=True):
        np.testing.assert_allclose(T_inv @ T, np.eye(4), rtol=0, atol=1e-11)  # translations up to 5 m
        np.testing.assert_allclose(T @ T_inv, np.eye(4), rtol=0, atol=1e-11)
        np.testing.assert_array_equal(tf.inverse(T), T_inv)


def test_rotations_from_quat_wxyz_equal_rodrigues_of_the_same_axis_and_angle() -> None:
    """q = (cos(a/2), sin(a/2) u) is the rotation by a about the unit u: against rot_axis, batched."""
    rng = np.random.default_rng(SEED)
    axes = rng.normal(size=(20, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = rng.uniform(-np.pi, np.pi, 20)
    quats = np.column_stack([np.cos(angles / 2), np.sin(angles / 2)[:, None] * axes])
    R = tf.rotations_from_quat_wxyz(quats)
    assert R.shape == (20, 3, 3)
    for k in range(20):
        assert np.allclose(R[k], tf.rot_axis(axes[k], angles[k]), atol=ORACLE_TOL)
