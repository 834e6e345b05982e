"""Floating and planar joints as unknowns of IK (``free_base=True``).

:meth:`kinfk.Robot.jacobian` with ``free_joints`` gives their columns as the child frame's
body-frame velocity (pinocchio's free-flyer and planar joints); a step ``(v, omega)`` of a floating
joint moves its motion ``T_parent_child`` to ``T_parent_child @ [Rot(omega) v; 0 1]`` (first order
in the step, exact for a pure rotation or translation), one ``(v1, v2, w)`` of a planar joint its
``(u, v, angle)`` by ``Rot2(angle) (v1, v2)`` and ``w``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..model import Joint
    from ..typing import Array


def widths(joints: Sequence[Joint]) -> list[int]:
    """The columns each free joint adds: 6 for a floating joint, 3 for a planar one."""
    return [6 if joint.type == "floating" else 3 for joint in joints]


def retract(values: dict[str, Array], joints: Sequence[Joint], step: Array) -> dict[str, Array]:
    """The free joints' values (name -> (n, 4, 4) or (n, 3)) moved by their part of ``step``
    (n, 6 F + 3 P), in :func:`widths`' order; new arrays."""
    moved: dict[str, Array] = {}
    column = 0
    for joint, width in zip(joints, widths(joints), strict=True):
        part = step[:, column : column + width]
        value = values[joint.name]
        if joint.type == "floating":
            M = np.zeros((len(part), 4, 4))
            M[:, :3, :3] = _rotations(part[:, 3:])
            M[:, :3, 3] = part[:, :3]
            M[:, 3, 3] = 1.0
            moved[joint.name] = value @ M
        else:
            c, s = np.cos(value[:, 2]), np.sin(value[:, 2])
            du = c * part[:, 0] - s * part[:, 1]
            dv = s * part[:, 0] + c * part[:, 1]
            moved[joint.name] = value + np.stack([du, dv, part[:, 2]], axis=1)
        column += width
    return moved


def _rotations(omega: Array) -> Array:
    """Rot(omega) (n, 3, 3) of rotation vectors (n, 3): Rodrigues' formula, one axis per row."""
    angle = np.linalg.norm(omega, axis=1)
    u = omega / np.where(angle > 0, angle, 1.0)[:, None]
    K = np.zeros((len(omega), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -u[:, 2], u[:, 1], -u[:, 0]
    K -= np.swapaxes(K, 1, 2)
    s, c = np.sin(angle)[:, None, None], (1.0 - np.cos(angle))[:, None, None]
    R: Array = np.eye(3) + s * K + c * (K @ K)
    return R
