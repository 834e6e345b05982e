"""The types kinfk's Python API takes and returns, for annotating code that calls it.

    from kinfk.typing import Array, Configuration

    def tip(robot: kinfk.Robot, q: Configuration) -> Array:
        return robot.fk(q)["tool0"]

``Array`` is a float64 NumPy array: a transform (4, 4), a batch of them (N, 4, 4), a point, q. A
``Configuration`` is what :meth:`kinfk.Robot.fk` and the methods beside it take as ``q``: an array of
shape (dof,) or (N, dof) in the order of ``robot.joint_names``, or a mapping joint name -> value(s).
``FreeValues`` are their ``floating=`` and ``planar=`` values, by joint name.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Array", "ArrayLike", "Configuration", "FreeValues"]

Array: TypeAlias = NDArray[np.float64]
Configuration: TypeAlias = ArrayLike | Mapping[str, ArrayLike]
FreeValues: TypeAlias = Mapping[str, ArrayLike] | None
