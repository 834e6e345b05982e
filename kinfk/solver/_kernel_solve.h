/* T_root_child = T_root_parent @ C_k @ M_k(phi_k) for KINFK_W configurations at once, one in each
   lane of a GCC vector of doubles (KINFK_W = 1: one double), and the Jacobian of the last link.
   kinfk/solver/_kernel.h includes this file once per width, with KINFK_W, KINFK_VD and KINFK_SOLVE
   defined. Every lane does the arithmetic of the one-configuration recursion, operation for
   operation and in the same order (no fused multiply-add: none is asked for), so a
   configuration's poses and Jacobian do not depend on the batch it is in.

   KINFK_SOLVE(p, q, dof, f, fstride, live, trig, work, select, count, out, ostride, point, local, J, jwork):
   - configurations q + w * dof for lanes w < live (lanes past ``live`` repeat the last one and are
     not stored), free-joint motions f + w * fstride (16 doubles each, by slot);
   - ``trig``: 4 * moving * W doubles of scratch; ``work``: the frames, L x 16 vectors;
   - out + w * ostride gets the ``count`` frames at positions ``select`` (16 doubles each), or,
     ``select`` NULL, every frame (L x 16: then for W = 1 ``work`` may be ``out`` itself);
   - J, unless NULL, gets (6 x dof doubles a lane, rows v; omega) the Jacobian of the point
     ``point`` (3, in the last link's frame) of the last link: a joint moving link k adds
     scale[k] a_k to its q column, [a_k x (p - o_k); a_k] for a rotation, [a_k; 0] for a
     translation, a_k = T[k][:3, :3] @ axis (a principal rotation: the column of its axis, the
     sign of a negative axis being in scale), o_k the origin of T[k]; ``local`` re-expresses the
     rows in the link's axes; ``jwork`` is 6 x dof vectors of scratch (for W = 1 it may be J).
   Returns the lanes, as bits, whose joint values reaching a link are not all finite (their
   motion is left out: those rows are reported and their values not used). */

typedef double KINFK_VD __attribute__((vector_size(8 * KINFK_W), aligned(8)));

#define KINFK_AT(name) KINFK_CAT(KINFK_SOLVE, name)
/* T = P @ Ck, the constant C_k (the same for every lane). */
static inline void KINFK_AT(_compose)(const KINFK_VD* P, const double* Ck, KINFK_VD* T) {
    for (int i = 0; i < 3; i++) {
        KINFK_VD p0 = P[4 * i], p1 = P[4 * i + 1], p2 = P[4 * i + 2];
        T[4 * i] = p0 * Ck[0] + p1 * Ck[4] + p2 * Ck[8];
        T[4 * i + 1] = p0 * Ck[1] + p1 * Ck[5] + p2 * Ck[9];
        T[4 * i + 2] = p0 * Ck[2] + p1 * Ck[6] + p2 * Ck[10];
        T[4 * i + 3] = p0 * Ck[3] + p1 * Ck[7] + p2 * Ck[11] + P[4 * i + 3];
    }
    KINFK_VD zero = {0};
    T[12] = zero;
    T[13] = zero;
    T[14] = zero;
    T[15] = zero + 1.0;
}

/* T <- T @ M, a motion given for each lane (floating and planar joints), on a copy of T. */
static inline void KINFK_AT(_times)(KINFK_VD* T, const KINFK_VD* M) {
    KINFK_VD P[12];
    memcpy(P, T, sizeof P);
    for (int i = 0; i < 3; i++) {
        KINFK_VD p0 = P[4 * i], p1 = P[4 * i + 1], p2 = P[4 * i + 2];
        for (int j = 0; j < 3; j++) T[4 * i + j] = p0 * M[j] + p1 * M[4 + j] + p2 * M[8 + j];
        T[4 * i + 3] = p0 * M[3] + p1 * M[7] + p2 * M[11] + P[4 * i + 3];
    }
}

static inline void KINFK_AT(_jacobian)(const kinfk_program* p, const KINFK_VD* work, const double* point, int local,
                                       Py_ssize_t dof, KINFK_VD* Jv) {
    const KINFK_VD* T = work + 16 * (p->links - 1);
    KINFK_VD px = T[3] + T[0] * point[0] + T[1] * point[1] + T[2] * point[2];
    KINFK_VD py = T[7] + T[4] * point[0] + T[5] * point[1] + T[6] * point[2];
    KINFK_VD pz = T[11] + T[8] * point[0] + T[9] * point[1] + T[10] * point[2];
    memset(Jv, 0, 6 * dof * sizeof(KINFK_VD));
    for (Py_ssize_t k = 1; k < p->links; k++) {
        int motion = p->kind[k];
        if (motion == KINFK_FIXED || motion == KINFK_FREE) continue;
        const KINFK_VD* F = work + 16 * k;
        double c = p->scale[k];
        KINFK_VD ax, ay, az;
        if (motion == KINFK_R_X || motion == KINFK_R_Y || motion == KINFK_R_Z) {
            int i = motion - KINFK_R_X;
            ax = c * F[i];
            ay = c * F[4 + i];
            az = c * F[8 + i];
        } else {
            const double* u = p->axis + 3 * k;
            ax = c * (F[0] * u[0] + F[1] * u[1] + F[2] * u[2]);
            ay = c * (F[4] * u[0] + F[5] * u[1] + F[6] * u[2]);
            az = c * (F[8] * u[0] + F[9] * u[1] + F[10] * u[2]);
        }
        Py_ssize_t col = p->index[k];
        if (motion == KINFK_TRANSLATE) {
            Jv[col] += ax;
            Jv[dof + col] += ay;
            Jv[2 * dof + col] += az;
            continue;
        }
        KINFK_VD dx = px - F[3], dy = py - F[7], dz = pz - F[11];
        Jv[col] += ay * dz - az * dy;
        Jv[dof + col] += az * dx - ax * dz;
        Jv[2 * dof + col] += ax * dy - ay * dx;
        Jv[3 * dof + col] += ax;
        Jv[4 * dof + col] += ay;
        Jv[5 * dof + col] += az;
    }
    if (local)
        for (Py_ssize_t col = 0; col < dof; col++)
            for (int i = 0; i < 6; i += 3) {  /* R^T @ (ax, ay, az) */
                KINFK_VD ax = Jv[i * dof + col], ay = Jv[(i + 1) * dof + col], az = Jv[(i + 2) * dof + col];
                Jv[i * dof + col] = T[0] * ax + T[4] * ay + T[8] * az;
                Jv[(i + 1) * dof + col] = T[1] * ax + T[5] * ay + T[9] * az;
                Jv[(i + 2) * dof + col] = T[2] * ax + T[6] * ay + T[10] * az;
            }
}

KINFK_SOLVE_ATTRIBUTES static int KINFK_SOLVE(const kinfk_program* p, const double* q, Py_ssize_t dof, const double* f, Py_ssize_t fstride,
                              int live, double* trig, void* work_, const Py_ssize_t* select, Py_ssize_t count, double* out,
                              Py_ssize_t ostride, const double* point, int local, double* J, void* jwork) {
    KINFK_VD* work = (KINFK_VD*) work_;
    const Py_ssize_t M = p->moving * KINFK_W, L = p->links;  /* M: angle values, lane fastest */
    double *c = trig + M, *s = trig + 2 * M, *x = trig + 3 * M;
    int bad = 0;
    for (Py_ssize_t m = 0; m < p->moving; m++) {
        Py_ssize_t k = p->mlink[m];
        for (int w = 0; w < KINFK_W; w++) {
            const double* qw = q + (w < live ? w : live - 1) * dof;
            double value = k ? p->scale[k] * qw[p->index[k]] + p->shift[k] : 0.0;
            int finite = isfinite(value);
            x[m * KINFK_W + w] = finite ? value : 0.0;  /* cos 1, sin 0, no shift: the motion left out */
            bad |= (!finite) << w;
        }
    }
    kinfk_cos_sin(x, c, s, M);
    KINFK_VD zero = {0};
    for (int i = 0; i < 16; i++) work[i] = zero + (i % 5 == 0 ? 1.0 : 0.0);
    for (Py_ssize_t k = 1; k < L; k++) {
        KINFK_VD* T = work + 16 * k;
        KINFK_AT(_compose)(work + 16 * p->parent[k], p->C + 16 * k, T);
        int motion = p->kind[k];
        if (motion == KINFK_FREE) {
            KINFK_VD Mv[12];
            for (int j = 0; j < 12; j++)
                for (int w = 0; w < KINFK_W; w++) Mv[j][w] = f[(w < live ? w : live - 1) * fstride + 16 * p->slot[k] + j];
            KINFK_AT(_times)(T, Mv);
        } else if (motion != KINFK_FIXED) {
            Py_ssize_t m = p->row[k] * KINFK_W;
            KINFK_VD a, cv, sv;
            memcpy(&a, x + m, sizeof a);
            memcpy(&cv, c + m, sizeof cv);
            memcpy(&sv, s + m, sizeof sv);
            const double* u = p->axis + 3 * k;
            if (motion == KINFK_TRANSLATE) {
                for (int i = 0; i < 3; i++) T[4 * i + 3] = T[4 * i + 3] + a * (T[4 * i] * u[0] + T[4 * i + 1] * u[1] + T[4 * i + 2] * u[2]);
            } else if (motion == KINFK_R_AXIS) {
                /* T[:3, :3] <- T[:3, :3] @ (c I + s [u]x + (1 - c) u u^T) */
                KINFK_VD t = 1.0 - cv;
                KINFK_VD r[9] = {cv + t * u[0] * u[0], t * u[0] * u[1] - sv * u[2], t * u[0] * u[2] + sv * u[1],
                                 t * u[0] * u[1] + sv * u[2], cv + t * u[1] * u[1], t * u[1] * u[2] - sv * u[0],
                                 t * u[0] * u[2] - sv * u[1], t * u[1] * u[2] + sv * u[0], cv + t * u[2] * u[2]};
                for (int i = 0; i < 3; i++) {
                    KINFK_VD d0 = T[4 * i], d1 = T[4 * i + 1], d2 = T[4 * i + 2];
                    for (int j = 0; j < 3; j++) T[4 * i + j] = d0 * r[j] + d1 * r[3 + j] + d2 * r[6 + j];
                }
            } else {
                /* R_x, R_y, R_z: columns (a, b) <- (c a + s b, c b - s a) */
                int ca = motion == KINFK_R_X ? 1 : motion == KINFK_R_Y ? 2 : 0, cb = motion == KINFK_R_X ? 2 : motion == KINFK_R_Y ? 0 : 1;
                for (int i = 0; i < 3; i++) {
                    KINFK_VD xa = T[4 * i + ca], xb = T[4 * i + cb];
                    T[4 * i + ca] = cv * xa + sv * xb;
                    T[4 * i + cb] = cv * xb - sv * xa;
                }
            }
        }
    }
    for (int w = 0; w < live; w++) {
        if (select == NULL) {
            if ((double*) work != out)
                for (Py_ssize_t j = 0; j < 16 * L; j++) out[w * ostride + j] = work[j][w];
        } else {
            for (Py_ssize_t i = 0; i < count; i++)
                for (int j = 0; j < 16; j++) out[w * ostride + 16 * i + j] = work[16 * select[i] + j][w];
        }
    }
    if (J != NULL) {
        KINFK_VD* Jv = (KINFK_VD*) jwork;
        KINFK_AT(_jacobian)(p, work, point, local, dof, Jv);
        if ((double*) Jv != J)
            for (int w = 0; w < live; w++)
                for (Py_ssize_t j = 0; j < 6 * dof; j++) J[w * 6 * dof + j] = Jv[j][w];
    }
    return bad;
}

#undef KINFK_AT
