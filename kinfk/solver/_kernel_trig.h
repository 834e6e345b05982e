/* cos and sin of n doubles, 4 at a time in a GCC vector (AVX2 where the CPU has it, else two SSE2
   halves, else plain doubles: the same additions and multiplications, each rounded once, no fused
   multiply-add, so every ISA gives the same bits), within 1 ulp of the exact values
   (scripts/trig_error.py: at most 0.764 ulp from mpmath's on 10^6 angles, 1 ulp from libm's on
   10^8). kinfk/solver/trig.py is the same computation in NumPy,
   operation for operation: the two give the same bits, and the test in tests/solver/test_trig.py
   checks both against libm and the constants here against trig.py's.

   For |x| <= KINFK_TRIG_LIMIT:
   - n = x * 2/pi rounded to an integer (adding and subtracting 1.5 * 2^52, which also leaves n's
     low bits in the sum's: the quadrant n mod 4);
   - r = x - n pi/2 as a sum rh + rl of two doubles (Cody and Waite's reduction), pi/2 split into
     P1 + P2 + P3 + P4: P1..P3 carry 33 bits each, so n Pi is exact for |n| < 2^20, x - n P1 is
     exact (the two are within a factor 2), and the other differences keep their rounding errors
     (Knuth's two-sum); 152 bits of pi/2 in all, for the cancellation near multiples of pi/2;
   - sin r = rh + (rh^3 S(rh^2) + rl (1 - rh^2 / 2)) and cos r = 1 - rh^2 / 2 + rh^4 C(rh^2) - rh rl,
     the last with 1 - rh^2 / 2's rounding error added back; S and C are degree-5 minimax
     polynomials on |r| <= 0.7855 (Remez's algorithm in mpmath, relative error weighted, leading
     coefficients -1/6 and 1/24 rounded to double: scripts/trig_error.py --coefficients), with
     errors of 2^-57.4 (sin r / r) and 2^-63 (cos r);
   - sin x and cos x are +-sin r or +-cos r by the quadrant; |x| < 2^-27 gives x and 1 (so that
     sin -0 = -0).
   Beyond KINFK_TRIG_LIMIT, and for NaN and infinities, libm's sin and cos (correctly rounded in
   practice), as trig.py's math.sin and math.cos.

   Built with KINFK_TRIG_LIBM defined (setup.py, KINFK_TRIG=libm), libm's everywhere. */
#ifndef KINFK_KERNEL_TRIG_H
#define KINFK_KERNEL_TRIG_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define KINFK_TRIG_LIMIT 0x1p19 /* |n| <= 333,774 < 2^20: n P1, n P2, n P3 exact */

#if defined(KINFK_TRIG_LIBM)
static inline const char* kinfk_trig_name(void) { return "libm"; }
static void kinfk_cos_sin(const double* x, double* c, double* s, ptrdiff_t n) {
    for (ptrdiff_t i = 0; i < n; i++) {
        c[i] = cos(x[i]);
        s[i] = sin(x[i]);
    }
}
#else
static inline const char* kinfk_trig_name(void) { return "kinfk"; }

/* The constants (kinfk/solver/trig.py has the same, by the same names). */
#define KINFK_TRIG_TO_QUARTERS 0x1.45f306dc9c883p-1 /* 2/pi */
#define KINFK_TRIG_SHIFTER 0x1.8p52
#define KINFK_TRIG_P1 0x1.921fb54400000p+0
#define KINFK_TRIG_P2 0x1.0b4611a600000p-34
#define KINFK_TRIG_P3 0x1.3198a2e000000p-69
#define KINFK_TRIG_P4 0x1.b839a252049c1p-104
#define KINFK_TRIG_TINY 0x1p-27
#define KINFK_TRIG_S1 -0x1.5555555555555p-3
#define KINFK_TRIG_S2 0x1.11111111106f2p-7
#define KINFK_TRIG_S3 -0x1.a01a019d8f74dp-13
#define KINFK_TRIG_S4 0x1.71de36946d5fdp-19
#define KINFK_TRIG_S5 -0x1.ae5f2b28e50c8p-26
#define KINFK_TRIG_S6 0x1.5dc6686ae64c0p-33
#define KINFK_TRIG_C1 0x1.5555555555555p-5
#define KINFK_TRIG_C2 -0x1.6c16c16c16312p-10
#define KINFK_TRIG_C3 0x1.a01a019e394ccp-16
#define KINFK_TRIG_C4 -0x1.27e4f90aa445ap-22
#define KINFK_TRIG_C5 0x1.1eea8c60fc2dep-29
#define KINFK_TRIG_C6 -0x1.8ffbcd1c9b1c1p-37

typedef double kinfk_trig_vd __attribute__((vector_size(32)));
typedef uint64_t kinfk_trig_vi __attribute__((vector_size(32))); /* bits; comparisons give all ones or 0 a lane */
/* (a cast between the two reinterprets a vector's bits) */

/* The 4-lane versions: AVX2 and the baseline on x86_64 Linux (GCC picks one when loaded). */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define KINFK_TRIG_ATTRIBUTES __attribute__((target_clones("avx2", "default")))
#else
#define KINFK_TRIG_ATTRIBUTES
#endif

#if defined(__GNUC__)
#define KINFK_TRIG_INLINE static inline __attribute__((always_inline))
#else
#define KINFK_TRIG_INLINE static inline
#endif

/* cos and sin of 4 values with |x| <= KINFK_TRIG_LIMIT (other lanes: meaningless values). */
KINFK_TRIG_INLINE void kinfk_trig4(const kinfk_trig_vd* x_, kinfk_trig_vd* cos_x, kinfk_trig_vd* sin_x) {
    kinfk_trig_vd x = *x_;
    kinfk_trig_vd t = x * KINFK_TRIG_TO_QUARTERS + KINFK_TRIG_SHIFTER;
    kinfk_trig_vd n = t - KINFK_TRIG_SHIFTER;
    kinfk_trig_vi quadrant = (kinfk_trig_vi) t & 3;
    /* r = x - n (P1 + P2 + P3 + P4) = rh + rl */
    kinfk_trig_vd a1 = n * KINFK_TRIG_P1, a2 = n * KINFK_TRIG_P2, a3 = n * KINFK_TRIG_P3, a4 = n * KINFK_TRIG_P4;
    kinfk_trig_vd r1 = x - a1;
    kinfk_trig_vd r2 = r1 - a2, b2 = r2 - r1;
    kinfk_trig_vd e2 = (r1 - (r2 - b2)) - (a2 + b2);
    kinfk_trig_vd r3 = r2 - a3, b3 = r3 - r2;
    kinfk_trig_vd e3 = (r2 - (r3 - b3)) - (a3 + b3);
    kinfk_trig_vd low = (e2 + e3) - a4;
    kinfk_trig_vd rh = r3 + low;
    kinfk_trig_vd rl = (r3 - rh) + low;
    kinfk_trig_vd z = rh * rh;
    /* sin r */
    kinfk_trig_vd v = z * rh;
    kinfk_trig_vd ps = KINFK_TRIG_S2 + z * (KINFK_TRIG_S3 + z * (KINFK_TRIG_S4 + z * (KINFK_TRIG_S5 + z * KINFK_TRIG_S6)));
    kinfk_trig_vd sin_r = rh + (v * (KINFK_TRIG_S1 + z * ps) + rl * (1.0 - 0.5 * z));
    /* cos r */
    kinfk_trig_vd hz = 0.5 * z;
    kinfk_trig_vd w = 1.0 - hz;
    kinfk_trig_vd pc = KINFK_TRIG_C1 + z * (KINFK_TRIG_C2 + z * (KINFK_TRIG_C3 + z * (KINFK_TRIG_C4 + z * (KINFK_TRIG_C5 + z * KINFK_TRIG_C6))));
    kinfk_trig_vd cos_r = w + (((1.0 - w) - hz) + ((z * z) * pc - rh * rl));
    /* by the quadrant: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s) */
    kinfk_trig_vi odd = -(quadrant & 1);
    kinfk_trig_vi sb = (kinfk_trig_vi) sin_r, cb = (kinfk_trig_vi) cos_r;
    kinfk_trig_vi sin_bits = ((sb & ~odd) | (cb & odd)) ^ ((quadrant & 2) << 62);
    kinfk_trig_vi cos_bits = ((cb & ~odd) | (sb & odd)) ^ (((quadrant + 1) & 2) << 62);
    /* |x| < 2^-27: x and 1 */
    kinfk_trig_vi tiny = (kinfk_trig_vi) x & INT64_MAX;
    /* (as integers, the bits of doubles >= 0 are in their order) */
    tiny = (kinfk_trig_vi) (tiny < (kinfk_trig_vi) ((kinfk_trig_vd) {KINFK_TRIG_TINY, KINFK_TRIG_TINY, KINFK_TRIG_TINY, KINFK_TRIG_TINY}));
    kinfk_trig_vi one = (kinfk_trig_vi) ((kinfk_trig_vd) {1.0, 1.0, 1.0, 1.0});
    *sin_x = (kinfk_trig_vd) ((sin_bits & ~tiny) | ((kinfk_trig_vi) x & tiny));
    *cos_x = (kinfk_trig_vd) ((cos_bits & ~tiny) | (one & tiny));
}

/* Values i..i+3 of kinfk_cos_sin (those at i + m and on, m < 4, are 0 and not stored): constant-size
   copies (vector loads and stores) for a whole block. */
KINFK_TRIG_INLINE void kinfk_trig_block(const double* x, double* c, double* s, ptrdiff_t m) {
    kinfk_trig_vd xv = {0.0, 0.0, 0.0, 0.0}, cv, sv;
    if (m == 4)
        memcpy(&xv, x, sizeof xv);
    else
        for (ptrdiff_t j = 0; j < m; j++) xv[j] = x[j];
    kinfk_trig4(&xv, &cv, &sv);
    if (m == 4) {
        memcpy(c, &cv, sizeof cv);
        memcpy(s, &sv, sizeof sv);
    } else {
        for (ptrdiff_t j = 0; j < m; j++) {
            c[j] = cv[j];
            s[j] = sv[j];
        }
    }
    kinfk_trig_vi outside = (kinfk_trig_vi) (((kinfk_trig_vi) xv & INT64_MAX) > (kinfk_trig_vi) ((kinfk_trig_vd) {KINFK_TRIG_LIMIT, KINFK_TRIG_LIMIT, KINFK_TRIG_LIMIT, KINFK_TRIG_LIMIT}));
    if (outside[0] | outside[1] | outside[2] | outside[3])  /* beyond the reduction, NaN or infinite */
        for (ptrdiff_t j = 0; j < m; j++)
            if (outside[j]) {
                c[j] = cos(x[j]);
                s[j] = sin(x[j]);
            }
}

/* c[i] = cos x[i], s[i] = sin x[i] for i < n. */
KINFK_TRIG_ATTRIBUTES static void kinfk_cos_sin(const double* x, double* c, double* s, ptrdiff_t n) {
    ptrdiff_t i = 0;
    for (; i + 4 <= n; i += 4) kinfk_trig_block(x + i, c + i, s + i, 4);
    if (i < n) kinfk_trig_block(x + i, c + i, s + i, n - i);
}
#endif

#endif
