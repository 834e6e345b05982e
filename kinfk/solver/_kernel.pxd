# The C the kernel calls (kinfk/solver/_kernel.h, _kernel_solve.h, _kernel_trig.h, _kernel_ik.h), declared for
# Cython: _kernel.pyx sees these names as its own (a .pxd beside a .pyx of the same name is read
# with it), so the module keeps its logic and this file the declarations of the C side.

from libc.stdint cimport uint64_t


cdef extern from "_kernel.h":
    int KINFK_OPENMP
    int KINFK_LANES  # configurations a batch computes at once, one in each lane of a vector
    const char* kinfk_lanes_isa()  # the instructions the lanes run on this CPU: AVX2, SSE2 or generic
    const char* kinfk_trig_name()  # whose cos and sin: kinfk (_kernel_trig.h) or libm (built with KINFK_TRIG=libm)
    void kinfk_cos_sin(const double* x, double* c, double* s, Py_ssize_t n) noexcept nogil
    int KINFK_FIXED, KINFK_R_X, KINFK_R_Y, KINFK_R_Z, KINFK_R_AXIS, KINFK_TRANSLATE, KINFK_FREE
    ctypedef struct Program "kinfk_program":
        # the constant arrays of kinfk.solver.program.Program, as pointers; the moving links' rows (see _kernel.h)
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
    # The recursion and the Jacobian (kinfk/solver/_kernel_solve.h, whose comment gives the arguments):
    # one configuration, or KINFK_LANES at once; returns the lanes, as bits, whose joint values
    # reaching a link are not all finite.
    int kinfk_solve1(
        const Program* p, const double* q, Py_ssize_t dof, const double* f, Py_ssize_t fstride, int live, double* trig,
        void* work, const Py_ssize_t* select, Py_ssize_t count, double* out, Py_ssize_t ostride, const double* point,
        int local, double* J, void* jwork,
    ) noexcept nogil
    int kinfk_solve_lanes(
        const Program* p, const double* q, Py_ssize_t dof, const double* f, Py_ssize_t fstride, int live, double* trig,
        void* work, const Py_ssize_t* select, Py_ssize_t count, double* out, Py_ssize_t ostride, const double* point,
        int local, double* J, void* jwork,
    ) noexcept nogil

    # IK's damped least squares for the program's last link (_kernel_ik.h, kinfk_ik_solve): one target.
    ctypedef struct IKSettings "kinfk_ik_settings":
        double sp, sr, position_tolerance, rotation_tolerance
        long long max_iterations, restarts
        double posture_gain, lambda_start, lambda_least, lambda_stalled, shrink, grow, at_bound, progress
        long long extend_limit
        uint64_t key
    ctypedef struct IKTarget "kinfk_ik_target":
        const double* target
        const double* q_start
        const double* posture
        const double* f
        uint64_t row
        double* q
        double p_err, r_err
        int success
        long long iterations
    Py_ssize_t kinfk_ik_scratch(const Program* p, Py_ssize_t dof) noexcept nogil
    uint64_t kinfk_splitmix64(uint64_t x) noexcept nogil
    void kinfk_ik_solve(
        const Program* p, const IKSettings* s, IKTarget* t, Py_ssize_t dof, const double* lower, const double* upper,
        const double* low, const double* high, const double* redraw, double* scratch,
    ) noexcept nogil
