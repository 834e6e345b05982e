"""What :meth:`kinfk.Robot.ik` returns."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

    from ..typing import Array


@dataclass(frozen=True)
class IKResult:
    """The configuration found for each target, and how well it reaches it.

    For one target the fields are scalars and ``q`` is (dof,); for a batch of N they are (N,)
    arrays and ``q`` is (N, dof). Unreached targets are not errors: ``success`` is False there and
    ``q`` is the closest configuration met (the least weighted error).

    Attributes:
        q: joint values in ``robot.joint_names`` order (radians, metres), every bounded joint
            within its limits (and within the range its mimic followers' limits allow).
        success: every link within ``position_tolerance`` (m) of its target position and, where
            its orientation is asked for, within ``rotation_tolerance`` (rad) of its rotation.
        position_error: the largest ``|p_target - p|`` over the links, metres.
        rotation_error: the largest rotation angle of ``R_target R^T`` over the links whose
            orientation is asked for, radians (0 when none is).
        iterations: the damped steps tried, over every restart.
        links: the links solved for, in the order given.
        floating: each floating joint's ``T_parent_child`` (4, 4) or (N, 4, 4): as given (identity
            when not), or as solved with ``free_base=True``.
        planar: each planar joint's ``(u, v, angle_rad)`` (3,) or (N, 3), likewise.
    """

    q: Array
    success: bool | np.ndarray
    position_error: float | Array
    rotation_error: float | Array
    iterations: int | np.ndarray
    links: tuple[str, ...]
    floating: Mapping[str, Array]
    planar: Mapping[str, Array]

    @classmethod
    def _made(
        cls, q: Array, success: bool, position_error: float, rotation_error: float, iterations: int, links: tuple[str, ...]
    ) -> IKResult:
        """One target's result without free joints, built without the frozen dataclass's
        per-field ``object.__setattr__`` (a single IK call's Python cost; the values are as given)."""
        result = object.__new__(cls)
        result.__dict__.update(
            q=q, success=success, position_error=position_error, rotation_error=rotation_error,
            iterations=iterations, links=links, floating={}, planar={},
        )  # fmt: skip
        return result

    def __repr__(self) -> str:
        if self.q.ndim == 1:
            return (
                f"IKResult(success={self.success}, position_error={self.position_error:.3g} m, "
                f"rotation_error={self.rotation_error:.3g} rad, iterations={self.iterations}, q={self.q!r})"
            )
        return f"IKResult({int(self.success.sum())} of {len(self.q)} targets reached, links={self.links})"  # type: ignore[union-attr]
