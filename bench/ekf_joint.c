/* ekf_joint.c - see ekf_joint.h. */
#include "ekf_joint.h"

#include "IQmathLib.h"
#include "angle.h"
#include "fxp.h"

/* a*d - b*c of Q_COV entries, rounded to Q_COV */
static int32_t det2(int32_t a, int32_t b, int32_t c, int32_t d)
{
    return iq_sat64(fx_round_shift64((int64_t)a * d - (int64_t)b * c, Q_COV));
}

void ekf_correct_joint(ekf_t *f, const pose_t *z, const int32_t r[3])
{
    int32_t s[3][3], c[3][3], inv[3][3], k[3][3], p[3][3], nu[3];
    int i, j, m;
    int64_t det;
    int32_t det32;
    p[0][0] = f->p.xx;
    p[0][1] = p[1][0] = f->p.xy;
    p[0][2] = p[2][0] = f->p.xt;
    p[1][1] = f->p.yy;
    p[1][2] = p[2][1] = f->p.yt;
    p[2][2] = f->p.tt;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            s[i][j] = p[i][j] + (i == j ? r[i] : 0);
        }
    }
    /* cofactors (S is symmetric, so adj(S) = C) */
    c[0][0] = det2(s[1][1], s[1][2], s[2][1], s[2][2]);
    c[0][1] = -det2(s[1][0], s[1][2], s[2][0], s[2][2]);
    c[0][2] = det2(s[1][0], s[1][1], s[2][0], s[2][1]);
    c[1][1] = det2(s[0][0], s[0][2], s[2][0], s[2][2]);
    c[1][2] = -det2(s[0][0], s[0][1], s[2][0], s[2][1]);
    c[2][2] = det2(s[0][0], s[0][1], s[1][0], s[1][1]);
    c[1][0] = c[0][1];
    c[2][0] = c[0][2];
    c[2][1] = c[1][2];
    det = (int64_t)s[0][0] * c[0][0] + (int64_t)s[0][1] * c[0][1] + (int64_t)s[0][2] * c[0][2];
    det32 = iq_sat64(fx_round_shift64(det, Q_COV));
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            inv[i][j] = iq_div(c[i][j], det32, Q_GAIN);
        }
    }
    /* K = P S^-1 (Q_COV * Q_GAIN -> Q_GAIN) */
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            int64_t acc = 0;
            for (m = 0; m < 3; m++) {
                acc += (int64_t)p[i][m] * inv[m][j];
            }
            k[i][j] = iq_sat64(fx_round_shift64(acc, Q_COV));
        }
    }
    nu[0] = z->x_m - f->x.x_m;
    nu[1] = z->y_m - f->x.y_m;
    nu[2] = angle_diff(z->theta, f->x.theta);
    /* x += K nu; K nu in each component's format (nu_j in Q_POS, Q_POS, Q_ANGLE) */
    {
        int64_t dx = 0, dy = 0, dt = 0;
        for (m = 0; m < 3; m++) {
            int q = m == 2 ? Q_ANGLE : Q_POS;
            dx += fx_rescale64((int64_t)k[0][m] * nu[m], Q_POS - Q_GAIN - q);
            dy += fx_rescale64((int64_t)k[1][m] * nu[m], Q_POS - Q_GAIN - q);
            dt += fx_rescale64((int64_t)k[2][m] * nu[m], Q_ANGLE - Q_GAIN - q);
        }
        f->x.x_m = iq_sat64(f->x.x_m + dx);
        f->x.y_m = iq_sat64(f->x.y_m + dy);
        f->x.theta = angle_add(f->x.theta, iq_sat64(dt));
    }
    /* P -= K P, upper triangle */
    {
        int32_t n[6];
        static const int8_t row[6] = {0, 0, 0, 1, 1, 2}, col[6] = {0, 1, 2, 1, 2, 2};
        for (i = 0; i < 6; i++) {
            int64_t acc = 0;
            for (m = 0; m < 3; m++) {
                acc += (int64_t)k[row[i]][m] * p[m][col[i]];
            }
            n[i] = iq_sat64(p[row[i]][col[i]] - fx_round_shift64(acc, Q_GAIN));
        }
        f->p.xx = n[0];
        f->p.xy = n[1];
        f->p.xt = n[2];
        f->p.yy = n[3];
        f->p.yt = n[4];
        f->p.tt = n[5];
    }
}
