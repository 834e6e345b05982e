# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""The compiled forward-kinematics kernel: T_root_child = T_root_parent @ C_k @ M_k(phi_k), in C.

Called by :mod:`kinfk.solver.run` with the flat, read-only arrays of a
:class:`kinfk.solver.program.Program`. For each configuration n and each link k > 0 in
topological order (kinfk/solver/_kernel_solve.h):

- A = T[parent[k]] @ C[k]                       (C[k] is the constant offset C_i; last rows are 0 0 0 1)
- phi = scale[k] * q[n, index[k]] + shift[k]     (mimic multiplier/offset and axis sign folded in)
- then, by ``kind[k]`` (a :class:`kinfk.solver.protocol.Kind`):

  - ``FIXED``: T[k] = A
  - ``R_X``, ``R_Y``, ``R_Z``: two columns of A rotate by phi (the lecture's eqs. 17-19)
  - ``R_AXIS``: A[:3, :3] @ Rodrigues(axis[k], phi)
  - ``TRANSLATE`` (prismatic, any axis): A[:3, 3] += phi * A[:3, :3] @ axis[k]
  - ``FREE`` (floating or planar): A @ free[n, slot[k]] (a motion matrix given by the caller)

and, for a Jacobian, each moving joint's column from its world axis and origin. A batch computes
LANES configurations at once, one in each lane of a vector (the same operations, in the same
order, as one configuration alone: the values do not depend on the batch), and runs its blocks
in parallel threads when large (or, asked for one thread, as a plain loop that never enters
OpenMP). Each 4 x 4 is row-major, 16 doubles.
"""

from cpython.object cimport PyTypeObject
from cpython.ref cimport PyObject
from cython.parallel cimport prange, threadid
from libc.math cimport isfinite, sqrt
from libc.stdint cimport uint64_t
from libc.string cimport memcpy

import numpy as np
cimport numpy as cnp

from .protocol import Kind

cnp.import_array()


_C_KINDS = {"FIXED": KINFK_FIXED, "R_X": KINFK_R_X, "R_Y": KINFK_R_Y, "R_Z": KINFK_R_Z, "R_AXIS": KINFK_R_AXIS,
            "TRANSLATE": KINFK_TRANSLATE, "FREE": KINFK_FREE}  # fmt: skip
if _C_KINDS != {name: int(kind) for name, kind in Kind.__members__.items()}:
    raise ImportError(f"kinfk._kernel was built with motion kinds {_C_KINDS}, not kinfk.solver.protocol.Kind's: rebuild it")
OPENMP = bool(KINFK_OPENMP)  # whether this build threads large batches (compiled with OpenMP)
LANES = KINFK_LANES
LANES_ISA = kinfk_lanes_isa().decode()
TRIG = kinfk_trig_name().decode()


def cos_sin(const double[::1] x, double[::1] c, double[::1] s):
    """c, s <- cos x, sin x (x, c and s of one length): the kernel's own cos and sin, for the tests."""
    assert c.shape[0] == x.shape[0] and s.shape[0] == x.shape[0]
    if x.shape[0]:
        kinfk_cos_sin(&x[0], &c[0], &s[0], x.shape[0])


cdef inline Py_ssize_t _bits(int bits, Py_ssize_t live) noexcept nogil:
    # how many of the first ``live`` bits are set
    cdef Py_ssize_t n = 0, w
    for w in range(live):
        n += (bits >> w) & 1
    return n


cdef inline void _ik_target(
    const Program* p, const IKSettings* s, Py_ssize_t n, Py_ssize_t dof, const double* targets, Py_ssize_t tstride,
    const double* q_start, Py_ssize_t qstride, const double* f, Py_ssize_t fstride, const double* box, double* q,
    unsigned char* success, double* errors, long long* iterations, double* scratch,
) noexcept nogil:
    # target n of an IK batch: its inputs (a stride 0 repeats row 0) and its outputs in row n
    cdef IKTarget t
    t.target = targets + n * tstride
    t.q_start = q_start + n * qstride
    t.posture = t.q_start
    t.f = f + n * fstride
    t.row = <uint64_t> n
    t.q = q + n * dof
    kinfk_ik_solve(p, s, &t, dof, box, box + dof, box + 2 * dof, box + 3 * dof, box + 4 * dof, scratch)
    success[n] = t.success
    errors[2 * n] = t.p_err
    errors[2 * n + 1] = t.r_err
    iterations[n] = t.iterations


cdef class Kernel:
    """The constant arrays of one program, held as typed views so a call converts only its inputs."""

    POSE_OPTIONAL = True  # jacobian() takes out=None (the pose not kept); run.run_jacobian asks

    cdef const Py_ssize_t[::1] parent
    cdef const int[::1] kind
    cdef const double[:, :, ::1] C
    cdef const double[:, ::1] axis
    cdef const Py_ssize_t[::1] index
    cdef const double[::1] scale
    cdef const double[::1] shift
    cdef const Py_ssize_t[::1] slot
    cdef const double[:, :, ::1] identity  # free-joint motions at identity, for one configuration
    cdef Py_ssize_t[::1] row, mlink  # see Program
    cdef double[::1] trig  # the angle scratch of one configuration (those calls hold the GIL: one at a time)
    cdef double[::1] frames  # the frames of one configuration, for pose_lean and jacobian_lean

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
        moving = [k for k in range(1, len(kind)) if kind[k] not in (KINFK_FIXED, KINFK_FREE)]
        self.mlink = np.array(moving or [0], dtype=np.intp)  # a row of link 0 (angle 0) when none moves
        row = np.full(len(kind), -1, dtype=np.intp)
        row[moving] = np.arange(len(moving))
        self.row = row
        self.trig = np.empty(4 * self.mlink.shape[0])
        self.frames = np.empty(16 * len(parent))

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

    cdef int _one(self, const double* q, double* out, const double* point, int local, double* J, Py_ssize_t dof) noexcept:
        # One configuration, free joints at identity: every frame into ``out`` (L x 16) and, where
        # J is not NULL, the last link's Jacobian into J (6 x dof); 1 when q is not finite where read.
        cdef Program p = self._program()
        return kinfk_solve1(&p, q, dof, &self.identity[0, 0, 0], 0, 1, &self.trig[0], out, NULL, 0, out, 0, point, local, J, J)

    def solve(self, const double[:, ::1] q, const double[:, :, :, ::1] free, double[:, :, :, ::1] out, int threads):
        """Fill ``out`` (N, L, 4, 4) for configurations ``q`` (N, dof) and free-joint motions
        ``free`` (N, F, 4, 4), or (1, F, 4, 4) for one set for every row, on ``threads`` OpenMP
        threads (1: without OpenMP); returns how many rows hold a NaN or infinite joint value that
        reaches a link (those rows' poses are meaningless)."""
        return self._batch(q, free, NULL, &out[0, 0, 0, 0] if out.shape[0] else NULL, out.shape[0], out.shape[1], NULL, 0, NULL, threads)

    cdef const double* _lean(self, object q, Py_ssize_t dof) noexcept:
        # q's data when it is a C-contiguous float64 ndarray of shape (dof,) of finite values, else
        # NULL (the caller's general path then checks and explains)
        if type(q) is not np.ndarray:
            return NULL
        cdef cnp.ndarray a = <cnp.ndarray> q
        if cnp.PyArray_TYPE(a) != cnp.NPY_DOUBLE or cnp.PyArray_NDIM(a) != 1 or cnp.PyArray_DIMS(a)[0] != dof or not cnp.PyArray_IS_C_CONTIGUOUS(a):
            return NULL
        cdef const double* q0 = <const double*> cnp.PyArray_DATA(a)
        cdef Py_ssize_t i
        for i in range(dof):  # every value, read by this program or not, as the general path checks
            if not isfinite(q0[i]):
                return NULL
        return q0 if dof else <const double*> &self.trig[0]

    def pose_lean(self, object q, Py_ssize_t dof):
        """The last link's pose (4, 4), a new array, for one lean configuration ``q`` (as for
        :meth:`solve_lean`); otherwise None."""
        cdef const double* q0 = self._lean(q, dof)
        if q0 == NULL:
            return None
        cdef cnp.npy_intp dims[2]
        dims[0] = 4
        dims[1] = 4
        cdef cnp.ndarray out = cnp.PyArray_EMPTY(2, dims, cnp.NPY_DOUBLE, 0)
        if self._one(q0, &self.frames[0], NULL, 0, NULL, dof):
            return None
        memcpy(cnp.PyArray_DATA(out), &self.frames[16 * (self.parent.shape[0] - 1)], 16 * sizeof(double))
        return out

    def jacobian_lean(self, object q, Py_ssize_t dof, cnp.ndarray point, bint local):
        """The last link's Jacobian (6, dof), a new array, as :meth:`jacobian` computes it, for one
        lean configuration ``q`` (as for :meth:`solve_lean`) and ``point`` a C-contiguous float64
        (3,) ndarray; otherwise None. ``point`` is read through its pointer, not a typed view:
        acquiring a view costs more than the rest of a short chain's call."""
        cdef const double* q0 = self._lean(q, dof)
        if q0 == NULL or cnp.PyArray_TYPE(point) != cnp.NPY_DOUBLE or cnp.PyArray_NDIM(point) != 1:
            return None
        if cnp.PyArray_DIMS(point)[0] != 3 or not cnp.PyArray_IS_C_CONTIGUOUS(point):
            return None
        cdef cnp.npy_intp dims[2]
        dims[0] = 6
        dims[1] = dof
        cdef cnp.ndarray J = cnp.PyArray_EMPTY(2, dims, cnp.NPY_DOUBLE, 0)
        if self._one(q0, &self.frames[0], <const double*> cnp.PyArray_DATA(point), local, <double*> cnp.PyArray_DATA(J) if dof else NULL, dof):
            return None
        return J

    def solve_lean(self, object q, Py_ssize_t dof):
        """Every link's pose (L, 4, 4), a new array, for one configuration ``q`` when it is a
        C-contiguous float64 ndarray of shape (dof,) of finite values, free joints at identity;
        otherwise None (the caller's general path checks and explains). The single-configuration
        call kept lean: checks and allocation in C."""
        return self._solve_lean(q, dof)

    cdef object _solve_lean(self, object q, Py_ssize_t dof):
        # solve_lean, callable from C without a Python call (LeanPoses)
        cdef const double* q0 = self._lean(q, dof)
        if q0 == NULL:
            return None
        cdef cnp.npy_intp dims[3]
        dims[0] = self.parent.shape[0]
        dims[1] = 4
        dims[2] = 4
        cdef cnp.ndarray out = cnp.PyArray_EMPTY(3, dims, cnp.NPY_DOUBLE, 0)
        if self._one(q0, <double*> cnp.PyArray_DATA(out), NULL, 0, NULL, dof):
            return None
        return out

    def solve_select(
        self, const double[:, ::1] q, const double[:, :, :, ::1] free, const Py_ssize_t[::1] select,
        double[:, :, :, ::1] out, int threads,
    ):
        """Fill ``out`` (N, K, 4, 4) with the poses of the K links at positions ``select`` only
        (the other frames stay in the kernel's scratch: a one-link batch writes 128 bytes a
        configuration, not 128 per link of its path); otherwise as :meth:`solve`."""
        assert select.shape[0] == out.shape[1] and select.shape[0] > 0
        return self._batch(q, free, &select[0], &out[0, 0, 0, 0] if out.shape[0] else NULL, out.shape[0], out.shape[1], NULL, 0, NULL, threads)

    def jacobian(
        self, const double[:, ::1] q, const double[:, :, :, ::1] free, const double[::1] point, bint local,
        double[:, :, ::1] J, double[:, :, :, ::1] out, int threads,
    ):
        """Fill ``J`` (N, 6, dof) with the Jacobian of ``point`` (3,), given in the last link's
        frame (rows v; omega, in root axes, or in the link's axes if ``local``), and ``out``
        (N, 1, 4, 4) with the last link's pose, in one pass; otherwise as :meth:`solve`. ``out``
        None: the pose is not kept (each thread writes it in its scratch), so a Jacobian alone
        allocates nothing the size of the batch."""
        assert J.shape[1] == 6 and J.shape[2] == q.shape[1] and (out is None or (J.shape[0] == out.shape[0] and out.shape[1] == 1))
        cdef Py_ssize_t last = self.parent.shape[0] - 1
        cdef double* o0 = &out[0, 0, 0, 0] if out is not None and out.shape[0] else NULL
        return self._batch(q, free, &last, o0, J.shape[0], 1, &point[0], local, &J[0, 0, 0] if J.shape[0] and J.shape[2] else NULL, threads)

    def ik(
        self, const double[:, :, ::1] targets, const double[:, ::1] q_start, const double[:, :, :, ::1] free,
        const double[:, ::1] box, double position_weight, double orientation_weight, double position_tolerance,
        double rotation_tolerance, long long max_iterations, long long restarts, double posture_gain, tuple constants,
        uint64_t seed, double[:, ::1] q, unsigned char[::1] success, double[:, ::1] errors, long long[::1] iterations,
        int threads,
    ):
        """IK for the last link's origin (root axes), kinfk/ik/levenberg.py's loop for one task, a
        target at a time: ``targets`` (N or 1, 4, 4), seeds ``q_start`` (N or 1, dof), also the
        posture, within ``box`` (5, dof: lower, upper, the restart draws' low and high, and 1 where
        a restart draws the joint anew, 0 where it restarts at the seed);
        ``constants`` levenberg.py's (LAMBDA_START, LAMBDA_LEAST, LAMBDA_STALLED, SHRINK, GROW,
        AT_BOUND, PROGRESS, EXTENDED_LIMIT); restarts drawn from ``seed`` as kinfk/ik/draws.py. Fills ``q`` (N, dof) with the
        best configuration met, ``success`` (N,), ``errors`` (N, 2: position m, rotation rad) and
        ``iterations`` (N,); over ``threads`` OpenMP threads, a target to a thread at a time (1: a
        plain loop); the values do not depend on the threads. Returns 0, or k > 0 when seed row
        k - 1 is not within the box (NaN included): then nothing is solved."""
        cdef Py_ssize_t N = q.shape[0], dof = q.shape[1], n
        assert dof > 0 and box.shape[0] == 5 and box.shape[1] == dof and q_start.shape[1] == dof
        assert targets.shape[0] in (1, N) and q_start.shape[0] in (1, N) and free.shape[0] in (1, N)
        assert success.shape[0] == N and errors.shape[0] == N and errors.shape[1] == 2 and iterations.shape[0] == N
        if N == 0:
            return 0
        cdef const double* b0 = &box[0, 0]
        cdef const double* q0 = &q_start[0, 0]
        cdef Py_ssize_t j
        cdef double v
        for n in range(q_start.shape[0]):  # a seed outside the box (or NaN): nothing is solved
            for j in range(dof):
                v = q0[n * dof + j]
                if not (b0[j] <= v and v <= b0[dof + j]):
                    return n + 1
        cdef Program p = self._program()
        cdef IKSettings s
        s.sp, s.sr = sqrt(position_weight), sqrt(orientation_weight)
        s.position_tolerance, s.rotation_tolerance = position_tolerance, rotation_tolerance
        s.max_iterations, s.restarts, s.posture_gain = max_iterations, restarts, posture_gain
        s.lambda_start, s.lambda_least, s.lambda_stalled, s.shrink, s.grow, s.at_bound, s.progress, s.extend_limit = constants
        s.key = kinfk_splitmix64(seed)
        cdef Py_ssize_t tstride = 16 if targets.shape[0] == N else 0, qstride = dof if q_start.shape[0] == N else 0
        cdef Py_ssize_t fstride = 16 * free.shape[1] if free.shape[0] == N else 0
        cdef Py_ssize_t width = kinfk_ik_scratch(&p, dof)
        cdef double[:, ::1] scratch = np.empty((max(threads, 1), width))
        cdef double* s0 = &scratch[0, 0]
        cdef const double* t0 = &targets[0, 0, 0]
        cdef const double* f0 = &free[0, 0, 0, 0]
        cdef double* out = &q[0, 0]
        cdef unsigned char* ok = &success[0]
        cdef double* err = &errors[0, 0]
        cdef long long* it = &iterations[0]
        if threads > 1:
            # targets differ in cost (restarts): handed out one at a time
            for n in prange(N, nogil=True, schedule="dynamic", chunksize=1, num_threads=threads):
                _ik_target(&p, &s, n, dof, t0, tstride, q0, qstride, f0, fstride, b0, out, ok, err, it, s0 + threadid() * width)
        else:
            with nogil:  # no OpenMP call: see _batch
                for n in range(N):
                    _ik_target(&p, &s, n, dof, t0, tstride, q0, qstride, f0, fstride, b0, out, ok, err, it, s0)
        return 0

    cdef Py_ssize_t _batch(
        self, const double[:, ::1] q, const double[:, :, :, ::1] free, const Py_ssize_t* select,
        double* o0, Py_ssize_t N, Py_ssize_t count, const double* point, int local, double* J, int threads,
    ) except -1:
        # Blocks of LANES configurations, each thread with its own scratch row (threadid()):
        # ``o0`` (N x count x 16) gets every frame (``select`` NULL) or the ``count`` selected ones,
        # J the Jacobians. ``o0`` NULL (N > 0): the selected frame goes to the thread's scratch.
        cdef Program p = self._program()
        cdef Py_ssize_t b, n, dof = q.shape[1]
        cdef Py_ssize_t bad = 0, blocks = (N + KINFK_LANES - 1) // KINFK_LANES
        cdef Py_ssize_t trig_size = 4 * KINFK_LANES * p.moving, work_size = 16 * KINFK_LANES * p.links
        cdef Py_ssize_t jac_size = 6 * dof * KINFK_LANES if J != NULL else 0
        cdef Py_ssize_t width = trig_size + work_size + jac_size + (16 * count * KINFK_LANES if o0 == NULL else 0)
        if N == 0:
            return 0
        assert q.shape[0] == N
        cdef const double* q0 = &q[0, 0] if dof else NULL
        cdef const double* f0 = &free[0, 0, 0, 0]
        cdef Py_ssize_t fstride = 16 * free.shape[1] if free.shape[0] == N else 0  # 0: one set for all rows
        cdef Py_ssize_t ostride = 16 * count
        cdef double[:, ::1] scratch = np.empty((max(threads, 1), width))
        cdef double* s0 = &scratch[0, 0]
        cdef double* s
        if threads > 1:
            for b in prange(blocks, nogil=True, schedule="static", num_threads=threads):
                n = b * KINFK_LANES
                s = s0 + threadid() * width
                bad += _bits(kinfk_solve_lanes(
                    &p, q0 + n * dof, dof, f0 + n * fstride, fstride, min(KINFK_LANES, N - n), s, s + trig_size,
                    select, count, o0 + n * ostride if o0 != NULL else s + trig_size + work_size + jac_size, ostride,
                    point, local, J + n * 6 * dof if J != NULL else NULL, s + trig_size + work_size,
                ), min(KINFK_LANES, N - n))
        else:
            # A plain loop, no OpenMP call at all: the path for a process forked after a threaded
            # batch, where GNU OpenMP's thread pool is a copy whose threads do not exist (run.py).
            # Each block is the same call as in the threaded loop, so the values are identical.
            with nogil:
                for b in range(blocks):
                    n = b * KINFK_LANES
                    bad += _bits(kinfk_solve_lanes(
                        &p, q0 + n * dof, dof, f0 + n * fstride, fstride, min(KINFK_LANES, N - n), s0, s0 + trig_size,
                        select, count, o0 + n * ostride if o0 != NULL else s0 + trig_size + work_size + jac_size, ostride,
                        point, local, J + n * 6 * dof if J != NULL else NULL, s0 + trig_size + work_size,
                    ), min(KINFK_LANES, N - n))
        return bad


cdef tuple _NO_ARGS = ()


cdef class LeanPoses:
    """``robot.fk(q)`` for one plain configuration, every link, in one C call: :meth:`poses` is
    :meth:`Kernel.solve_lean` with the result already wrapped as ``cls`` (kinfk's Poses).

    ``cls`` is a Python class with ``__slots__`` ``array``, ``names`` and ``_index`` and no
    ``__new__`` of its own; an instance is made and its three slots set here, without its
    ``__init__`` (a Python call costing more than the rest of a short chain's call).
    """

    cdef Kernel kernel
    cdef Py_ssize_t dof
    cdef object cls, names, index

    def __init__(self, Kernel kernel, Py_ssize_t dof, object cls, tuple names, dict index):
        if not isinstance(cls, type) or "__new__" in cls.__dict__ or set(getattr(cls, "__slots__", ())) != {"array", "names", "_index"}:
            raise TypeError(f"LeanPoses: {cls!r} is not a class with slots array, names, _index and object's __new__")
        self.kernel, self.dof, self.cls, self.names, self.index = kernel, dof, cls, names, index

    def poses(self, object q):
        """``cls`` holding every link's pose (L, 4, 4), a new array, for ``q`` as
        :meth:`Kernel.solve_lean` takes it; otherwise None."""
        cdef object array = self.kernel._solve_lean(q, self.dof)
        if array is None:
            return None
        cdef object result = (<PyTypeObject*> self.cls).tp_new(self.cls, <PyObject*> _NO_ARGS, NULL)  # object.__new__(cls)
        result.array = array
        result.names = self.names
        result._index = self.index
        return result
