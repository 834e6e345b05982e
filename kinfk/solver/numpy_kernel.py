"""The forward-kinematics kernel in NumPy: the compiled kernel's recursion, vectorised over configurations.

kinfk runs it where the compiled kernel (kinfk/solver/_kernel.pyx) was not built, for want of a C
compiler at install time, or when asked (``kernel="numpy"``, KINFK_KERNEL=numpy: see
:mod:`kinfk.solver.choice`). Same
constructor, the same methods (``solve``, ``solve_select``, ``jacobian`` and the lean ones), same rows reported bad; for each link k > 0 in
topological order, over every configuration n of a pass at once:

- A = T[parent[k]] @ C[k]                       (rows 0-2; row 3 is 0 0 0 1)
- phi = scale[k] * q[n, index[k]] + shift[k]   (for every moving link at once, before the loop)
- then by ``kind[k]``: FIXED keeps A; R_X, R_Y, R_Z rotate two columns of A by phi; R_AXIS
  right-multiplies A[:3, :3] by Rodrigues(axis[k], phi); TRANSLATE adds phi * A[:3, :3] @ axis[k]
  to A[:3, 3]; FREE right-multiplies A by the caller's motion free[n, slot[k]].

Every sum is written in the compiled kernel's order, term by term, and cos and sin are its own
(kinfk/solver/trig.py: _kernel_trig.h's computation in NumPy), so the two give the same bits
(unless the compiled kernel was built on libm's, KINFK_TRIG=libm: then within 1 ulp a value). A link
whose phi is NaN or infinite keeps A, as in C; its row is counted bad.

Layout: a pass holds its frames as T[k, i, j, n] (link, row, column, configuration), so each step
works on contiguous runs of configurations; a pass covers at most CHUNK configurations (fewer for
big trees) so that its frames stay in the CPU's cache, and is then transposed into ``out``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from . import trig
from .protocol import Kind

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ..typing import Array


CHUNK = 2048  # configurations per pass, at most
PASS_DOUBLES = 1 << 21  # at most 16 MB of frames per pass: big trees take fewer configurations
_ROTATED = {Kind.R_X: (1, 2), Kind.R_Y: (2, 0), Kind.R_Z: (0, 1)}  # columns (a, b) <- (c a + s b, c b - s a)
COPIED_ROWS = 64  # rows of a pass's frames (4 links) transposed into out at a time
_IDENTITY_ROWS = np.eye(4)[:3, :, None]  # (3, 4, 1): rows 0-2 of the root's frame
_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])[:, None]  # (4, 1): row 3 of every frame


class Step(NamedTuple):
    """Link k's constants, as the loop reads them."""

    parent: int
    kind: Kind
    C: Array  # (4, 4, 1): entry (j, m) broadcast over a pass's configurations
    axis: Array  # (3,)
    moving: int  # row of the pass's phi (for R_X, R_Y, R_Z, R_AXIS and TRANSLATE), else -1
    slot: int  # free-joint motion, for FREE


class Kernel:
    """The constant arrays of one program (kinfk.solver.program.compile_program), and the recursion over them."""

    def __init__(
        self,
        parent: NDArray[np.intp],
        kind: NDArray[np.intc],
        C: Array,
        axis: Array,
        index: NDArray[np.intp],
        scale: Array,
        shift: Array,
        slot: NDArray[np.intp],
        identity: Array,
    ) -> None:
        self.links = len(parent)
        moving = [k for k in range(1, self.links) if kind[k] not in (Kind.FIXED, Kind.FREE)]
        row = {k: i for i, k in enumerate(moving)}
        self.steps = [
            Step(int(parent[k]), Kind(int(kind[k])), C[k][:, :, None], axis[k], row.get(k, -1), int(slot[k]))
            for k in range(1, self.links)
        ]
        # phi = scale * q[column] + shift, one row per moving link, for a whole pass at once
        self.columns, self.scale, self.shift = index[moving], scale[moving, None], shift[moving, None]
        assert (self.columns >= 0).all(), "a moving joint without a q column"
        self.identity = identity  # (F, 4, 4): free-joint motions at identity, for one configuration
        self.per_pass = max(1, min(CHUNK, PASS_DOUBLES // (12 * self.links)))

    def solve(self, q: Array, free: Array, out: Array, threads: int) -> int:
        """Fill ``out`` (N, L, 4, 4) for configurations ``q`` (N, dof) and free-joint motions
        ``free`` (N, F, 4, 4), or (1, F, 4, 4) for one set for every row; ``threads`` is the
        compiled kernel's and ignored. Returns how many rows hold a NaN or infinite joint value
        that reaches a link (those rows' poses are meaningless)."""
        del threads  # NumPy's element-wise loops run on one core
        return self._passes(q, free, out, _write_all)

    def solve_select(self, q: Array, free: Array, select: NDArray[np.intp], out: Array, threads: int) -> int:
        """Fill ``out`` (N, K, 4, 4) with the poses of the links at positions ``select`` (K,) only;
        otherwise as :meth:`solve`."""
        del threads

        def write(frames: Array, rows: Array) -> None:
            rows[:] = frames[select].transpose(3, 0, 1, 2)

        return self._passes(q, free, out, write)

    def jacobian(self, q: Array, free: Array, point: Array, local: bool, J: Array, out: Array, threads: int) -> int:
        """Fill ``J`` (N, 6, dof) with the Jacobian of ``point`` (3,), given in the last link's
        frame (rows v; omega in root axes, or in the link's axes if ``local``), and ``out``
        (N, 1, 4, 4) with the last link's pose; otherwise as :meth:`solve`. The sums are the
        compiled kernel's, in its order."""
        del threads
        done = 0

        def write(frames: Array, rows: Array) -> None:
            nonlocal done
            rows[:, 0] = frames[-1].transpose(2, 0, 1)
            J[done : done + rows.shape[0]] = self._jacobian(frames, point, local, J.shape[2]).transpose(2, 0, 1)
            done += rows.shape[0]

        return self._passes(q, free, out, write)

    def _jacobian(self, frames: Array, point: Array, local: bool, dof: int) -> Array:
        """(6, dof, n) from one pass's frames (L, 4, 4, n), as _kernel.pyx's _jacobian."""
        T = frames[-1]
        p = [T[i, 3] + T[i, 0] * point[0] + T[i, 1] * point[1] + T[i, 2] * point[2] for i in range(3)]
        J = np.zeros((6, dof, frames.shape[-1]))
        for k, (_, kind, _, axis, moving, _) in enumerate(self.steps, start=1):
            if moving < 0:
                continue
            F, c, col = frames[k], self.scale[moving, 0], self.columns[moving]
            if kind in (Kind.R_X, Kind.R_Y, Kind.R_Z):
                a = [c * F[i, kind - Kind.R_X] for i in range(3)]
            else:
                a = [c * (F[i, 0] * axis[0] + F[i, 1] * axis[1] + F[i, 2] * axis[2]) for i in range(3)]
            if kind == Kind.TRANSLATE:
                for i in range(3):
                    J[i, col] += a[i]
                continue
            d = [p[i] - F[i, 3] for i in range(3)]
            J[0, col] += a[1] * d[2] - a[2] * d[1]
            J[1, col] += a[2] * d[0] - a[0] * d[2]
            J[2, col] += a[0] * d[1] - a[1] * d[0]
            for i in range(3):
                J[3 + i, col] += a[i]
        if local:
            R = T[:3, :3]
            for i in (0, 3):
                x, y, z = J[i].copy(), J[i + 1].copy(), J[i + 2].copy()
                J[i], J[i + 1], J[i + 2] = (R[0, j] * x + R[1, j] * y + R[2, j] * z for j in range(3))
        return J

    def pose_lean(self, q: object, dof: int) -> Array | None:
        """The last link's pose (4, 4), a new array, for one lean configuration ``q`` (as for
        :meth:`solve_lean`); otherwise None."""
        if not _lean(q, dof):
            return None
        out = np.empty((1, 1, 4, 4))
        return None if self.solve_select(q[None], self.identity[None], np.array([self.links - 1]), out, 1) else out[0, 0]  # type: ignore[index]

    def jacobian_lean(self, q: object, dof: int, point: Array, local: bool) -> Array | None:
        """The last link's Jacobian (6, dof), a new array, as :meth:`jacobian` computes it, for one
        lean configuration ``q`` (as for :meth:`solve_lean`); otherwise None."""
        if not _lean(q, dof):
            return None
        J, out = np.empty((1, 6, dof)), np.empty((1, 1, 4, 4))
        return None if self.jacobian(q[None], self.identity[None], point, local, J, out, 1) else J[0]  # type: ignore[index]

    def solve_lean(self, q: object, dof: int) -> Array | None:
        """Every link's pose (L, 4, 4), a new array, for one configuration ``q`` when it is a
        C-contiguous float64 ndarray of shape (dof,) of finite values, free joints at identity;
        otherwise None (the caller's general path checks and explains)."""
        if not _lean(q, dof):
            return None
        out = np.empty((self.links, 4, 4))
        return None if self._one(q, out) else out  # type: ignore[arg-type]

    def _one(self, q: Array, out: Array) -> int:
        """One configuration ``q`` (dof,) into ``out`` (L, 4, 4), free joints at identity; returns 1
        when a joint value that reaches a link is NaN or infinite, else 0."""
        return self._passes(q[None, :], self.identity[None], out[None], _write_all)

    def _passes(self, q: Array, free: Array, out: Array, write: Callable[[Array, Array], None]) -> int:
        """Every pass of at most ``per_pass`` rows: its frames, then ``write(frames, rows of out)``."""
        n_rows = out.shape[0]
        shared = free.shape[0] != n_rows
        bad = 0
        for start in range(0, n_rows, self.per_pass):
            stop = min(start + self.per_pass, n_rows)
            frames, bad_rows = self._frames(q[start:stop], free[:1] if shared else free[start:stop])
            write(frames, out[start:stop])
            bad += bad_rows
        return bad

    def _frames(self, q: Array, free: Array) -> tuple[Array, int]:
        """One pass's frames (L, 4, 4, n) and how many of its rows are bad."""
        n = q.shape[0]
        phi = self.scale * q.T[self.columns] + self.shift  # (moving links, n)
        finite = np.isfinite(phi)
        bad = ~finite.all(axis=0)  # the rows where a joint value that reaches a link is NaN or infinite
        if bad.any():
            phi[~finite] = 0.0  # that link's motion is left out, as in C: cos 0 = 1 and sin 0 = 0 keep A exactly
        cos, sin = trig.cos_sin(phi)
        frames = np.empty((self.links, 4, 4, n))
        frames[:, 3] = _LAST_ROW
        T = frames[:, :3]  # rows 0-2, which the steps write
        T[0] = _IDENTITY_ROWS
        scratch = np.empty((3, 4, n))
        for k, (parent, kind, C, axis, moving, slot) in enumerate(self.steps, start=1):
            A = T[k]
            _compose(T[parent], C, A, scratch)
            if kind == Kind.FIXED:
                continue
            if kind == Kind.FREE:
                motion = free[:, slot].transpose(1, 2, 0)  # (4, 4, n), or (4, 4, 1): one motion for every row
                _compose(A.copy(), motion, A, scratch)
                continue
            if kind == Kind.TRANSLATE:
                # A[:3, 3] += phi * (A[:3, 0] a0 + A[:3, 1] a1 + A[:3, 2] a2)
                along = A[:, 0] * axis[0] + A[:, 1] * axis[1] + A[:, 2] * axis[2]
                A[:, 3] += phi[moving] * along
                continue
            c, s = cos[moving], sin[moving]
            if kind in _ROTATED:
                a, b = _ROTATED[kind]
                xa = A[:, a].copy()
                A[:, a] = c * xa + s * A[:, b]
                A[:, b] = c * A[:, b] - s * xa
            else:  # R_AXIS
                _rodrigues(A, axis, c, s)
        return frames, int(np.count_nonzero(bad))


def _lean(q: object, dof: int) -> bool:
    """Whether ``q`` is one C-contiguous float64 configuration of shape (dof,) of finite values."""
    return (
        type(q) is np.ndarray
        and q.dtype == np.float64
        and q.shape == (dof,)
        and q.flags.c_contiguous
        and bool(np.isfinite(q).all())
    )


def _write_all(frames: Array, rows: Array) -> None:
    """rows (n, L, 4, 4) <- a pass's frames (L, 4, 4, n)."""
    _transpose_into(frames.reshape(-1, frames.shape[-1]), rows)


def _transpose_into(rows: Array, out: Array) -> None:
    """out (n, L, 4, 4) <- rows (16 L, n), i.e. out.reshape(n, 16 L) = rows.T, a block of
    COPIED_ROWS rows at a time: one transposed copy of the whole pass strides across memory, blocks
    stay in cache."""
    assert out.flags.c_contiguous, "out must be C-contiguous (as the compiled kernel's is)"
    flat = out.reshape(out.shape[0], -1)  # a view
    for start in range(0, rows.shape[0], COPIED_ROWS):
        flat[:, start : start + COPIED_ROWS] = rows[start : start + COPIED_ROWS].T


def _compose(P: Array, C: Array, out: Array, scratch: Array) -> None:
    """out = rows 0-2 of P @ C for rigid frames: P (3, 4, n) and C (4, 4, n) or (4, 4, 1); the
    compiled kernel's sum, p0 C[0, j] + p1 C[1, j] + p2 C[2, j] (+ p3 for column 3), in its order.
    ``out`` must not be ``P``; ``scratch`` is a (3, 4, n) buffer."""
    np.multiply(P[:, 0:1], C[0], out=out)
    np.multiply(P[:, 1:2], C[1], out=scratch)
    out += scratch
    np.multiply(P[:, 2:3], C[2], out=scratch)
    out += scratch
    out[:, 3] += P[:, 3]


def _rodrigues(A: Array, u: Array, c: Array, s: Array) -> None:
    """A[:3, :3] <- A[:3, :3] @ (c I + s [u]x + (1 - c) u u^T), the entries as the compiled kernel writes them."""
    t = 1.0 - c
    r = (
        (c + t * u[0] * u[0], t * u[0] * u[1] - s * u[2], t * u[0] * u[2] + s * u[1]),
        (t * u[0] * u[1] + s * u[2], c + t * u[1] * u[1], t * u[1] * u[2] - s * u[0]),
        (t * u[0] * u[2] - s * u[1], t * u[1] * u[2] + s * u[0], c + t * u[2] * u[2]),
    )
    d = A[:, :3].copy()
    for j in range(3):
        A[:, j] = d[:, 0] * r[0][j] + d[:, 1] * r[1][j] + d[:, 2] * r[2][j]
