"""scripts/bench.py's Jacobian helpers: kinfk's ``robot.jacobian`` next to pinocchio's ``computeFrameJacobian``.

Not run on its own; ``python scripts/bench.py`` imports it (scripts/ is first on the path there).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pinocchio as pin

import kinfk

# Row names, as printed by bench.py.
JAC_BATCH, JAC_SINGLE = "kinfk batched jacobian, tip", "kinfk single jacobian, tip"
NP_JAC_BATCH, NP_JAC_SINGLE = "kinfk numpy batched jacobian, tip", "kinfk numpy single jacobian, tip"
PIN_JAC = "pinocchio loop, computeFrameJacobian"


def pinocchio_columns(model: Any, joint_names: tuple[str, ...]) -> np.ndarray:
    """(dof,) intp: kinfk's Jacobian column i is pinocchio's velocity index ``columns[i]``.

    Both number one column per actuated joint (pinocchio's mimic followers have nv = 0 and add
    into their leader's column, as kinfk's do), in different orders: kinfk's is ``joint_names``,
    pinocchio's its depth-first joint tree (Talos's head comes after its arms).
    """
    columns = []
    for name in joint_names:
        joint = model.joints[model.getJointId(name)]
        assert joint.nv == 1, f"{name}: {joint.shortname()} has {joint.nv} velocity columns in pinocchio"
        columns.append(joint.idx_v)
    assert sorted(columns) == list(range(model.nv)), "pinocchio's columns are not kinfk's, reordered"
    return np.array(columns, dtype=np.intp)


def pinocchio_jacobian(model: Any, data: Any, link: str) -> Callable[[np.ndarray], np.ndarray]:
    """pinocchio's (6, nv) Jacobian of ``link`` at a pinocchio q, in kinfk's ``frame="world"`` convention.

    LOCAL_WORLD_ALIGNED: the velocity of the link's origin and its angular velocity, both in the
    world's axes. ``computeFrameJacobian`` with q runs its own forward pass, so one call is the
    whole work of one configuration, as one ``robot.jacobian(link, q)`` is.
    """
    frame_id = model.getFrameId(link, pin.BODY)
    assert frame_id < len(model.frames), f"pinocchio has no body frame {link!r}"

    def jacobian(q_pin: np.ndarray) -> np.ndarray:
        return pin.computeFrameJacobian(model, data, q_pin, frame_id, pin.LOCAL_WORLD_ALIGNED)

    return jacobian


def agreement(
    robots: Mapping[str, kinfk.Robot],
    reference: Callable[[np.ndarray], np.ndarray],
    columns: np.ndarray,
    link: str,
    q: np.ndarray,
    q_pin: np.ndarray,
    qs_batch: np.ndarray,
) -> dict[str, float]:
    """Kernel name -> max abs difference of any entry between pinocchio's Jacobian at ``q_pin`` and
    kinfk's at ``q`` (the same configuration), through both calls timed: single, and row 0 of a
    batch whose row 0 is ``q``."""
    J_pin = reference(q_pin)[:, columns]
    assert np.array_equal(qs_batch[0], q), "row 0 of the batch must be the configuration checked"
    diffs = {}
    for kernel, robot in robots.items():
        single, batched = robot.jacobian(link, q), robot.jacobian(link, qs_batch)[0]
        assert single.shape == batched.shape == J_pin.shape, (single.shape, batched.shape, J_pin.shape)
        diffs[kernel] = max(float(np.abs(single - J_pin).max()), float(np.abs(batched - J_pin).max()))
    return diffs
