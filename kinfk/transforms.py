"""Pure numpy SE(3) / SO(3) helpers, in the lecture's notation.

Conventions: angles in radians, lengths in metres. ``T_a_b`` is a (4, 4) homogeneous matrix that
maps coordinates in frame b to frame a. URDF's ``rpy`` is fixed-axis roll-pitch-yaw:
``R = R_z(yaw) @ R_y(pitch) @ R_x(roll)``. Quaternions are written ``quat_wxyz``, except where
URDF 1.1's own ``quat_xyzw`` is read.
Every function accepts a leading batch of angles where it says so.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .typing import Array


QUAT_ORDERS = ("wxyz", "xyzw")  # the orders a quaternion is written in (kinfk writes wxyz; URDF 1.1 reads xyzw)


def rot_x(angle_rad: ArrayLike) -> Array:
    """R_x(phi), lecture eq. (17). Shape (..., 3, 3) for angles of shape (...)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack([one, zero, zero, zero, c, -s, zero, s, c], axis=-1).reshape((*np.shape(c), 3, 3))


def rot_y(angle_rad: ArrayLike) -> Array:
    """R_y(phi), lecture eq. (18). Shape (..., 3, 3)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack([c, zero, s, zero, one, zero, -s, zero, c], axis=-1).reshape((*np.shape(c), 3, 3))


def rot_z(angle_rad: ArrayLike) -> Array:
    """R_z(phi), lecture eq. (19). Shape (..., 3, 3)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    one, zero = np.ones_like(c), np.zeros_like(c)
    return np.stack([c, -s, zero, s, c, zero, zero, zero, one], axis=-1).reshape((*np.shape(c), 3, 3))


def rot_axis(axis: ArrayLike, angle_rad: ArrayLike) -> Array:
    """Rotation by ``angle_rad`` about the unit ``axis`` (Rodrigues' formula). Shape (..., 3, 3)."""
    u = np.asarray(axis, dtype=float)
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    c, s = np.asarray(c)[..., None, None], np.asarray(s)[..., None, None]
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    R: Array = np.eye(3) * c + s * K + (1.0 - c) * np.outer(u, u)
    return R


def _rpy_rows(roll: float, pitch: float, yaw: float) -> list[list[float]]:
    """Rows of R_z(yaw) @ R_y(pitch) @ R_x(roll), the product of eqs. 17-19 written out."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


def from_rpy(rpy: ArrayLike) -> Array:
    """Rotation matrix of URDF roll-pitch-yaw: R_z(yaw) @ R_y(pitch) @ R_x(roll). Shape (3, 3)."""
    roll, pitch, yaw = (float(v) for v in np.asarray(rpy, dtype=float).reshape(3))
    return np.array(_rpy_rows(roll, pitch, yaw))


def from_xyz_rpy(xyz: Sequence[float], rpy: Sequence[float]) -> Array:
    """Homogeneous (4, 4) transform of a URDF ``<origin xyz rpy>`` (plain numbers: this runs per joint)."""
    x, y, z = map(float, xyz)
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = _rpy_rows(*map(float, rpy))
    # One flat list reshaped: numpy reads it in half the time of the nested rows.
    return np.array([r00, r01, r02, x, r10, r11, r12, y, r20, r21, r22, z, 0.0, 0.0, 0.0, 1.0]).reshape(4, 4)


def from_xyz_quat_xyzw(xyz: Sequence[float], quat_xyzw: Sequence[float]) -> Array:
    """Homogeneous (4, 4) transform of a URDF 1.1 ``<origin xyz quat_xyzw>``; the quaternion
    (x, y, z, w order, as URDF writes it) is normalised first and must not be zero."""
    x, y, z = (float(v) for v in xyz)
    qx, qy, qz, qw = (float(v) for v in quat_xyzw)
    norm = math.hypot(qx, qy, qz, qw)  # no overflow for huge components
    assert norm > 0.0, "a zero quaternion is refused by the reader"
    qx, qy, qz, qw = qx / norm, qy / norm, qz / norm, qw / norm
    # The rotation matrix of a unit quaternion (e.g. Murray, Li, Sastry, eq. A.13), written out.
    return np.array(
        [
            [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw), x],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw), y],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy), z],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def rotations_from_quat_wxyz(quat_wxyz: ArrayLike) -> Array:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) in w, x, y, z order (the
    batched form of :func:`from_xyz_quat_xyzw`'s rotation: Murray, Li, Sastry, eq. A.13)."""
    w, x, y, z = np.moveaxis(np.asarray(quat_wxyz, dtype=float), -1, 0)
    R: Array = np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )
    return R


def as_rpy(R: ArrayLike) -> Array:
    """Roll, pitch, yaw (radians) of rotation matrices (..., 3, 3), inverse of :func:`from_rpy`.

    Pitch is in [-pi/2, pi/2]; at gimbal lock (|pitch| = pi/2) roll is set to 0.
    """
    R = np.asarray(R, dtype=float)
    pitch = np.arctan2(-R[..., 2, 0], np.hypot(R[..., 0, 0], R[..., 1, 0]))
    locked = np.hypot(R[..., 0, 0], R[..., 1, 0]) < 1e-12
    roll = np.where(locked, 0.0, np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    yaw = np.where(locked, np.arctan2(-R[..., 0, 1], R[..., 1, 1]), np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    return np.stack([roll, pitch, yaw], axis=-1)


def as_quaternion_wxyz(R: ArrayLike) -> Array:
    """Unit quaternion (w, x, y, z) with w >= 0 of rotation matrices (..., 3, 3).

    Shepperd's method: pick the largest of the four squared components for stability.
    """
    R = np.asarray(R, dtype=float)
    m00, m11, m22 = R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]
    squares = np.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22], -1)
    best = np.argmax(squares, axis=-1)
    root = np.sqrt(np.maximum(np.take_along_axis(squares, best[..., None], -1)[..., 0], 0.0)) * 2.0
    d21, d02, d10 = R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]
    s21, s02, s10 = R[..., 2, 1] + R[..., 1, 2], R[..., 0, 2] + R[..., 2, 0], R[..., 1, 0] + R[..., 0, 1]
    # Component by component, the branch of the largest square chosen with np.select: the same
    # quotients as stacking all four candidates and picking one, without the (..., 4, 4) array.
    branches = [best == 0, best == 1, best == 2, best == 3]
    q = np.stack(
        [
            np.select(branches, [root / 4, d21 / root, d02 / root, d10 / root]),
            np.select(branches, [d21 / root, root / 4, s10 / root, s02 / root]),
            np.select(branches, [d02 / root, s10 / root, root / 4, s21 / root]),
            np.select(branches, [d10 / root, s02 / root, s21 / root, root / 4]),
        ],
        -1,
    )
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    quat_wxyz: Array = np.where(q[..., :1] < 0, -q, q)
    return quat_wxyz


def rotation_vector(R: ArrayLike) -> Array:
    """The rotation vector ``angle * axis`` (..., 3), angle in [0, pi], of rotations (..., 3, 3):
    log(R) in SO(3), the inverse of :func:`rot_axis`. Through the unit quaternion (w >= 0),
    ``2 atan2(|v|, w) v / |v|``, which stays accurate at small angles and near pi alike."""
    quat_wxyz = as_quaternion_wxyz(R)
    w, v = quat_wxyz[..., 0], quat_wxyz[..., 1:]
    norm = np.linalg.norm(v, axis=-1)
    small = norm < 1e-12
    scale = np.where(small, 2.0 / np.maximum(w, 0.5), 2.0 * np.arctan2(norm, w) / np.where(small, 1.0, norm))
    rotvec: Array = v * scale[..., None]
    return rotvec


def inverse(T: ArrayLike) -> Array:
    """Inverse of rigid transforms (..., 4, 4): [R^T, -R^T p; 0 1]."""
    T = np.asarray(T, dtype=float)
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def free_motion(joint_type: str, axis: Array, value: Array) -> Array:
    """M(value) (N, 4, 4) of a free joint: a ``"floating"`` joint's value is its (N, 4, 4) motion
    already; a ``"planar"`` joint's (N, 3) value ``(u, v, angle_rad)`` translates by
    ``u e1 + v e2`` in the plane normal to the unit ``axis`` (:func:`plane_basis`), then rotates
    about it."""
    if joint_type == "floating":
        return value
    e1, e2 = plane_basis(axis)
    M = np.zeros((value.shape[0], 4, 4))
    M[:, :3, :3] = rot_axis(axis, value[:, 2])
    M[:, :3, 3] = value[:, :1] * e1 + value[:, 1:2] * e2
    M[:, 3, 3] = 1.0
    return M


def plane_basis(normal: Array) -> tuple[Array, Array]:
    """Right-handed orthonormal (e1, e2) spanning the plane normal to the unit ``normal``.

    For a normal along +z this is (x, y); otherwise e1 is the component of the principal axis least
    aligned with the normal, orthogonalised, and e2 = normal x e1.
    """
    if np.array_equal(normal, [0.0, 0.0, 1.0]):
        return np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    seed = np.eye(3)[int(np.argmin(np.abs(normal)))]
    e1 = seed - normal * (seed @ normal)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(normal, e1)
