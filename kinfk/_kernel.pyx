# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""The compiled forward-kinematics kernel: T_root_child = T_root_parent @ C_k @ M_k(phi_k), in C.

Called by :func:`kinfk.fk.run` with the flat, read-only arrays of a :class:`kinfk.fk.Program`.
For each configuration n and each link k > 0 in topological order:

- A = T[parent[k]] @ C[k]                       (C[k] is the constant offset C_i; last rows are 0 0 0 1)
- phi = scale[k] * q[n, index[k]] + shift[k]     (mimic multiplier/offset and axis sign folded in)
- then, by ``kind[k]`` (a :class:`kinfk._kernel_api.Kind`):

  - ``FIXED``: T[k] = A
  - ``R_X``, ``R_Y``, ``R_Z``: two columns of A rotate by phi (the lecture's eqs. 17-19)
  - ``R_AXIS``: A[:3, :3] @ Rodrigues(axis[k], phi)
  - ``TRANSLATE`` (prismatic, any axis): A[:3, 3] += phi * A[:3, :3] @ axis[k]
  - ``FREE`` (floating or planar): A @ free[n, slot[k]] (a motion matrix given by the caller)

Configurations are independent, so the loop over n runs in parallel threads for large batches
(or, asked for one thread, as a plain loop that never enters OpenMP).
Each 4 x 4 is addressed through a pointer to its first element (row-major, 16 doubles).
"""

from cython.parallel cimport prange, threadid
from libc.math cimport isfinite
from libc.string cimport memcpy, memset

import numpy as np
cimport numpy as cnp

from ._kernel_api import Kind
from .poses import Poses

cnp.import_array()


cdef enum:
    # The motion kinds of the switch below: kinfk._kernel_api.Kind's numbers (defined there, for
    # both kernels) as plain C int constants, as fast as literals; checked against Kind on import.
    FIXED = 0
    R_X = 1
    R_Y = 2
    R_Z = 3
    R_AXIS = 4
    TRANSLATE = 5
    FREE = 6


_C_KINDS = {"FIXED": FIXED, "R_X": R_X, "R_Y": R_Y, "R_Z": R_Z, "R_AXIS": R_AXIS, "TRANSLATE": TRANSLATE, "FREE": FREE}
if _C_KINDS != {name: int(kind) for name, kind in Kind.__members__.items()}:
    raise ImportError(f"kinfk._kernel was built with motion kinds {_C_KINDS}, not kinfk._kernel_api.Kind's: rebuild it")


cdef extern from "_kernel.h":
    int KINFK_OPENMP
    int KINFK_VECTOR_TRIG
    void kinfk_cos_sin(const double* x, double* c, double* s, Py_ssize_t n) noexcept nogil
    # the 4 x 4 arithmetic (row-major, 16 doubles, rigid: row 3 is 0 0 0 1), see _kernel.h
    void _compose "kinfk_compose"(const double* P, const double* Ck, double* T) noexcept nogil
    void _rotate "kinfk_rotate"(double* T, int a, int b, double c, double s) noexcept nogil
    void _rodrigues "kinfk_rodrigues"(double* T, const double* u, double c, double s) noexcept nogil
    void _times "kinfk_times"(double* T, const double* M) noexcept nogil

OPENMP = bool(KINFK_OPENMP)  # whether this build threads large batches (compiled with OpenMP)
VECTOR_TRIG = bool(KINFK_VECTOR_TRIG)  # whether sin and cos come from libmvec, two at a time


cdef struct Program:
    # the constant arrays of kinfk.fk.Program, as pointers (C and axis row-major: 16 and 3 per link),
    # and the moving links (R_X, R_Y, R_Z, R_AXIS, TRANSLATE): ``row[k]`` is link k's row in the
    # angle scratch (-1: not moving); ``moving`` rows, padded to an even count, of link ``mlink[m]``.
    Py_ssize_t links
    const Py_ssize_t* parent
    const int* kind
    const double* C
    const double* axis
    const Py_ssize_t* index
    const double* scale
    const double* shift
    const Py_ssize_t* slot
    const Py_ssize_t* row
    const Py_ssize_t* mlink
    Py_ssize_t moving


cdef inline Py_ssize_t _angles(const Program* p, const double* q, double* trig) noexcept nogil:
    # trig <- [phi | cos phi | sin phi], ``moving`` values each, phi = scale q[index] + shift of each
    # moving link (padding rows: 0); a NaN or infinite phi is kept in phi, its cos and sin taken of
    # 0. Returns 1 when one is NaN or infinite.
    cdef Py_ssize_t m, k, M = p.moving, bad = 0
    cdef double* x = trig + 3 * M  # the angles handed to cos and sin
    for m in range(M):
        k = p.mlink[m]
        trig[m] = p.scale[k] * q[p.index[k]] + p.shift[k] if k else 0.0
        if isfinite(trig[m]):
            x[m] = trig[m]
        else:
            x[m] = 0.0
            bad = 1
    kinfk_cos_sin(x, trig + M, trig + 2 * M, M)
    return bad


cdef inline Py_ssize_t _solve_one(const Program* p, const double* q, const double* free, double* trig, double* out) noexcept nogil:
    # One configuration: out (L x 16 doubles) from q (dof) and free (F x 16), through the angle
    # scratch ``trig`` (4 x moving doubles); returns 1 when a joint value reaching a link is NaN or infinite.
    cdef Py_ssize_t k, i, m, M = p.moving
    cdef double phi, c, s
    cdef double* T
    cdef int motion
    cdef Py_ssize_t bad = _angles(p, q, trig)
    for i in range(16):
        out[i] = 1.0 if i % 5 == 0 else 0.0
    for k in range(1, p.links):
        T = out + 16 * k
        _compose(out + 16 * p.parent[k], p.C + 16 * k, T)
        motion = p.kind[k]
        if motion == FIXED:
            continue
        if motion == FREE:
            _times(T, free + 16 * p.slot[k])
            continue
        m = p.row[k]
        phi = trig[m]
        if not isfinite(phi):
            continue  # that link's motion is left out; the row is reported bad
        c = trig[M + m]
        s = trig[2 * M + m]
        if motion == TRANSLATE:
            for i in range(3):
                T[4 * i + 3] = T[4 * i + 3] + phi * (T[4 * i] * p.axis[3 * k] + T[4 * i + 1] * p.axis[3 * k + 1] + T[4 * i + 2] * p.axis[3 * k + 2])
        elif motion == R_X:
            _rotate(T, 1, 2, c, s)
        elif motion == R_Y:
            _rotate(T, 2, 0, c, s)
        elif motion == R_Z:
            _rotate(T, 0, 1, c, s)
        else:  # R_AXIS
            _rodrigues(T, p.axis + 3 * k, c, s)
    return bad


cdef inline void _jacobian(const Program* p, const double* frames, const double* point, int local, Py_ssize_t dof, double* J) noexcept nogil:
    # J (6 x dof, row-major: v; omega) of the point ``point`` (link frame) of the last link, from
    # every frame of one configuration: a joint moving link k adds scale[k] times its world axis
    # a_k to its q column, [a_k x (p - o_k); a_k] for a rotation, [a_k; 0] for a translation, o_k
    # the origin of T[k]; a_k = T[k][:3, :3] @ axis (a principal rotation: the column of its axis,
    # the sign of a negative axis being in scale). ``local`` re-expresses rows in the link's axes.
    cdef const double* T = frames + 16 * (p.links - 1)
    cdef double px, py, pz, ax, ay, az, dx, dy, dz, c
    cdef const double* F
    cdef const double* u
    cdef Py_ssize_t k, col, i
    cdef int motion
    px = T[3] + T[0] * point[0] + T[1] * point[1] + T[2] * point[2]
    py = T[7] + T[4] * point[0] + T[5] * point[1] + T[6] * point[2]
    pz = T[11] + T[8] * point[0] + T[9] * point[1] + T[10] * point[2]
    memset(J, 0, 6 * dof * sizeof(double))
    for k in range(1, p.links):
        motion = p.kind[k]
        if motion == FIXED or motion == FREE:
            continue
        F = frames + 16 * k
        c = p.scale[k]
        if motion == R_X or motion == R_Y or motion == R_Z:
            i = motion - R_X
            ax = c * F[i]
            ay = c * F[4 + i]
            az = c * F[8 + i]
        else:
            u = p.axis + 3 * k
            ax = c * (F[0] * u[0] + F[1] * u[1] + F[2] * u[2])
            ay = c * (F[4] * u[0] + F[5] * u[1] + F[6] * u[2])
            az = c * (F[8] * u[0] + F[9] * u[1] + F[10] * u[2])
        col = p.index[k]
        if motion == TRANSLATE:
            J[col] += ax
            J[dof + col] += ay
            J[2 * dof + col] += az
            continue
        dx = px - F[3]
        dy = py - F[7]
        dz = pz - F[11]
        J[col] += ay * dz - az * dy
        J[dof + col] += az * dx - ax * dz
        J[2 * dof + col] += ax * dy - ay * dx
        J[3 * dof + col] += ax
        J[4 * dof + col] += ay
        J[5 * dof + col] += az
    if local:
        for col in range(dof):
            for i in range(0, 6, 3):
                ax = J[i * dof + col]
                ay = J[(i + 1) * dof + col]
                az = J[(i + 2) * dof + col]
                J[i * dof + col] = T[0] * ax + T[4] * ay + T[8] * az  # R^T @ (ax, ay, az)
                J[(i + 1) * dof + col] = T[1] * ax + T[5] * ay + T[9] * az
                J[(i + 2) * dof + col] = T[2] * ax + T[6] * ay + T[10] * az


cdef inline Py_ssize_t _solve_into(
    const Program* p, const double* q, const double* free, double* scratch, const Py_ssize_t* select,
    Py_ssize_t count, double* out, const double* point, int local, Py_ssize_t dof, double* J,
) noexcept nogil:
    # One configuration's frames into ``scratch`` (L x 16, then the angles), then ``count`` of them
    # (positions ``select``) into ``out`` and, where J is not NULL, the last link's Jacobian.
    cdef Py_ssize_t bad = _solve_one(p, q, free, scratch + 16 * p.links, scratch), i
    for i in range(count):
        memcpy(out + 16 * i, scratch + 16 * select[i], 16 * sizeof(double))
    if J != NULL:
        _jacobian(p, scratch, point, local, dof, J)
    return bad


cdef class Kernel:
    """The constant arrays of one program, held as typed views so a call converts only its inputs."""

    cdef const Py_ssize_t[::1] parent
    cdef const int[::1] kind
    cdef const double[:, :, ::1] C
    cdef const double[:, ::1] axis
    cdef const Py_ssize_t[::1] index
    cdef const double[::1] scale
    cdef const double[::1] shift
    cdef const Py_ssize_t[::1] slot
    cdef const double[:, :, ::1] identity  # free-joint motions at identity, for solve_one
    cdef Py_ssize_t[::1] row, mlink  # see Program
    cdef double[::1] trig  # solve_one's angle scratch (it holds the GIL: one call at a time)

    def __init__(self, parent, kind, C, axis, index, scale, shift, slot, identity):
        self.parent = parent
        self.kind = kind
        self.C = C
        self.axis = axis
        self.index = index
        self.scale = scale
        self.shift = shift
        self.slot = slot
        self.identity = identity
        moving = [k for k in range(1, len(kind)) if kind[k] not in (FIXED, FREE)]
        self.mlink = np.array(moving + [0] * (len(moving) % 2) or [0, 0], dtype=np.intp)  # padded to even
        row = np.full(len(kind), -1, dtype=np.intp)
        row[moving] = np.arange(len(moving))
        self.row = row
        self.trig = np.empty(4 * self.mlink.shape[0])

    cdef Program _program(self) noexcept:
        cdef Program p
        p.links = self.parent.shape[0]
        p.parent = &self.parent[0]
        p.kind = &self.kind[0]
        p.C = &self.C[0, 0, 0]
        p.axis = &self.axis[0, 0]
        p.index = &self.index[0]
        p.scale = &self.scale[0]
        p.shift = &self.shift[0]
        p.slot = &self.slot[0]
        p.row = &self.row[0]
        p.mlink = &self.mlink[0]
        p.moving = self.mlink.shape[0]
        return p

    def solve(self, const double[:, ::1] q, const double[:, :, :, ::1] free, double[:, :, :, ::1] out, int threads):
        """Fill ``out`` (N, L, 4, 4) for configurations ``q`` (N, dof) and free-joint motions
        ``free`` (N, F, 4, 4) on ``threads`` OpenMP threads (1: without OpenMP); returns how many
        rows hold a NaN or infinite joint value that reaches a link (those rows' poses are meaningless)."""
        cdef Program p = self._program()
        cdef Py_ssize_t N = out.shape[0], n, dof = q.shape[1], width = 4 * p.moving
        cdef Py_ssize_t bad = 0
        if N == 0:
            return 0
        cdef const double* q0 = &q[0, 0] if dof else NULL
        cdef const double* f0 = &free[0, 0, 0, 0]
        cdef Py_ssize_t fstride = 16 * free.shape[1] if free.shape[0] == N else 0  # one set for all rows
        cdef double[:, ::1] scratch = np.empty((max(threads, 1), width))
        cdef double* s0 = &scratch[0, 0]
        if threads > 1:
            for n in prange(N, nogil=True, schedule="static", num_threads=threads):
                bad += _solve_one(&p, q0 + n * dof, f0 + n * fstride, s0 + threadid() * width, &out[n, 0, 0, 0])
        else:
            # A plain loop, no OpenMP call at all: the path for a process forked after a threaded
            # batch, where GNU OpenMP's thread pool is a copy whose threads do not exist (fk.py).
            # Each row is the same _solve_one as in the threaded loop, so the values are identical.
            with nogil:
                for n in range(N):
                    bad += _solve_one(&p, q0 + n * dof, f0 + n * fstride, s0, &out[n, 0, 0, 0])
        return bad

    def solve_one(self, const double[::1] q, double[:, :, ::1] out):
        """One configuration ``q`` (dof,) into ``out`` (L, 4, 4), free joints at identity; returns 1
        when a joint value that reaches a link is NaN or infinite, else 0."""
        cdef Program p = self._program()
        cdef const double* q0 = &q[0] if q.shape[0] else NULL
        return _solve_one(&p, q0, &self.identity[0, 0, 0], &self.trig[0], &out[0, 0, 0])

    def solve_lean(self, object q, Py_ssize_t dof, object names, object index):
        """Every link's pose, as ``Poses(array (L, 4, 4), names, index)``, for one configuration
        ``q`` when it is a C-contiguous float64 ndarray of shape (dof,) whose values reaching a
        link are finite, free joints at identity; otherwise None (the caller's general path checks
        and explains). The single-configuration call kept lean: checks, allocation and the
        result built in C."""
        if type(q) is not np.ndarray:
            return None
        cdef cnp.ndarray a = <cnp.ndarray> q
        if cnp.PyArray_TYPE(a) != cnp.NPY_DOUBLE or cnp.PyArray_NDIM(a) != 1 or cnp.PyArray_DIMS(a)[0] != dof or not cnp.PyArray_IS_C_CONTIGUOUS(a):
            return None
        cdef cnp.npy_intp dims[3]
        dims[0] = self.parent.shape[0]
        dims[1] = 4
        dims[2] = 4
        cdef cnp.ndarray out = cnp.PyArray_EMPTY(3, dims, cnp.NPY_DOUBLE, 0)
        cdef Program p = self._program()
        if _solve_one(&p, <const double*> cnp.PyArray_DATA(a), &self.identity[0, 0, 0], &self.trig[0], <double*> cnp.PyArray_DATA(out)):
            return None
        result = Poses.__new__(Poses)
        result.array = out
        result.names = names
        result._index = index
        return result

    def solve_select(
        self, const double[:, ::1] q, const double[:, :, :, ::1] free, const Py_ssize_t[::1] select,
        double[:, :, :, ::1] out, int threads,
    ):
        """Fill ``out`` (N, K, 4, 4) with the poses of the K links at positions ``select`` only
        (the other frames stay in a per-thread scratch: a one-link batch writes 128 bytes a
        configuration, not 128 per link of its path); otherwise as :meth:`solve`."""
        assert select.shape[0] == out.shape[1]
        return self._batch(q, free, &select[0] if select.shape[0] else NULL, out, NULL, 0, NULL, threads)

    def jacobian(
        self, const double[:, ::1] q, const double[:, :, :, ::1] free, const double[::1] point, bint local,
        double[:, :, ::1] J, double[:, :, :, ::1] out, int threads,
    ):
        """Fill ``J`` (N, 6, dof) with the Jacobian of ``point`` (3,), given in the last link's
        frame (rows v; omega, in root axes, or in the link's axes if ``local``), and ``out``
        (N, 1, 4, 4) with the last link's pose, in one pass; otherwise as :meth:`solve`."""
        cdef Py_ssize_t last = self.parent.shape[0] - 1
        assert J.shape[0] == out.shape[0] and J.shape[1] == 6 and J.shape[2] == q.shape[1] and out.shape[1] == 1
        cdef double* J0 = &J[0, 0, 0] if J.shape[0] and J.shape[2] else NULL
        return self._batch(q, free, &last, out, &point[0], local, J0, threads)

    cdef Py_ssize_t _batch(
        self, const double[:, ::1] q, const double[:, :, :, ::1] free, const Py_ssize_t* select,
        double[:, :, :, ::1] out, const double* point, int local, double* J, int threads,
    ) except -1:
        # Each configuration's frames go to the scratch row of the thread computing it
        # (threadid()); ``out`` gets the selected ones, J (6 x dof a configuration) the Jacobian.
        cdef Program p = self._program()
        cdef Py_ssize_t N = out.shape[0], n, dof = q.shape[1], count = out.shape[1]
        cdef Py_ssize_t bad = 0, jstride = 6 * dof, width = 16 * p.links + 4 * p.moving
        if N == 0:
            return 0
        cdef const double* q0 = &q[0, 0] if dof else NULL
        cdef const double* f0 = &free[0, 0, 0, 0]
        cdef Py_ssize_t fstride = 16 * free.shape[1] if free.shape[0] == N else 0
        cdef double[:, ::1] scratch = np.empty((max(threads, 1), width))
        cdef double* s0 = &scratch[0, 0]
        cdef double* o0 = &out[0, 0, 0, 0]
        if threads > 1:
            for n in prange(N, nogil=True, schedule="static", num_threads=threads):
                bad += _solve_into(
                    &p, q0 + n * dof, f0 + n * fstride, s0 + threadid() * width, select, count,
                    o0 + n * 16 * count, point, local, dof, J + n * jstride if J != NULL else NULL,
                )
        else:
            with nogil:  # no OpenMP call at all, as in solve
                for n in range(N):
                    bad += _solve_into(
                        &p, q0 + n * dof, f0 + n * fstride, s0, select, count,
                        o0 + n * 16 * count, point, local, dof, J + n * jstride if J != NULL else NULL,
                    )
        return bad
