/* C helpers of kinfk/_kernel.pyx (included by the C file Cython writes next to it). */
#ifndef KINFK_KERNEL_H
#define KINFK_KERNEL_H

/* sin and cos of 2 values at a time through glibc's vector math library (libmvec, <= 4 ulp,
   as scalar libm), where setup.py found it (Linux x86_64); elsewhere the scalar functions.
   Every value of every call goes through the same function, so a batch and a loop of single
   configurations stay bit-identical. n must be even (the caller pads). */
#include <math.h>
#include <string.h>
#ifdef KINFK_LIBMVEC
typedef double kinfk_v2d __attribute__((vector_size(16)));
kinfk_v2d _ZGVbN2v_sin(kinfk_v2d);
kinfk_v2d _ZGVbN2v_cos(kinfk_v2d);
static inline void kinfk_cos_sin(const double* x, double* c, double* s, Py_ssize_t n) {
    for (Py_ssize_t i = 0; i < n; i += 2) {
        kinfk_v2d v, vc, vs;
        memcpy(&v, x + i, sizeof v);
        vc = _ZGVbN2v_cos(v);
        vs = _ZGVbN2v_sin(v);
        memcpy(c + i, &vc, sizeof vc);
        memcpy(s + i, &vs, sizeof vs);
    }
}
#define KINFK_VECTOR_TRIG 1
#else
static inline void kinfk_cos_sin(const double* x, double* c, double* s, Py_ssize_t n) {
    for (Py_ssize_t i = 0; i < n; i++) { c[i] = cos(x[i]); s[i] = sin(x[i]); }
}
#define KINFK_VECTOR_TRIG 0
#endif
#ifdef _OPENMP
#define KINFK_OPENMP 1
#else
#define KINFK_OPENMP 0
#endif

#endif
