/*
 * cov.h - the EKF's covariance: symmetric by construction, bounded by P_MAX.
 *
 * P is stored as its six distinct entries, so it is exactly symmetric whatever the rounding.
 * Invariant (COV_OK), kept by every operation that changes P and proven for each of them:
 *   0 <= P_ii <= P_MAX  and  -P_MAX <= P_ij <= P_MAX,
 * with P_MAX = K_P_MAX from ranges.toml (also the collision noise v_max of 10.19).
 * Entries are in Q_COV; units m^2 (xx, xy, yy), m rad (xt, yt), rad^2 (tt).
 */
#ifndef IQP_COV_H
#define IQP_COV_H

#include <stdint.h>

#include "contracts.h"
#include "ranges.h"

typedef struct {
    int32_t xx, xy, xt, yy, yt, tt;
} cov_t;

#define COV_OK(p)                                                                           \
    (IN_RANGE(COV_DIAG, (p)->xx) && IN_RANGE(COV_DIAG, (p)->yy) &&                         \
     IN_RANGE(COV_DIAG, (p)->tt) && IN_RANGE(COV_OFF, (p)->xy) &&                          \
     IN_RANGE(COV_OFF, (p)->xt) && IN_RANGE(COV_OFF, (p)->yt))

/* The 2x2 principal minors of P non-negative: P_ij^2 <= P_ii P_jj for each pair i != j, in
 * exact 64-bit integers (|P| <= P_MAX < 2^31, so each product fits).  What the gain clamp's
 * derivation assumes (ekf.h, K_MAX: |P_ji| <= sqrt(P_ii P_jj)); with the non-negative diagonal
 * of COV_OK it is the "at least" form of positive semi-definiteness (the 3x3 determinant is
 * not included: docs/decisions.md).  Rounding can break it (from a PSD P, a y update leaves
 * P_xx P_tt - P_xt^2 = -834 LSB^2: tests/test_ekf_psd.py's counterexample), so the tick
 * restores it with cov_guard_minors after the prediction and after the corrections. */
#define COV_MINOR_OK(pii, pjj, pij) ((int64_t)(pij) * (pij) <= (int64_t)(pii) * (pjj))
#define COV_MINORS_OK(p)                                                                    \
    (COV_MINOR_OK((p)->xx, (p)->yy, (p)->xy) && COV_MINOR_OK((p)->xx, (p)->tt, (p)->xt) &&  \
     COV_MINOR_OK((p)->yy, (p)->tt, (p)->yt))

/* After the prediction product and before the noise is added (slightly wider). */
#define COV_PRED_OK(p)                                                                      \
    (IN_RANGE(COV_PRED, (p)->xx) && IN_RANGE(COV_PRED, (p)->yy) &&                         \
     IN_RANGE(COV_PRED, (p)->tt) && IN_RANGE(COV_PRED, (p)->xy) &&                         \
     IN_RANGE(COV_PRED, (p)->xt) && IN_RANGE(COV_PRED, (p)->yt))

/* Saturation into the invariant: diagonal entries to [0, P_MAX], others to [-P_MAX, P_MAX]. */
int32_t cov_sat_diag(int64_t v)
    ENSURES(IN_RANGE(COV_DIAG, RESULT))
    ENSURES(IMPLIES(COV_DIAG_MIN <= v && v <= COV_DIAG_MAX, RESULT == v));

int32_t cov_sat_off(int64_t v)
    ENSURES(IN_RANGE(COV_OFF, RESULT))
    ENSURES(IMPLIES(COV_OFF_MIN <= v && v <= COV_OFF_MAX, RESULT == v));

/* 1 if v lies outside the diagonal (off-diagonal) invariant range: the saturation acts. */
#define COV_DIAG_CLIPS(v) ((v) < COV_DIAG_MIN || (v) > COV_DIAG_MAX)
#define COV_OFF_CLIPS(v) ((v) < COV_OFF_MIN || (v) > COV_OFF_MAX)

/* P + Q, saturated (4.8: the "+ Q" of the prediction, 10.12/10.19): Q's variances qx, qy,
 * qt and its one covariance qxy (of x and y: the rotated process noise, ekf.h; 0 for the
 * collision's diagonal v_max).  Returns how many entries the saturation changed. */
int cov_add_noise(cov_t *p, int32_t qx, int32_t qy, int32_t qt, int32_t qxy)
    REQUIRES(VALID(p) && COV_PRED_OK(p))
    REQUIRES(IN_RANGE(COV_DIAG, qx) && IN_RANGE(COV_DIAG, qy) && IN_RANGE(COV_DIAG, qt))
    REQUIRES(IN_RANGE(COV_OFF, qxy))
    ASSIGNS(*p)
    ENSURES(COV_OK(p) && 0 <= RESULT && RESULT <= 6);

/* v between 0 and old (inclusive), on old's side: the guard only shrinks an entry. */
#define COV_TOWARD_ZERO(v, old) ((old) >= 0 ? 0 <= (v) && (v) <= (old) : (old) <= (v) && (v) <= 0)

/* floor(sqrt(m)), bit by bit (31 steps): only the guard's rare case calls it.  The range is
 * a bit-level fact (CBMC: iq_ranges/cov_isqrt_floor; WP's hypothesis); that the result is the
 * floor of the root is tested (tests/test_ekf_psd.py), not proved, and the guard does not
 * rely on it (cov_minor_guarded). */
uint32_t cov_isqrt_floor(uint64_t m)
    ENSURES_BITS(RESULT < (UINT32_C(1) << 31));

/* One pair of the guard: p_ij itself if its minor p_ii p_jj - p_ij^2 is >= 0, else
 * sign(p_ij) floor(sqrt(p_ii p_jj)), the entry of largest magnitude with a minor >= 0. */
int32_t cov_minor_guarded(int32_t pii, int32_t pjj, int32_t pij)
    REQUIRES(IN_RANGE(COV_DIAG, pii) && IN_RANGE(COV_DIAG, pjj) && IN_RANGE(COV_OFF, pij))
    ENSURES(COV_TOWARD_ZERO(RESULT, pij))
    ENSURES_WP(IMPLIES(COV_MINOR_OK(pii, pjj, pij), RESULT == pij))
    ENSURES_WP(COV_MINOR_OK(pii, pjj, RESULT));

/* The guard of the minors: each off-diagonal entry with P_ij^2 > P_ii P_jj is moved toward 0
 * (cov_minor_guarded); the diagonal is not changed, so the three pairs are independent.
 * Returns how many entries it changed (stats.guarded_minors).  The tick calls it after the
 * prediction and after the corrections (control.c). */
int cov_guard_minors(cov_t *p)
    REQUIRES(VALID(p) && COV_OK(p))
    ASSIGNS(*p)
    ENSURES(COV_OK(p) && 0 <= RESULT && RESULT <= 3)
    ENSURES(p->xx == OLD(p->xx) && p->yy == OLD(p->yy) && p->tt == OLD(p->tt))
    ENSURES(COV_TOWARD_ZERO(p->xy, OLD(p->xy)) && COV_TOWARD_ZERO(p->xt, OLD(p->xt)))
    ENSURES(COV_TOWARD_ZERO(p->yt, OLD(p->yt)))
    ENSURES_WP(COV_MINORS_OK(p));

#endif /* IQP_COV_H */
