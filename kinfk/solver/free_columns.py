"""The Jacobian columns of floating and planar joints (``Robot.jacobian(..., free_joints=True)``).

A free joint's columns are its child frame's body-frame velocity, as pinocchio's free-flyer and
planar joints define theirs: with R and o the child frame's rotation and origin in the root frame
and p the point, a linear unit e gives ``[R e; 0]`` and an angular unit e ``[(R e) × (p − o); R e]``.
A floating joint has six (linear x y z, angular x y z in its child frame's axes, pinocchio's
``v = (v_local; w_local)``), a planar joint three (along its plane basis e1, e2 and about its axis,
in its child frame: pinocchio's planar vx, vy, wz for the xy plane). Computed from the poses, in
NumPy: nothing here runs in the kernel.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import transforms

if TYPE_CHECKING:
    from ..model import Joint, RobotModel
    from ..typing import Array

FLOATING_COLUMNS = ("vx", "vy", "vz", "wx", "wy", "wz")
PLANAR_COLUMNS = ("v1", "v2", "w")  # along e1, e2 (transforms.plane_basis) and about the axis


def free_joints(model: RobotModel) -> tuple[Joint, ...]:
    """The floating joints, then the planar ones, each in the file's (topological) order."""
    joints = model.joints
    return tuple(j for j in joints if j.type == "floating") + tuple(j for j in joints if j.type == "planar")


def column_names(model: RobotModel) -> tuple[str, ...]:
    """``JOINT.vx`` ... ``JOINT.wz`` per floating joint, then ``JOINT.v1 JOINT.v2 JOINT.w`` per planar one."""
    return tuple(
        f"{j.name}.{c}" for j in free_joints(model) for c in (FLOATING_COLUMNS if j.type == "floating" else PLANAR_COLUMNS)
    )


def above(model: RobotModel, link: str) -> frozenset[str]:
    """The joints on the path from the root to ``link``."""
    by_child = {j.child: j for j in model.joints}
    names: set[str] = set()
    while link in by_child:
        joint = by_child[link]
        names.add(joint.name)
        link = joint.parent
    return frozenset(names)


def columns(
    model: RobotModel, link: str, T_root_link: Array, Ts_root_child: dict[str, Array], offset: Array, local: bool
) -> Array:
    """(N, 6, 6 F + 3 P): the free joints' columns (:func:`free_joints` order) for the point
    ``offset`` (3,) of ``link``, from ``T_root_link`` (N, 4, 4) and each free joint's child frame
    pose ``Ts_root_child[name]`` (N, 4, 4); in the link's axes when ``local``, else the root's."""
    joints = free_joints(model)
    path = above(model, link)
    n = T_root_link.shape[0]
    p = T_root_link[:, :3, :3] @ offset + T_root_link[:, :3, 3]  # (N, 3) the point, root frame
    blocks: list[Array] = []
    for joint in joints:
        width = 6 if joint.type == "floating" else 3
        block = np.zeros((n, 6, width))
        if joint.name in path:
            T = Ts_root_child[joint.name]
            R, o = T[:, :3, :3], T[:, :3, 3]
            if joint.type == "floating":
                linear, angular = R, R  # (N, 3, 3): columns R e_x, R e_y, R e_z
            else:
                e1, e2 = transforms.plane_basis(joint.axis)
                linear, angular = R @ np.stack([e1, e2], axis=1), (R @ joint.axis)[:, :, None]
            k = linear.shape[2]
            block[:, :3, :k] = linear
            block[:, :3, k:] = np.cross(angular, (p - o)[:, :, None], axis=1)
            block[:, 3:, k:] = angular
        blocks.append(block)
    J = np.concatenate(blocks, axis=2) if blocks else np.zeros((n, 6, 0))
    if local:  # both halves into the link's axes: R_link^T v, R_link^T w
        Rt = np.swapaxes(T_root_link[:, :3, :3], 1, 2)
        J = np.concatenate([Rt @ J[:, :3], Rt @ J[:, 3:]], axis=1)
    return J
