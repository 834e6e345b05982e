"""The restart configurations: counter-based draws, the same for a target whatever its batch.

Restart ``a`` of target ``row`` draws joint ``j`` from ``u = splitmix64(splitmix64(seed) + (row <<
32 | a << 12 | j)) >> 11`` times 2^-53, uniform in [0, 1), scaled to the joint's range. A draw
depends on the seed, the target's row, the attempt and the joint only: not on the other targets,
on the threads, or on the kernel (the compiled loop draws the same numbers), so one target solved
alone and in a batch (at row 0) restarts alike. splitmix64 is Steele, Lea and Flood's
(OOPSLA 2014) finaliser, as java.util.SplittableRandom and xoshiro's seeding use it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ..typing import Array

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
MIX1, MIX2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
MAX_DOF = 1 << 12  # joints a draw can tell apart (the counter's low 12 bits)
MAX_ATTEMPTS = 1 << 20


def splitmix64(x: NDArray[np.uint64]) -> NDArray[np.uint64]:
    """splitmix64's output for state ``x`` (uint64 arithmetic wraps, as in C)."""
    with np.errstate(over="ignore"):
        z = x + GOLDEN
        z = (z ^ (z >> np.uint64(30))) * MIX1
        z = (z ^ (z >> np.uint64(27))) * MIX2
    out: NDArray[np.uint64] = z ^ (z >> np.uint64(31))
    return out


def uniform(seed: int, rows: NDArray[np.intp], attempts: NDArray[np.int64], dof: int) -> Array:
    """(n, dof) draws in [0, 1) for targets ``rows`` at restart ``attempts`` (n,) each."""
    key = splitmix64(np.array([seed], dtype=np.uint64))[0]
    counter = (rows.astype(np.uint64)[:, None] << np.uint64(32)) | (attempts.astype(np.uint64)[:, None] << np.uint64(12))
    counter = counter | np.arange(dof, dtype=np.uint64)[None, :]
    with np.errstate(over="ignore"):
        bits = splitmix64(key + counter)
    u: Array = (bits >> np.uint64(11)).astype(np.float64) * (1.0 / (1 << 53))
    return u
