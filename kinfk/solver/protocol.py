"""What every forward-kinematics kernel implements: the motion kinds and the ``Kernel`` interface.

Two kernels run the same recursion (see :mod:`kinfk.solver`): the compiled one
(kinfk/solver/_kernel.pyx, built by Cython when a C compiler is found at install time) and the
NumPy one (:mod:`kinfk.solver.numpy_kernel`, always there). :class:`Kind` is defined here once; the .pyx switches
on C constants with the same numbers and refuses to load if they differ from these.
"""

from __future__ import annotations

from enum import IntEnum
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray


class Kind(IntEnum):
    """The motion M_k of link k's joint, as the kernels switch on it (kinfk.solver.program maps each Motion to one)."""

    FIXED = 0  # M = I
    R_X = 1  # rotation about a principal axis: two columns of T_parent @ C_k rotate by phi
    R_Y = 2
    R_Z = 3
    R_AXIS = 4  # rotation about any unit axis (Rodrigues)
    TRANSLATE = 5  # prismatic, any axis
    FREE = 6  # floating or planar: M is a motion matrix given by the caller


class Kernel(Protocol):
    """One program's constant arrays, ready to solve (the constructor takes them as
    ``Kernel(parent, kind, C, axis, index, scale, shift, slot, identity)``, see kinfk.solver.program.compile_program)."""

    def solve(self, q: NDArray[np.float64], free: NDArray[np.float64], out: NDArray[np.float64], threads: int) -> int:
        """Fill ``out`` (N, L, 4, 4) from ``q`` (N, dof) and free-joint motions ``free`` (N, F, 4, 4)
        (or (1, F, 4, 4): one set for every row); returns how many rows hold a NaN or infinite
        joint value that reaches a link."""
        ...

    def pose_lean(self, q: object, dof: int) -> NDArray[np.float64] | None:
        """The last link's pose (4, 4), a new array, for one lean configuration ``q`` (as for
        :meth:`solve_lean`); otherwise None."""
        ...

    def jacobian_lean(self, q: object, dof: int, point: NDArray[np.float64], local: bool) -> NDArray[np.float64] | None:
        """The last link's Jacobian (6, dof), a new array, as :meth:`jacobian` computes it, for one
        lean configuration ``q`` (as for :meth:`solve_lean`); otherwise None."""
        ...

    def solve_lean(self, q: object, dof: int) -> NDArray[np.float64] | None:
        """Every link's pose (L, 4, 4), a new array, for one configuration ``q`` when it is a
        C-contiguous float64 ndarray of shape (dof,) of finite values, free joints at identity;
        otherwise None (the caller's general path checks and explains)."""
        ...

    def solve_select(
        self, q: NDArray[np.float64], free: NDArray[np.float64], select: NDArray[np.intp], out: NDArray[np.float64], threads: int
    ) -> int:
        """Fill ``out`` (N, K, 4, 4) with the poses of the links at positions ``select`` (K,) only;
        otherwise as :meth:`solve`."""
        ...

    def jacobian(
        self,
        q: NDArray[np.float64],
        free: NDArray[np.float64],
        point: NDArray[np.float64],
        local: bool,
        J: NDArray[np.float64],
        out: NDArray[np.float64],
        threads: int,
    ) -> int:
        """Fill ``J`` (N, 6, dof) with the Jacobian of ``point`` (3,), given in the last link's
        frame: rows (v; omega) in root axes, or in the link's axes if ``local``; columns in q's
        order; and ``out`` (N, 1, 4, 4) with that link's pose, in one pass; otherwise as :meth:`solve`."""
        ...
