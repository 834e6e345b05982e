"""Types of the compiled kernel (kinfk/_kernel.pyx), for type checkers: the .so has none of its own."""

from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

class Kind(IntEnum):
    """The kernel's motion kinds (``cpdef enum Kind`` in _kernel.pyx, same names and values)."""

    FIXED = 0
    R_X = 1
    R_Y = 2
    R_Z = 3
    R_AXIS = 4
    TRANSLATE = 5
    FREE = 6

class Kernel:
    def __init__(
        self,
        parent: NDArray[np.intp],
        kind: NDArray[np.intc],
        C: NDArray[np.float64],
        axis: NDArray[np.float64],
        index: NDArray[np.intp],
        scale: NDArray[np.float64],
        shift: NDArray[np.float64],
        slot: NDArray[np.intp],
        identity: NDArray[np.float64],
    ) -> None: ...
    def solve(self, q: NDArray[np.float64], free: NDArray[np.float64], out: NDArray[np.float64], threads: int) -> int: ...
    def solve_one(self, q: NDArray[np.float64], out: NDArray[np.float64]) -> int: ...
