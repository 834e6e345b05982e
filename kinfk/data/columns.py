"""Poses as table columns: their names, units and float64 values, and the poses themselves
(``T_frame_link`` of a batch, in the root's frame or another link's).

Pose columns are ``LINK.x LINK.y LINK.z`` and the quaternion ``LINK.qw LINK.qx LINK.qy LINK.qz``
(``quat="xyzw"``: ``LINK.qx ... LINK.qw``), or with ``matrix`` the 16 entries ``LINK.m00 ...
LINK.m33`` of ``T_frame_link`` (row-major: ``m03 m13 m23`` is the translation).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .. import transforms
from ..errors import ConfigurationError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..robot import Robot

_XYZW = [1, 2, 3, 0]  # wxyz -> xyzw, as kinfk.cli.options.orientation reorders it
MATRIX_FIELDS = tuple(f"m{r}{c}" for r in range(4) for c in range(4))


def _fields(matrix: bool, quat: str) -> tuple[str, ...]:
    if quat not in transforms.QUAT_ORDERS:
        raise ConfigurationError(f"quat={quat!r}; expected one of {', '.join(transforms.QUAT_ORDERS)}")
    return MATRIX_FIELDS if matrix else ("x", "y", "z", *(f"q{c}" for c in quat))


def pose_columns(links: Sequence[str], *, matrix: bool = False, quat: str = "wxyz") -> list[str]:
    """The pose column names, link by link: ``LINK.x ... LINK.qz`` (7 a link) or ``LINK.m00 ... LINK.m33`` (16)."""
    fields = _fields(matrix, quat)
    return [f"{link}.{field}" for link in links for field in fields]


def pose_units(matrix: bool = False) -> list[str]:
    """The unit of each field of one link's pose columns, in :func:`pose_columns` order: ``m`` for
    positions (x y z, m03 m13 m23), ``1`` for quaternion and rotation entries (and row 3's 0 0 0 1)."""
    if matrix:
        return ["m" if (r < 3 and c == 3) else "1" for r in range(4) for c in range(4)]
    return ["m"] * 3 + ["1"] * 4


def pose_values(
    Ts: Sequence[np.ndarray], links: Sequence[str], *, matrix: bool = False, quat: str = "wxyz"
) -> dict[str, np.ndarray]:
    """Column name -> (n,) float64 values of the poses ``Ts`` (one (n, 4, 4) array per link, in
    ``links`` order), named as :func:`pose_columns` names them. The quaternion is
    :func:`kinfk.transforms.as_quaternion_wxyz`'s (w >= 0), the CSV output's."""
    fields = _fields(matrix, quat)
    if len(Ts) != len(links):
        raise ConfigurationError(f"{len(Ts)} pose arrays for {len(links)} links")
    values: dict[str, np.ndarray] = {}
    for link, T in zip(links, Ts, strict=True):
        T = np.asarray(T, dtype=np.float64)
        if T.ndim != 3 or T.shape[1:] != (4, 4):
            raise ConfigurationError(f"poses of link '{link}' have shape {T.shape}; expected (n, 4, 4)")
        if matrix:
            flat = T.reshape(len(T), 16)
        else:
            wxyz = transforms.as_quaternion_wxyz(T[:, :3, :3])
            flat = np.concatenate([T[:, :3, 3], wxyz[:, _XYZW] if quat == "xyzw" else wxyz], axis=1)
        for k, field in enumerate(fields):
            values[f"{link}.{field}"] = np.ascontiguousarray(flat[:, k])
    return values


def poses_in(
    robot: Robot,
    q: np.ndarray,
    links: Sequence[str],
    frame: str | None = None,
    *,
    floating: Mapping[str, ArrayLike] | None = None,
    planar: Mapping[str, ArrayLike] | None = None,
) -> list[np.ndarray]:
    """``T_frame_link`` (n, 4, 4) of each of ``links`` for configurations ``q`` (n, dof), ``frame``
    the root's by default; one :meth:`~kinfk.Robot.fk` call computes only the paths needed."""
    frame = robot.root if frame is None else frame
    poses = robot.fk(q, links=[frame, *links], floating=floating, planar=planar)
    if frame == robot.root:
        return [poses[link] for link in links]
    T_frame_root = transforms.inverse(poses[frame])
    return [T_frame_root @ poses[link] for link in links]
