"""What an IK call asks for: per link a target pose and how much its position and orientation count.

``robot.ik("tool0", T)`` asks one link to reach ``T``; ``robot.ik({"left": T1, "right":
IKTarget(T2, position_only=True)})`` asks several at once. :func:`tasks` turns either form into
checked :class:`Task` values with every target as an (N, 4, 4) stack of one common N.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgumentError, ConfigurationError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..typing import Array

RIGID_TOLERANCE = 1e-6  # |R^T R - I|: a pose typed or printed to 6-7 digits is still a pose


@dataclass(frozen=True)
class IKTarget:
    """One link's target in :meth:`kinfk.Robot.ik`'s mapping form.

    Attributes:
        pose: ``T_root_link`` wanted, (4, 4), or (N, 4, 4) for a batch.
        position_weight: how much this link's position error (metres) counts in the steps, > 0.
        orientation_weight: how much its rotation error (radians) counts, >= 0 (0: position only).
        position_only: reach the position, whatever the orientation (the same as weight 0).
    """

    pose: ArrayLike
    position_weight: float = 1.0
    orientation_weight: float = 1.0
    position_only: bool = False


@dataclass(frozen=True)
class Task:
    """A checked target: ``Ts`` (N, 4, 4) for ``link``, weights as in :class:`IKTarget`
    (``orientation_weight`` 0 when the orientation is free)."""

    link: str
    Ts: Array
    position_weight: float
    orientation_weight: float


def tasks(
    link: str | Mapping[str, ArrayLike | IKTarget],
    target: ArrayLike | None,
    position_only: bool,
    check_link: Callable[[str], object],
) -> tuple[tuple[Task, ...], int, bool]:
    """The tasks of a call, the batch size N, and whether the call was for one target (no batch).

    Raises:
        UnknownNameError: a link the robot lacks (``check_link`` raises it).
        ConfigurationError: a pose that is not a finite rigid (4, 4) or (N, 4, 4), or batches of
            different N.
        ArgumentError: a weight that is not a finite number >= 0 (> 0 for positions), a mapping
            given with ``target``, or no target at all.
    """
    if isinstance(link, str):
        if target is None:
            raise ArgumentError(f"ik('{link}'): no target pose given; expected a (4, 4) or (N, 4, 4) T_root_link")
        wanted: dict[str, ArrayLike | IKTarget] = {link: target}
    elif isinstance(link, Mapping):
        if target is not None:
            raise ArgumentError(
                "ik({link: pose, ...}, target): give the poses in the mapping or one link and its target, not both"
            )
        if not link:
            raise ArgumentError("ik({}): no link to reach; expected {link: pose, ...}")
        wanted = dict(link)
    else:
        raise ArgumentError(f"ik({type(link).__name__}): expected a link name or a mapping link -> pose")
    found: list[Task] = []
    single = True
    for name, value in wanted.items():
        if not isinstance(name, str):
            raise ArgumentError(f"ik: link {name!r} is not a name")
        check_link(name)
        spec = value if isinstance(value, IKTarget) else IKTarget(value)
        wp = _weight(spec.position_weight, name, "position_weight", positive=True)
        wr = 0.0 if (position_only or spec.position_only) else _weight(spec.orientation_weight, name, "orientation_weight")
        Ts, one = _poses(spec.pose, name)
        single = single and one
        found.append(Task(name, Ts, wp, wr))
    sizes = {task.Ts.shape[0] for task in found if task.Ts.shape[0] != 1}
    if len(sizes) > 1:
        raise ConfigurationError(f"ik: the targets are batches of different sizes {sorted(sizes)}; expected one N for every link")
    n = sizes.pop() if sizes else 1
    return (
        tuple(Task(t.link, np.broadcast_to(t.Ts, (n, 4, 4)), t.position_weight, t.orientation_weight) for t in found),
        n,
        single,
    )


def _weight(value: object, link: str, what: str, positive: bool = False) -> float:
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        number = float("nan")
    if not np.isfinite(number) or number < 0 or (positive and number == 0):
        bound = "> 0" if positive else ">= 0"
        raise ArgumentError(f"ik: '{link}' {what}={value!r}; expected a finite number {bound}")
    return number


def _poses(pose: ArrayLike, link: str) -> tuple[Array, bool]:
    """``pose`` as a C-contiguous (N, 4, 4) float array, and whether it was one (4, 4)."""
    try:
        Ts = np.asarray(pose, dtype=float)
    except (TypeError, ValueError):
        raise ConfigurationError(
            f"ik: the target of '{link}' is not numbers; expected a (4, 4) or (N, 4, 4) T_root_link"
        ) from None
    if Ts.shape[-2:] != (4, 4) or Ts.ndim not in (2, 3) or Ts.size == 0:
        raise ConfigurationError(f"ik: the target of '{link}' has shape {Ts.shape}; expected (4, 4) or (N, 4, 4) T_root_link")
    single = Ts.ndim == 2
    Ts = np.ascontiguousarray(Ts.reshape(-1, 4, 4))
    finite = np.isfinite(Ts).all(axis=(1, 2))
    if not finite.all():
        row = int(np.argmin(finite))
        raise ConfigurationError(f"ik: the target of '{link}' holds NaN or infinite values{_row(row, single)}")
    R = Ts[:, :3, :3]
    off = np.abs(np.swapaxes(R, 1, 2) @ R - np.eye(3)).max(axis=(1, 2))
    bad = (off > RIGID_TOLERANCE) | (np.linalg.det(R) <= 0) | np.any(Ts[:, 3] != [0.0, 0.0, 0.0, 1.0], axis=1)
    if bad.any():
        row = int(np.argmax(bad))
        raise ConfigurationError(
            f"ik: the target of '{link}'{_row(row, single)} is not a rigid transform; expected [R p; 0 0 0 1] with R a rotation (R^T R = I within {RIGID_TOLERANCE:g}, det R = +1)"
        )
    return Ts, single


def _row(row: int, single: bool) -> str:
    return "" if single else f" (target {row})"
