"""The program: a :class:`~kinfk.model.RobotModel` flattened once into the kernel's constant arrays.

Structure of arrays, one entry per link in topological order: parent index, motion kind, C_i,
axis, q column, and the affine map ``phi_i = scale_i * q[index_i] + shift_i`` that folds in mimic
multipliers/offsets and the sign of a negative principal axis. :func:`compile_program` hands them
to the kernel it is told to build (:mod:`kinfk.solver.choice` names them), which keeps them.
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model import Joint, Motion, RobotModel, readonly
from .choice import KERNELS
from .protocol import Kernel, Kind

if TYPE_CHECKING:
    from ..typing import Array


# The kernel's kind for each M_i; R_x, R_y, R_z rotate two columns of T_parent @ C_i, every
# translation moves along its axis, and floating and planar motions come from the caller (see protocol.py).
KIND: dict[Motion, Kind] = {
    Motion.FIXED: Kind.FIXED, Motion.R_X: Kind.R_X, Motion.R_Y: Kind.R_Y, Motion.R_Z: Kind.R_Z, Motion.R_AXIS: Kind.R_AXIS,
    Motion.T_X: Kind.TRANSLATE, Motion.T_Y: Kind.TRANSLATE, Motion.T_Z: Kind.TRANSLATE, Motion.T_AXIS: Kind.TRANSLATE,
    Motion.PLANAR: Kind.FREE, Motion.FLOATING: Kind.FREE,
}  # fmt: skip
assert KIND.keys() == set(Motion), "every Motion needs a kernel kind"
_PRINCIPAL_ROTATIONS = (Kind.R_X, Kind.R_Y, Kind.R_Z)  # a negative principal axis flips the sign of phi
_ROOT_ORIGIN, _ROOT_AXIS = readonly(np.eye(4)), readonly(np.zeros(3))  # the root's row of C and axis
_FREE = Kind.FREE


@dataclass(frozen=True)
class Program:
    """Flat description of the solve for a set of links.

    Entry 0 of ``link_names`` is the root (identity); entry k > 0 is the child of the k-th joint in
    topological order: ``Ts[k] = Ts[parent[k]] @ C[k] @ M_k(scale[k] * q[index[k]] + shift[k])``,
    over the constant arrays of :func:`compile_program`, which only ``kernel`` holds.
    ``free_joints`` are the floating and planar joints, in the order of their ``slot``.
    """

    link_names: tuple[str, ...]
    free_joints: tuple[Joint, ...]
    kernel: Kernel  # the kernel compile_program was told to build
    reads_every_joint: bool  # whether every column of q reaches some link of this program


def compile_program(model: RobotModel, targets: Iterable[str] | None = None, *, kernel: str) -> Program:
    """Program for every link of ``model``, or only the links on the paths root -> ``targets``,
    on the kernel ``kernel`` (a key of :data:`kinfk.solver.choice.KERNELS`)."""
    joints = list(model.joints)
    if targets is not None:
        by_child = {j.child: j for j in model.joints}
        keep: set[str] = set()
        for link in targets:
            while link in by_child and link not in keep:
                keep.add(link)
                link = by_child[link].parent
        joints = [j for j in joints if j.child in keep]
    position = {model.root: 0}
    q_index = {name: i for i, name in enumerate(model.joint_names)}
    parent, kind, index, scale, shift, slot = [-1], [Kind.FIXED], [-1], [0.0], [0.0], [-1]
    C, axis = [_ROOT_ORIGIN], [_ROOT_AXIS]
    free: list[Joint] = []
    mimic_of = model.mimic_of
    for k, joint in enumerate(joints, start=1):
        position[joint.child] = k
        parent.append(position[joint.parent])
        C.append(joint.origin)
        axis.append(joint.axis)
        motion = KIND[joint.motion]
        kind.append(motion)
        mimic = mimic_of.get(joint.name)
        leader, multiplier, offset = (joint.name, 1.0, 0.0) if mimic is None else (mimic.joint, mimic.multiplier, mimic.offset)
        principal = joint.principal_axis
        sign = principal[1] if principal and motion in _PRINCIPAL_ROTATIONS else 1.0
        index.append(q_index.get(leader, -1))
        scale.append(sign * multiplier)
        shift.append(sign * offset)
        if motion == _FREE:
            slot.append(len(free))
            free.append(joint)
        else:
            slot.append(-1)
    names = (model.root, *(j.child for j in joints))
    arrays = (
        readonly(parent, np.intp), readonly(kind, np.intc), readonly(C), readonly(axis), readonly(index, np.intp),
        readonly(scale), readonly(shift), readonly(slot, np.intp),
    )  # fmt: skip
    reads_all = set(index) >= set(range(len(model.joint_names)))
    built = KERNELS[kernel](*arrays, identity_motions(len(free))[0])
    return Program(names, tuple(free), built, reads_all)


@functools.cache
def identity_motions(count: int) -> Array:
    """Free-joint motions at identity for one configuration, (1, max(count, 1), 4, 4), read-only."""
    motions = np.zeros((1, max(count, 1), 4, 4))
    motions[:] = np.eye(4)
    motions.setflags(write=False)
    return motions
