/* cov.c - saturation of the covariance into its invariant ranges; see cov.h. */
#include "cov.h"

#include "fxp.h"
#include "observe.h"

int32_t cov_sat_diag(int64_t v)
{
    return (int32_t)fx_clamp64(v, COV_DIAG_MIN, COV_DIAG_MAX);
}

int32_t cov_sat_off(int64_t v)
{
    return (int32_t)fx_clamp64(v, COV_OFF_MIN, COV_OFF_MAX);
}

int cov_add_noise(cov_t *p, int32_t qx, int32_t qy, int32_t qt, int32_t qxy)
{
    /* The sums are formed in 64 bits: P_ii may already be P_MAX and q up to P_MAX (a
     * collision, 10.19), and 2 P_MAX need not fit Q_COV. */
    int64_t x = (int64_t)p->xx + qx, y = (int64_t)p->yy + qy, t = (int64_t)p->tt + qt;
    int64_t xy = (int64_t)p->xy + qxy;
    int clipped = COV_DIAG_CLIPS(x) + COV_DIAG_CLIPS(y) + COV_DIAG_CLIPS(t);
    OBSERVE("cov_add_noise", "x", x);
    OBSERVE("cov_add_noise", "y", y);
    OBSERVE("cov_add_noise", "t", t);
    OBSERVE("cov_add_noise", "xy", xy);
    /* The off-diagonal entries come from A P Aᵀ, which may leave them just outside. */
    clipped += COV_OFF_CLIPS(xy) + COV_OFF_CLIPS(p->xt) + COV_OFF_CLIPS(p->yt);
    p->xx = cov_sat_diag(x);
    p->yy = cov_sat_diag(y);
    p->tt = cov_sat_diag(t);
    p->xy = cov_sat_off(xy);
    p->xt = cov_sat_off(p->xt);
    p->yt = cov_sat_off(p->yt);
    return clipped;
}

uint32_t cov_isqrt_floor(uint64_t m)
{
    uint32_t r = 0;
    int b;
    /* Digit by digit from the top: keep each bit whose square still fits under m. */
    for (b = 30; b >= 0; b--) {
        uint32_t t = r | ((uint32_t)1 << b);
        if ((uint64_t)t * t <= m) {
            r = t;
        }
    }
    return r;
}

int32_t cov_minor_guarded(int32_t pii, int32_t pjj, int32_t pij)
{
    int64_t prod = (int64_t)pii * pjj;
    int32_t mag = pij < 0 ? -pij : pij; /* |pij| <= P_MAX: no overflow */
    uint32_t r;
    int32_t g;
    if ((int64_t)pij * pij <= prod) {
        return pij;
    }
    r = cov_isqrt_floor((uint64_t)prod);
    /* Neither test below ever acts: floor(sqrt(prod))^2 <= prod < pij^2, so r < |pij|.  They
     * make the contract hold whatever the square root returns, so that the guard's proofs
     * need only its range (CBMC cannot carry the squares, and WP has no loop invariant of
     * the digit method: contracts.h, ENSURES_WP); tests/test_ekf_psd.py checks r bit for bit. */
    g = r > (uint32_t)mag ? mag : (int32_t)r;
    g = pij < 0 ? -g : g;
    if ((int64_t)g * g > prod) {
        g = 0;
    }
    return g;
}

int cov_guard_minors(cov_t *p)
{
    const int32_t xy = p->xy, xt = p->xt, yt = p->yt;
    p->xy = cov_minor_guarded(p->xx, p->yy, xy);
    p->xt = cov_minor_guarded(p->xx, p->tt, xt);
    p->yt = cov_minor_guarded(p->yy, p->tt, yt);
    return (p->xy != xy) + (p->xt != xt) + (p->yt != yt);
}
