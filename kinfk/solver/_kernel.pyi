"""Types of the compiled kernel (kinfk/solver/_kernel.pyx), for type checkers: the .so has none of its own."""

from typing import Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from .protocol import Kind as Kind  # the .pyx checks its C numbers against Kind's and re-exports it

OPENMP: bool  # whether this build threads large batches (compiled with OpenMP)
LANES: int  # configurations a batch computes at once, one in each lane of a vector
LANES_ISA: str  # the instructions those lanes run on this CPU: AVX2, SSE2 or generic
TRIG: str  # whose cos and sin the kernel calls: kinfk (_kernel_trig.h) or libm (built with KINFK_TRIG=libm)

def cos_sin(x: NDArray[np.float64], c: NDArray[np.float64], s: NDArray[np.float64]) -> None: ...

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
    def pose_lean(self, q: object, dof: int) -> NDArray[np.float64] | None: ...
    def jacobian_lean(self, q: object, dof: int, point: NDArray[np.float64], local: bool) -> NDArray[np.float64] | None: ...
    def solve_lean(self, q: object, dof: int) -> NDArray[np.float64] | None: ...
    def solve_select(
        self, q: NDArray[np.float64], free: NDArray[np.float64], select: NDArray[np.intp], out: NDArray[np.float64], threads: int
    ) -> int: ...
    def jacobian(
        self,
        q: NDArray[np.float64],
        free: NDArray[np.float64],
        point: NDArray[np.float64],
        local: bool,
        J: NDArray[np.float64],
        out: NDArray[np.float64],
        threads: int,
    ) -> int: ...
    def ik(
        self,
        targets: NDArray[np.float64],
        q_start: NDArray[np.float64],
        free: NDArray[np.float64],
        box: NDArray[np.float64],
        position_weight: float,
        orientation_weight: float,
        position_tolerance: float,
        rotation_tolerance: float,
        max_iterations: int,
        restarts: int,
        posture_gain: float,
        constants: tuple[float, ...],
        seed: int,
        q: NDArray[np.float64],
        success: NDArray[np.uint8],
        errors: NDArray[np.float64],
        iterations: NDArray[np.int64],
        threads: int,
    ) -> int: ...

_P = TypeVar("_P")

class LeanPoses(Generic[_P]):
    def __init__(self, kernel: object, dof: int, cls: type[_P], names: tuple[str, ...], index: dict[str, int]) -> None: ...
    def poses(self, q: object) -> _P | None: ...
