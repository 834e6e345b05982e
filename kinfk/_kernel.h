/* C helpers of kinfk/_kernel.pyx (included by the C file Cython writes next to it): sin and cos,
   and the 4 x 4 arithmetic of T_root_child = T_root_parent @ C_k @ M_k(phi_k). */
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
/* T = P @ Ck for rigid transforms (rows 0-2 computed, row 3 set to 0 0 0 1). */
static inline void kinfk_compose(const double* P, const double* Ck, double* T) {
    for (int i = 0; i < 3; i++) {
        double p0 = P[4 * i], p1 = P[4 * i + 1], p2 = P[4 * i + 2];
        T[4 * i] = p0 * Ck[0] + p1 * Ck[4] + p2 * Ck[8];
        T[4 * i + 1] = p0 * Ck[1] + p1 * Ck[5] + p2 * Ck[9];
        T[4 * i + 2] = p0 * Ck[2] + p1 * Ck[6] + p2 * Ck[10];
        T[4 * i + 3] = p0 * Ck[3] + p1 * Ck[7] + p2 * Ck[11] + P[4 * i + 3];
    }
    T[12] = 0.0;
    T[13] = 0.0;
    T[14] = 0.0;
    T[15] = 1.0;
}

/* Columns (a, b) <- (c a + s b, c b - s a): right-multiplying by a rotation about the third axis
   (the lecture's R_x, R_y, R_z). */
static inline void kinfk_rotate(double* T, int a, int b, double c, double s) {
    for (int i = 0; i < 3; i++) {
        double xa = T[4 * i + a], xb = T[4 * i + b];
        T[4 * i + a] = c * xa + s * xb;
        T[4 * i + b] = c * xb - s * xa;
    }
}

/* T[:3, :3] <- T[:3, :3] @ (c I + s [u]x + (1 - c) u u^T), about the unit axis u. */
static inline void kinfk_rodrigues(double* T, const double* u, double c, double s) {
    double t = 1.0 - c;
    double r00 = c + t * u[0] * u[0], r01 = t * u[0] * u[1] - s * u[2], r02 = t * u[0] * u[2] + s * u[1];
    double r10 = t * u[0] * u[1] + s * u[2], r11 = c + t * u[1] * u[1], r12 = t * u[1] * u[2] - s * u[0];
    double r20 = t * u[0] * u[2] - s * u[1], r21 = t * u[1] * u[2] + s * u[0], r22 = c + t * u[2] * u[2];
    for (int i = 0; i < 3; i++) {
        double d0 = T[4 * i], d1 = T[4 * i + 1], d2 = T[4 * i + 2];
        T[4 * i] = d0 * r00 + d1 * r10 + d2 * r20;
        T[4 * i + 1] = d0 * r01 + d1 * r11 + d2 * r21;
        T[4 * i + 2] = d0 * r02 + d1 * r12 + d2 * r22;
    }
}

/* T <- T @ M for a rigid M (floating and planar joints): the same product, on a copy of T. */
static inline void kinfk_times(double* T, const double* M) {
    double P[12];
    memcpy(P, T, sizeof P);
    kinfk_compose(P, M, T);
}

#ifdef _OPENMP
#define KINFK_OPENMP 1
#else
#define KINFK_OPENMP 0
#endif

#endif
