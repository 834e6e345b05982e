/* C of kinfk/solver/_kernel.pyx (included by the C file Cython writes next to it): cos and sin, the
   program's arrays, the recursion T_root_child = T_root_parent @ C_k @ M_k(phi_k) (_kernel_solve.h),
   and IK's damped least squares for one link (kinfk_ik_solve, on the recursion). */
#ifndef KINFK_KERNEL_H
#define KINFK_KERNEL_H

#include <math.h>
#include <string.h>

/* cos and sin of n values, kinfk_cos_sin: 4 at a time within 1 ulp (kinfk/solver/_kernel_trig.h;
   the NumPy kernel computes the same bits with kinfk/solver/trig.py), or libm's where built with
   KINFK_TRIG_LIBM. glibc's vector variants (libmvec) differ from libm by up to 4 ulp on most
   angles, which a 20,000-joint chain accumulates past 1e-9 m. */
#include "_kernel_trig.h"

/* The motion kinds (kinfk.solver.protocol.Kind's numbers; _kernel.pyx checks them on import). */
enum { KINFK_FIXED = 0, KINFK_R_X = 1, KINFK_R_Y = 2, KINFK_R_Z = 3, KINFK_R_AXIS = 4, KINFK_TRANSLATE = 5, KINFK_FREE = 6 };

/* The constant arrays of kinfk.solver.program.Program, as pointers (C and axis row-major: 16 and 3 per link),
   and the moving links (R_X, R_Y, R_Z, R_AXIS, TRANSLATE): ``row[k]`` is link k's row in the
   angle scratch (-1: not moving); ``moving`` rows, padded to an even count, of link ``mlink[m]``
   (0 for padding). */
typedef struct {
    Py_ssize_t links;
    const Py_ssize_t* parent;
    const int* kind;
    const double* C;
    const double* axis;
    const Py_ssize_t* index;
    const double* scale;
    const double* shift;
    const Py_ssize_t* slot;
    const Py_ssize_t* row;
    const Py_ssize_t* mlink;
    Py_ssize_t moving;
} kinfk_program;

/* The recursion, for one configuration (kinfk_solve1) and for KINFK_LANES at once (kinfk_solve_lanes). */
#define KINFK_CAT_(a, b) a##b
#define KINFK_CAT(a, b) KINFK_CAT_(a, b)
#define KINFK_LANES 4
/* On x86_64 Linux, GCC builds the lanes version twice, for AVX2 (4 doubles a vector) and for the
   baseline (2), and the loader picks the one the CPU runs (an ifunc). AVX2 without FMA: the
   same multiplications and additions, rounded the same way. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define KINFK_LANES_ATTRIBUTES __attribute__((target_clones("avx2", "default")))
static inline const char* kinfk_lanes_isa(void) { return __builtin_cpu_supports("avx2") ? "AVX2" : "SSE2"; }
#else
#define KINFK_LANES_ATTRIBUTES
static inline const char* kinfk_lanes_isa(void) { return "generic"; }
#endif
#define KINFK_SOLVE_ATTRIBUTES
#define KINFK_W 1
#define KINFK_VD kinfk_vd1
#define KINFK_SOLVE kinfk_solve1
#include "_kernel_solve.h"
#undef KINFK_W
#undef KINFK_VD
#undef KINFK_SOLVE
#undef KINFK_SOLVE_ATTRIBUTES
#define KINFK_SOLVE_ATTRIBUTES KINFK_LANES_ATTRIBUTES
#define KINFK_W KINFK_LANES
#define KINFK_VD kinfk_vd_lanes
#define KINFK_SOLVE kinfk_solve_lanes
#include "_kernel_solve.h"
#undef KINFK_W
#undef KINFK_VD
#undef KINFK_SOLVE

/* IK's damped least squares for one link, on kinfk_solve1 (kinfk_ik_solve). */
#include "_kernel_ik.h"

#ifdef _OPENMP
#define KINFK_OPENMP 1
#else
#define KINFK_OPENMP 0
#endif

#endif
