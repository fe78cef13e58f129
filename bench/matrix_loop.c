/* matrix_loop.c - see matrix_loop.h. */
#include "matrix_loop.h"

#include "IQmathLib.h"
#include "fxp.h"
#include "ranges.h"

void mat3_mul_loop(const int32_t a[3][3], const int32_t b[3][3], int32_t c[3][3], int shift)
{
    int i, j, k;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            int64_t s = 0;
            for (k = 0; k < 3; k++) {
                s += (int64_t)a[i][k] * b[k][j];
            }
            c[i][j] = iq_narrow(fx_round_shift64(s, shift));
        }
    }
}

void cov_propagate_loop(cov_t *p, int32_t a13, int32_t a23)
{
    int32_t a[3][3] = {{0}}, m[3][3], t[3][3], at[3][3], n[3][3];
    int i, j;
    a[0][0] = a[1][1] = a[2][2] = (int32_t)1 << Q_TRIG;
    a[0][2] = a13;
    a[1][2] = a23;
    m[0][0] = p->xx;
    m[0][1] = m[1][0] = p->xy;
    m[0][2] = m[2][0] = p->xt;
    m[1][1] = p->yy;
    m[1][2] = m[2][1] = p->yt;
    m[2][2] = p->tt;
    mat3_mul_loop((const int32_t(*)[3])a, (const int32_t(*)[3])m, t, Q_TRIG);
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            at[i][j] = a[j][i];
        }
    }
    mat3_mul_loop((const int32_t(*)[3])t, (const int32_t(*)[3])at, n, Q_TRIG);
    p->xx = n[0][0];
    p->xy = n[0][1];
    p->xt = n[0][2];
    p->yy = n[1][1];
    p->yt = n[1][2];
    p->tt = n[2][2];
}
