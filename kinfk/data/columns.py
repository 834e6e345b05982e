"""Poses as table columns: which ones a table gets (:class:`PoseColumns`, one frozen value), their
names, units and float64 values, and the poses themselves (``T_frame_link`` of a batch, in the
root's frame or another link's).

Pose columns are ``LINK.x LINK.y LINK.z`` and the quaternion ``LINK.qw LINK.qx LINK.qy LINK.qz``
(``quat="xyzw"``: ``LINK.qx ... LINK.qw``), or with ``matrix`` the 16 entries ``LINK.m00 ...
LINK.m33`` of ``T_frame_link`` (row-major: ``m03 m13 m23`` is the translation).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .. import transforms
from ..errors import ArgumentError, ConfigurationError
from .states import Layout, layout

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..robot import Robot

_XYZW = [1, 2, 3, 0]  # wxyz -> xyzw, as kinfk.cli.options.orientation reorders it
MATRIX_FIELDS = tuple(f"m{r}{c}" for r in range(4) for c in range(4))


def _check_quat(quat: str) -> None:
    if quat not in transforms.QUAT_ORDERS:
        raise ConfigurationError(f"quat={quat!r}; expected one of {', '.join(transforms.QUAT_ORDERS)}")


def _fields(matrix: bool, quat: str) -> tuple[str, ...]:
    _check_quat(quat)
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
        for k, suffix in enumerate(fields):
            values[f"{link}.{suffix}"] = np.ascontiguousarray(flat[:, k])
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


@dataclass(frozen=True)
class PoseColumns:
    """Which pose columns a table gets, and how their poses are computed: one value, built once
    (by :meth:`build` from a caller's keywords, or by hand) and handed to
    :func:`kinfk.data.pose_file`, :func:`kinfk.dask.fk` and :func:`kinfk.dask.pose_files` as
    ``columns=``.

    Fields:
        links: the links whose poses are written, in column order (names of ``robot.link_names``).
        state_column: the list column holding each row's joint values (radians, metres), or
            ``None`` (default): columns named like the joints.
        state_order: the joints of ``state_column``'s entries, in order; ``None`` (default):
            ``robot.joint_names``. Only with a ``state_column``.
        matrix: ``False`` (default): ``LINK.x LINK.y LINK.z`` (metres) and the quaternion;
            ``True``: the 16 entries ``LINK.m00 ... LINK.m33`` of ``T_frame_link``, row-major.
        quat: the quaternion's column order, ``"wxyz"`` (default) or ``"xyzw"``
            (:data:`kinfk.transforms.QUAT_ORDERS`); checked when the value is made.
        relative_to: the link whose frame the poses are in; ``None`` (default): the root's.
        floating: floating joint name -> ``T_parent_child`` motion (4, 4), one for every row, as
            :meth:`kinfk.Robot.fk` takes it; ``None`` (default): identity. Held as given.
        planar: planar joint name -> ``(u, v, angle_rad)`` (3,), one for every row; ``None``
            (default): identity. Held as given.

    Raises:
        ConfigurationError: ``quat`` is not one of the orders (on making the value).
    """

    links: tuple[str, ...]
    state_column: str | None = None
    state_order: tuple[str, ...] | None = None
    matrix: bool = False
    quat: str = "wxyz"
    relative_to: str | None = None
    # Arrays have no one truth value: two values compare by the other fields only.
    floating: Mapping[str, ArrayLike] | None = field(default=None, compare=False)
    planar: Mapping[str, ArrayLike] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        # Tuples whatever sequence was given, so the value does not change with the caller's list.
        object.__setattr__(self, "links", tuple(self.links))
        repeated = [link for k, link in enumerate(self.links) if link in self.links[:k]]
        if repeated:  # a table cannot hold a column twice (a Parquet file so written cannot be read back)
            raise ArgumentError(f"links names '{repeated[0]}' twice; each pose column must be named once")
        if self.state_order is not None:
            object.__setattr__(self, "state_order", tuple(self.state_order))
        _check_quat(self.quat)

    @classmethod
    def build(
        cls,
        robot: Robot,
        columns: PoseColumns | None = None,
        *,
        links: Iterable[str] | None = None,
        state_column: str | None = None,
        state_order: Sequence[str] | None = None,
        matrix: bool = False,
        quat: str = "wxyz",
        relative_to: str | None = None,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
    ) -> PoseColumns:
        """``columns``, or the value of the keywords (the fields), its links checked against ``robot``.

        Raises:
            ArgumentError: both ``columns`` and a keyword, or neither ``columns`` nor ``links``.
            ConfigurationError: ``quat`` is not one of the orders.
            UnknownNameError: a link or ``relative_to`` is not the robot's (close matches listed).
        """
        given = {
            "links": links is not None, "state_column": state_column is not None, "state_order": state_order is not None,
            "matrix": bool(matrix), "quat": quat != "wxyz", "relative_to": relative_to is not None,
            "floating": floating is not None, "planar": planar is not None,
        }  # fmt: skip
        if columns is None:
            if links is None:
                raise ArgumentError("no links: name the links whose poses to write (links=, or columns=PoseColumns(...))")
            order = None if state_order is None else tuple(state_order)
            columns = cls(
                links=tuple(links), state_column=state_column, state_order=order, matrix=matrix, quat=quat,
                relative_to=relative_to, floating=floating, planar=planar,
            )  # fmt: skip
        elif any(given.values()):
            first = next(name for name, is_given in given.items() if is_given)
            raise ArgumentError(f"columns and {first}: give the pose columns one way, a PoseColumns or its keywords")
        for link in columns.links:
            robot.link(link)  # UnknownNameError with close matches
        if columns.relative_to is not None:
            robot.link(columns.relative_to)
        return columns

    def frame(self, robot: Robot) -> str:
        """The link the poses are expressed in: ``relative_to``, or the robot's root."""
        return robot.root if self.relative_to is None else self.relative_to

    def names(self) -> list[str]:
        """The pose column names (:func:`pose_columns`)."""
        return pose_columns(self.links, matrix=self.matrix, quat=self.quat)

    def layout(self, names: Sequence[str], robot: Robot, where: str = "") -> Layout:
        """Where a table with columns ``names`` holds the joint values (:func:`kinfk.data.layout`)."""
        return layout(names, robot, state_column=self.state_column, state_order=self.state_order, where=where)

    def values(self, Ts: Sequence[np.ndarray]) -> dict[str, np.ndarray]:
        """Column name -> (n,) float64 values of the poses ``Ts``, one per link (:func:`pose_values`)."""
        return pose_values(Ts, self.links, matrix=self.matrix, quat=self.quat)
