/* IK's damped least squares for one link (kinfk_ik_solve), on the recursion kinfk_solve1 of
   _kernel_solve.h; included once by kinfk/solver/_kernel.h, after the recursion. */
#ifndef KINFK_KERNEL_IK_H
#define KINFK_KERNEL_IK_H

/* ---- IK: kinfk/ik/levenberg.py's damped least squares for one link, one target at a time ----
   The same steps as the NumPy loop for a single task (the link's origin, root axes, no free base),
   in the same order: error rows sqrt(wp) (p_t - p) and sqrt(wr) log(R_t R^T) (m = 3 or 6), cost
   |e|^2, the damped step through the m x m system when m <= dof, else the dof x dof normal
   equations (both SPD: Cholesky), the re-solve without the joints blocked at a bound, the posture
   pull in the null space while ``pull`` holds, accept when the cost falls (lambda shrinks) or
   reject (lambda grows, the pull stops), restarts from the counter-based draws of
   kinfk/ik/draws.py, the best configuration kept. Only the rounding of the sums differs. */
#include <stdint.h>

/* The IK helpers inlined into kinfk_ik_solve's two copies (3 and 6 error rows), so that m is a
   constant there and the m x m loops unroll. */
#if defined(__GNUC__)
#define KINFK_IK_INLINE static inline __attribute__((always_inline))
#else
#define KINFK_IK_INLINE static inline
#endif

typedef struct {
    double sp, sr;                 /* square roots of the position and orientation weights (sr 0: position only) */
    double position_tolerance, rotation_tolerance;
    long long max_iterations, restarts;
    double posture_gain;
    double lambda_start, lambda_least, lambda_stalled, shrink, grow, at_bound, progress;  /* levenberg.py's constants */
    long long extend_limit;        /* EXTENDED_LIMIT: an attempt's steps at most this many times max_iterations */
    uint64_t key;                  /* splitmix64(seed) */
} kinfk_ik_settings;

/* One target's inputs and outputs (``f`` the free-joint motions of the program, 16 doubles by slot). */
typedef struct {
    const double* target;          /* T_root_link wanted, 4 x 4 row-major */
    const double* q_start;         /* the seed, within [lower, upper] */
    const double* posture;
    const double* f;
    uint64_t row;                  /* the target's row, for the restart draws */
    double* q;                     /* out: the best configuration met */
    double p_err, r_err;           /* out: its position and rotation errors */
    int success;
    long long iterations;
} kinfk_ik_target;

/* Scratch doubles one target needs (kinfk_ik_solve's ``scratch``). */
static inline Py_ssize_t kinfk_ik_scratch(const kinfk_program* p, Py_ssize_t dof) {
    return 4 * p->moving + 16 * p->links + 3 * 6 * dof + dof * dof + 8 * dof + 64;
}

/* splitmix64's output for state x (Steele, Lea and Flood), as kinfk/ik/draws.py computes it. */
static inline uint64_t kinfk_splitmix64(uint64_t x) {
    uint64_t z = x + 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* The rotation vector of R (3 x 3, row stride 3), as kinfk.transforms.rotation_vector: Shepperd's
   quaternion (w >= 0), then 2 atan2(|v|, w) v / |v|. */
static inline void kinfk_rotation_vector(const double* R, double* out) {
    double m00 = R[0], m11 = R[4], m22 = R[8];
    double sq[4] = {1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22};
    int best = 0;
    for (int i = 1; i < 4; i++)
        if (sq[i] > sq[best]) best = i;  /* the first largest, as np.argmax */
    double root = sqrt(sq[best] > 0.0 ? sq[best] : 0.0) * 2.0;
    double d21 = R[7] - R[5], d02 = R[2] - R[6], d10 = R[3] - R[1];
    double s21 = R[7] + R[5], s02 = R[2] + R[6], s10 = R[3] + R[1];
    double q[4];
    if (best == 0) { q[0] = root / 4; q[1] = d21 / root; q[2] = d02 / root; q[3] = d10 / root; }
    else if (best == 1) { q[0] = d21 / root; q[1] = root / 4; q[2] = s10 / root; q[3] = s02 / root; }
    else if (best == 2) { q[0] = d02 / root; q[1] = s10 / root; q[2] = root / 4; q[3] = s21 / root; }
    else { q[0] = d10 / root; q[1] = s02 / root; q[2] = s21 / root; q[3] = root / 4; }
    double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int i = 0; i < 4; i++) q[i] = q[i] / norm;
    if (q[0] < 0)
        for (int i = 0; i < 4; i++) q[i] = -q[i];
    double w = q[0], vn = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double scale = vn < 1e-12 ? 2.0 / (w > 0.5 ? w : 0.5) : 2.0 * atan2(vn, w) / vn;
    for (int i = 0; i < 3; i++) out[i] = q[i + 1] * scale;
}

/* The error e (m), the cost |e|^2, the position and rotation errors, for the link's pose T
   (4 x 4) against ``target``; the Jacobian's rows (J, 6 x dof) scaled in place by the weights'
   roots (rows 3-5 only when sr > 0). */
static inline double kinfk_ik_residual(const kinfk_ik_settings* s, const double* target, const double* T, double* J,
                                       Py_ssize_t dof, double* e, double* p_err, double* r_err) {
    double ep[3] = {target[3] - T[3], target[7] - T[7], target[11] - T[11]};
    *p_err = sqrt(ep[0] * ep[0] + ep[1] * ep[1] + ep[2] * ep[2]);
    *r_err = 0.0;
    int m = s->sr > 0 ? 6 : 3;
    for (int i = 0; i < 3; i++) e[i] = s->sp * ep[i];
    for (Py_ssize_t j = 0; j < 3 * dof; j++) J[j] = s->sp * J[j];
    if (m == 6) {
        double M[9], er[3];  /* R_target R^T */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                M[3 * i + j] = target[4 * i] * T[4 * j] + target[4 * i + 1] * T[4 * j + 1] + target[4 * i + 2] * T[4 * j + 2];
        kinfk_rotation_vector(M, er);
        *r_err = sqrt(er[0] * er[0] + er[1] * er[1] + er[2] * er[2]);
        for (int i = 0; i < 3; i++) e[3 + i] = s->sr * er[i];
        for (Py_ssize_t j = 3 * dof; j < 6 * dof; j++) J[j] = s->sr * J[j];
    }
    double cost = 0.0;
    for (int i = 0; i < m; i++) cost += e[i] * e[i];
    return cost;
}

/* b <- G^-1 b with G already factored by kinfk_cholesky_solve. */
KINFK_IK_INLINE void kinfk_cholesky_solved(const double* G, Py_ssize_t n, double* b) {
    for (Py_ssize_t i = 0; i < n; i++) {
        double v = b[i];
        for (Py_ssize_t k = 0; k < i; k++) v -= G[i * n + k] * b[k];
        b[i] = v * G[i * n + i];
    }
    for (Py_ssize_t i = n - 1; i >= 0; i--) {
        double v = b[i];
        for (Py_ssize_t k = i + 1; k < n; k++) v -= G[k * n + i] * b[k];
        b[i] = v * G[i * n + i];
    }
}

/* Solve G x = b for an SPD n x n G (its lower triangle overwritten by the Cholesky factor L, the
   diagonal by 1 / L_jj: one division a column, not one an entry), b overwritten by x; 0 when G is
   not numerically positive definite (then the step is refused). */
KINFK_IK_INLINE int kinfk_cholesky_solve(double* G, Py_ssize_t n, double* b) {
    for (Py_ssize_t j = 0; j < n; j++) {
        double d = G[j * n + j];
        for (Py_ssize_t k = 0; k < j; k++) d -= G[j * n + k] * G[j * n + k];
        if (!(d > 0.0)) return 0;
        double inverse = 1.0 / sqrt(d);
        G[j * n + j] = inverse;
        for (Py_ssize_t i = j + 1; i < n; i++) {
            double v = G[i * n + j];
            for (Py_ssize_t k = 0; k < j; k++) v -= G[i * n + k] * G[j * n + k];
            G[i * n + j] = v * inverse;
        }
    }
    kinfk_cholesky_solved(G, n, b);
    return 1;
}

/* The lower triangle of G (m x m, m <= 6) = A A^T + lam I, A m x dof row-major (what
   kinfk_cholesky_solve reads): each entry summed over the columns in order, a column at a time. */
KINFK_IK_INLINE void kinfk_gram(const double* A, int m, Py_ssize_t dof, double lam, double* G) {
    double v[21] = {0};
    for (Py_ssize_t k = 0; k < dof; k++)
        for (int i = 0, at = 0; i < m; i++)
            for (int j = 0; j <= i; j++, at++) v[at] += A[i * dof + k] * A[j * dof + k];
    for (int i = 0, at = 0; i < m; i++)
        for (int j = 0; j <= i; j++, at++) G[i * m + j] = i == j ? v[at] + lam : v[at];
}

/* levenberg.py's _damped: step = A^T (A A^T + lam I)^-1 e when m <= dof, else
   (A^T A + lam I)^-1 A^T e; ``G`` max(m, dof)^2 doubles and ``y`` max(m, dof) of scratch. */
KINFK_IK_INLINE int kinfk_damped(const double* A, int m, Py_ssize_t dof, const double* e, double lam, double* G, double* y,
                               double* step) {
    if (m <= dof) {
        kinfk_gram(A, m, dof, lam, G);
        for (int i = 0; i < m; i++) y[i] = e[i];
        if (!kinfk_cholesky_solve(G, m, y)) return 0;
        for (Py_ssize_t k = 0; k < dof; k++) {
            double v = 0.0;
            for (int i = 0; i < m; i++) v += A[i * dof + k] * y[i];
            step[k] = v;
        }
        return 1;
    }
    for (Py_ssize_t a = 0; a < dof; a++) {
        for (Py_ssize_t b = 0; b < dof; b++) {
            double v = 0.0;
            for (int i = 0; i < m; i++) v += A[i * dof + a] * A[i * dof + b];
            G[a * dof + b] = a == b ? v + lam : v;
        }
        double v = 0.0;
        for (int i = 0; i < m; i++) v += A[i * dof + a] * e[i];
        step[a] = v;
    }
    return kinfk_cholesky_solve(G, dof, step);
}

/* levenberg.py's _step for one target: the damped step, re-solved without the joints at a bound
   that it would push past it, plus gain (posture - q) projected into A's null space (dof > m).
   ``work``: 6 dof + dof^2 + 4 dof + 12 doubles. Returns 0 when a system is not positive definite. */
KINFK_IK_INLINE int kinfk_ik_step(const kinfk_ik_settings* s, const double* A, int m, Py_ssize_t dof, const double* e, double lam,
                                const double* q, const double* lower, const double* upper, const double* posture, double gain,
                                double* step, double* work) {
    Py_ssize_t n = m > dof ? m : dof;
    double *Am = work, *G = Am + 6 * dof, *y = G + n * n, *z = y + n, *blocked = z + dof;
    if (!kinfk_damped(A, m, dof, e, lam, G, y, step)) return 0;
    int any = 0;
    for (Py_ssize_t j = 0; j < dof; j++) {
        int b = (q[j] <= lower[j] + s->at_bound && step[j] < 0) || (q[j] >= upper[j] - s->at_bound && step[j] > 0);
        blocked[j] = b;
        any |= b;
    }
    const double* Af = A;
    if (any) {
        for (int i = 0; i < m; i++)
            for (Py_ssize_t j = 0; j < dof; j++) Am[i * dof + j] = blocked[j] != 0.0 ? 0.0 : A[i * dof + j];
        Af = Am;
        if (!kinfk_damped(Af, m, dof, e, lam, G, y, step)) return 0;
    }
    if (gain > 0 && dof > m) {
        for (Py_ssize_t j = 0; j < dof; j++) z[j] = blocked[j] != 0.0 ? 0.0 : gain * (posture[j] - q[j]);
        for (int i = 0; i < m; i++) {
            double v = 0.0;
            for (Py_ssize_t j = 0; j < dof; j++) v += Af[i * dof + j] * z[j];
            y[i] = v;
        }
        kinfk_cholesky_solved(G, m, y);  /* the same A A^T + lam I as the step's (m < dof): G holds its factor */
        for (Py_ssize_t j = 0; j < dof; j++) {
            double v = 0.0;
            for (int i = 0; i < m; i++) v += Af[i * dof + j] * y[i];
            step[j] = step[j] + (z[j] - v);
        }
    }
    return 1;
}

/* The link's pose and Jacobian at q (kinfk_solve1, the link's origin, root axes) and the residual
   there; an infinite cost when q reaches a link as a non-finite value. */
static inline double kinfk_ik_evaluate(const kinfk_program* p, const kinfk_ik_settings* s, const kinfk_ik_target* t,
                                       const double* q, Py_ssize_t dof, double* trig, double* frames, double* J, double* e,
                                       double* p_err, double* r_err) {
    static const double origin[3] = {0.0, 0.0, 0.0};
    if (kinfk_solve1(p, q, dof, t->f, 0, 1, trig, frames, NULL, 0, frames, 0, origin, 0, J, J)) {
        *p_err = *r_err = INFINITY;
        return INFINITY;
    }
    return kinfk_ik_residual(s, t->target, frames + 16 * (p->links - 1), J, dof, e, p_err, r_err);
}

/* kinfk_ik_solve for m error rows (3 or 6: a constant where inlined). */
KINFK_IK_INLINE void kinfk_ik_solve_rows(const kinfk_program* p, const kinfk_ik_settings* s, kinfk_ik_target* t, Py_ssize_t dof,
                                         const double* lower, const double* upper, const double* low, const double* high,
                                         const double* redraw, double* scratch, const int m) {
    double* trig = scratch;
    double* frames = trig + 4 * p->moving;
    double* J = frames + 16 * p->links;       /* the current state's weighted Jacobian (6 x dof) */
    double* Jc = J + 6 * dof;                 /* the candidate's */
    double* q = Jc + 6 * dof;
    double* qc = q + dof;
    double* step = qc + dof;
    double* best = step + dof;                /* the best q met (here, not in the shared output, until the end) */
    double* work = best + dof;                /* kinfk_ik_step's: 6 dof + max(6, dof)^2 + 4 dof + 12 */
    double e[6], ec[6];
    double cost = INFINITY, p_now = INFINITY, r_now = INFINITY, best_cost = INFINITY;
    long long attempt_iterations = 0, attempts = 0, attempt_steps = 0;
    double checkpoint = INFINITY;
    double lam = s->lambda_start;
    int pull = s->posture_gain > 0, fresh = 1;
    memcpy(q, t->q_start, dof * sizeof(double));
    memcpy(best, t->q_start, dof * sizeof(double));
    t->p_err = t->r_err = INFINITY;
    t->success = 0;
    t->iterations = 0;
    for (;;) {
        if (fresh) {
            cost = kinfk_ik_evaluate(p, s, t, q, dof, trig, frames, J, e, &p_now, &r_now);
            checkpoint = cost;
            attempt_steps = 0;
        }
        if (cost < best_cost) {
            memcpy(best, q, dof * sizeof(double));
            best_cost = cost;
            t->p_err = p_now;
            t->r_err = r_now;
        }
        if (p_now <= s->position_tolerance && r_now <= s->rotation_tolerance) {
            memcpy(best, q, dof * sizeof(double));  /* a solved state is the answer, as levenberg.py */
            t->p_err = p_now;
            t->r_err = r_now;
            t->success = 1;
            break;
        }
        if (attempt_iterations >= s->max_iterations && cost < s->progress * checkpoint
            && attempt_steps < s->extend_limit * s->max_iterations) {  /* still converging: the attempt goes on */
            attempt_iterations = 0;
            checkpoint = cost;
        }
        if (lam > s->lambda_stalled || attempt_iterations >= s->max_iterations) {  /* the last step's state checked above */
            if (attempts >= s->restarts) break;
            attempts++;
            attempt_iterations = 0;
            lam = s->lambda_start;
            pull = s->posture_gain > 0;
            for (Py_ssize_t j = 0; j < dof; j++) {  /* kinfk/ik/draws.py's uniform, scaled and clipped as solve.py's draw */
                uint64_t counter = (t->row << 32) | ((uint64_t) attempts << 12) | (uint64_t) j;
                double u = (double) (kinfk_splitmix64(s->key + counter) >> 11) * (1.0 / 9007199254740992.0);
                double v = low[j] + u * (high[j] - low[j]);
                v = v < lower[j] ? lower[j] : v;
                q[j] = redraw[j] == 0.0 ? t->q_start[j] : v > upper[j] ? upper[j] : v;
            }
            fresh = 1;
            continue;
        }
        double gain = pull ? s->posture_gain : 0.0;
        int ok = kinfk_ik_step(s, J, m, dof, e, lam, q, lower, upper, t->posture, gain, step, work);
        double cost_c = INFINITY, p_c = INFINITY, r_c = INFINITY;
        if (ok) {
            for (Py_ssize_t j = 0; j < dof; j++) {
                double v = q[j] + step[j];
                v = v < lower[j] ? lower[j] : v;  /* np.clip: max with lower, then min with upper */
                qc[j] = v > upper[j] ? upper[j] : v;
            }
            cost_c = kinfk_ik_evaluate(p, s, t, qc, dof, trig, frames, Jc, ec, &p_c, &r_c);
        }
        t->iterations++;
        attempt_iterations++;
        attempt_steps++;
        if (cost_c < cost) {
            double* swap = J;
            J = Jc;
            Jc = swap;
            memcpy(q, qc, dof * sizeof(double));
            memcpy(e, ec, m * sizeof(double));
            cost = cost_c;
            p_now = p_c;
            r_now = r_c;
            lam = lam * s->shrink > s->lambda_least ? lam * s->shrink : s->lambda_least;
        } else {
            lam *= s->grow;
            pull = 0;
        }
        fresh = 0;
    }
    memcpy(t->q, best, dof * sizeof(double));
}

/* One target, levenberg.solve's loop for one row: ``lower``/``upper`` the box, ``low``/``high``
   the restart range, ``redraw`` (0 or 1 a joint) the joints a restart draws anew (the others
   restart at the seed); ``scratch`` kinfk_ik_scratch(p, dof) doubles. */
static void kinfk_ik_solve(const kinfk_program* p, const kinfk_ik_settings* s, kinfk_ik_target* t, Py_ssize_t dof,
                           const double* lower, const double* upper, const double* low, const double* high,
                           const double* redraw, double* scratch) {
    if (s->sr > 0)
        kinfk_ik_solve_rows(p, s, t, dof, lower, upper, low, high, redraw, scratch, 6);
    else
        kinfk_ik_solve_rows(p, s, t, dof, lower, upper, low, high, redraw, scratch, 3);
}

#endif
