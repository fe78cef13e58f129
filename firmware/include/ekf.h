/*
 * ekf.h - the 3-state extended Kalman filter of ch. 10.
 *
 * State x = (x, y, theta) (10.5) in Q_POS, Q_POS, Q_ANGLE; the odometry increments are the
 * control input (10.6).  Every equation is implemented in exactly one function:
 *
 *   (10.8)         ekf_predict_state   x' = x - dx sin th + dy cos th, y' = y + dx cos th + dy sin th,
 *                                      th' = th + dth   (th = theta_{k-1})
 *   (10.11)        ekf_jacobian        A13 = -dx cos th - dy sin th, A23 = -dx sin th + dy cos th
 *   (4.8)          cov_propagate       P⁻ = A P Aᵀ  (generated straight-line code, matrix_gen.c),
 *                                      deferred: see below
 *   (10.12-10.15)  ekf_process_noise   v_fwd, v_lat, v_th = c_fwd, c_lat, c_head * Delta s in the
 *                                      robot's frame, rotated into the field's (the default):
 *                                      Q_xx = v_fwd c^2 + v_lat s^2, Q_yy = v_fwd s^2 + v_lat c^2,
 *                                      Q_xy = (v_fwd - v_lat) s c, Q_thth = v_th; or, with
 *                                      Q_MODEL=thesis, (10.13)/(10.14) as written:
 *                                      f_x = v_x |cos th| + v_y |sin th|, f_y = v_x |sin th| + v_y |cos th|
 *                                      (v_x = v_fwd, v_y = v_lat), no Q_xy
 *   (10.19)        ekf_predict         Q = diag(v_max) on a collision (v_max = P_MAX)
 *   (4.9-4.11)     ekf_correct_scalar  S = P_ii + R_i, K = P e_i / S, x += K nu, P -= K P_i.
 *   (10.4)         ekf_correct_scalar  the heading innovation is wrapped (angle_diff) and the
 *                                      corrected heading normalised (angle_normalize)
 *   Table 10.1     ekf_correct_compass (H = (0 0 1)), ekf_correct_pose (H = I, local/global vision)
 *
 * With diagonal R the joint update of Table 10.1 equals the sequential scalar updates in
 * x, y, theta order (the reference checks this against the joint matrix form), except when
 * the x and y updates carry the heading across z_theta +- pi: the sequential theta step wraps
 * its innovation against the heading after them, the joint form against the prior one, and
 * the two differ by 2 pi (9.3 mm and 6.5 mrad in tests/test_ekf.py's example; the order is
 * kept, docs/decisions.md).
 *
 * Process noise (10.12-10.15): the thesis's "Varianz in X- und Y-Richtung bezgl. dem
 * Koordinatensystem des Roboters" transformed into the field's frame.  A variance rotates
 * with cos^2, sin^2 and gains a covariance; (10.13)/(10.14) use |cos|, |sin| and none.  The
 * default is the rotation, the literal formula a build option (Q_MODEL=thesis); both give the
 * same Q at the axis-parallel headings at which the thesis fitted its constants, which is why
 * c_fwd is its c_x and c_lat its c_y (docs/decisions.md derives both and the assignment).
 * The constants in use are c_fwd, c_lat, c_head of ranges.toml: 10.16-10.18, or with
 * Q_PARAMS=slip those fitted to the simulator's wheel-slip truth (robust/fit_noise.py).
 *
 * Accumulation (10.5): the per-tick terms can be below one LSB of Q_COV, so the distance
 * travelled is accumulated, as encoder pulses (exact), until c_fwd * Delta s reaches
 * K_NOISE_FLUSH_LSB LSBs (K_NOISE_FLUSH_PULSES), and then added to P; it is also added
 * before every correction (ekf_flush_cov), so that a fix meets the noise accrued until
 * now.  Delta s is the distance travelled by both wheels, |d_l| + |d_r|; c_* are per metre
 * of Delta s (docs/decisions.md).
 *
 * The covariance's prediction (4.8) is deferred for the same reason: one tick's change of
 * P, such as A13 P_tt for P_xt, is often below half an LSB of Q_COV and rounded away every
 * tick, which makes P too small (docs/robustness.md, consistency run).  The A of (10.11)
 * differ from I only in A13, A23, so the product of several is A with those entries summed:
 * the prediction sums them (a13_sum, a23_sum) and P is propagated once, exactly as by the
 * ticks one by one, at a noise flush, a collision, before a correction, or when a sum
 * exceeds K_JACOBIAN_SUM_LIMIT.  The noise of the interval is added after it, as before.
 *
 * Delayed fixes (4.2.2, 10.6): a fix taken L ms ago is moved to now by the odometry of those
 * L ms (latency.h), but it says nothing about the process noise of that window, which the
 * truth has and the odometry has not.  Its update therefore uses the covariance of the pose
 * when the fix was taken, P - Q_L (Q_L = 10.12-10.15 for the window's pulses, at the current
 * heading, its covariance included), and adds Q_L back afterwards (ekf_correct_pose).
 * Without this, the filter treats the window's noise as observed (docs/robustness.md,
 * consistency run).
 *
 * Additions to the thesis, each bounding a hazard that the proofs exposed:
 *  - the pose estimate is clamped into the field plus K_FIELD_MARGIN (POSE_X, POSE_Y);
 *  - an innovation with nu^2 > gate^2 S is rejected (EKF_REJECT_GATE); after
 *    K_GATE_RESET_COUNT global-vision fixes gated in all three components in a row P is
 *    re-inflated to P_MAX; of the vision fixes with some component gated and some passing,
 *    K_HEADING_RESET_COUNT in a row with the heading gated re-inflate the heading's variance
 *    alone, K_POSITION_RESET_COUNT in a row with x or y gated the position's alone (a wall push
 *    turns the odometry heading, or drives its position on, while the robot stands, and the
 *    components that pass would keep the full relocalisation from ever acting);
 *  - the gain is clamped to K_MAX and each scalar correction to DX_MAX (ranges.toml): the
 *    largest a positive semi-definite P gives.  What the proofs show of P is the box of
 *    COV_OK, not that P is PSD; a box holds indefinite matrices too, whose gain
 *    |P_ji| / (P_ii + R_i) reaches P_MAX / R_MIN (1.3e4, beyond Q_GAIN's +-128 at Q24), so
 *    the clamps are real guards that keep the gain and the step in their formats whatever P
 *    is, and the proofs rely on them.  That they never act and that P stays PSD within one
 *    step's rounding is measured, not proved (tests/test_ekf_psd.py, the soak's
 *    stats.clipped_gain / clipped_step and smallest eigenvalue: docs/robustness.md);
 *  - P is saturated into its invariant (cov.h); every saturation that acts is counted;
 *  - rounding can leave P with a negative 2x2 principal minor even from a PSD P (a
 *    counterexample through ekf_correct_scalar: tests/test_ekf_psd.py), so the tick restores
 *    P_ij^2 <= P_ii P_jj after the prediction and after the corrections (cov_guard_minors,
 *    counted in stats.guarded_minors).  Proved of the guard: its result has every 2x2 minor
 *    >= 0 (WP, frama-c/wp-cov: a product against a product, out of CBMC's reach), and it
 *    keeps COV_OK, the diagonal, and moves entries only toward 0 (CBMC).  The 3x3 determinant
 *    is not guarded: PSD itself stays a measurement.
 */
#ifndef IQP_EKF_H
#define IQP_EKF_H

#include <stdint.h>

#include "angle.h"
#include "contracts.h"
#include "cov.h"
#include "odometry.h"
#include "ranges.h"

typedef struct {
    int32_t x_m, y_m; /* Q_POS */
    angle_t theta;    /* Q_ANGLE, normalised */
} pose_t;

#define POSE_OK(p)                                                                          \
    (IN_RANGE(POSE_X, (p)->x_m) && IN_RANGE(POSE_Y, (p)->y_m) && 0 <= (p)->theta &&         \
     (p)->theta < ANGLE_TURN)

/* A latency-compensated fix (what the corrections accept). */
#define MEAS_OK(z)                                                                          \
    (IN_RANGE(MEAS_X, (z)->x_m) && IN_RANGE(MEAS_Y, (z)->y_m) && 0 <= (z)->theta &&         \
     (z)->theta < ANGLE_TURN)

/* Which fix a correction uses; the R of ch. 9 belongs to the sensor. */
#define EKF_SENSOR_COMPASS 0
#define EKF_SENSOR_LOCAL_VISION 1
#define EKF_SENSOR_GLOBAL_VISION 2

/* Results of a scalar correction. */
#define EKF_ACCEPTED 0
#define EKF_REJECT_GATE 1

typedef struct {
    uint32_t predictions, propagations, noise_flushes, collisions;
    uint32_t accepted, gated, relocalisations, heading_relocalisations, position_relocalisations;
    uint32_t clipped_cov, clipped_gain, clipped_step, clamped_pose;
    uint32_t guarded_minors; /* entries cov_guard_minors moved (control.c, after each stage) */
} ekf_stats_t;

typedef struct {
    pose_t x;
    cov_t p;
    uint32_t noise_pulses_l, noise_pulses_r; /* pulses since the last noise flush (10.5) */
    int32_t a13_sum, a23_sum;                /* Jacobian (10.11) not yet applied to P, Q_TRIG */
    uint16_t gv_gated_run;                   /* global-vision fixes gated in a row */
    uint16_t th_gated_run;                   /* vision fixes with only the heading gated, in a row */
    uint16_t pos_gated_run;                  /* vision fixes with the position gated, heading passing */
    ekf_stats_t stats;
} ekf_t;

/* The invariant of the filter between ticks (proven to be kept by every tick). */
#define EKF_OK(f)                                                                           \
    (POSE_OK(&(f)->x) && COV_OK(&(f)->p) && IN_RANGE(NOISE_PULSES, (f)->noise_pulses_l) &&  \
     IN_RANGE(NOISE_PULSES, (f)->noise_pulses_r) &&                                         \
     (f)->noise_pulses_l + (f)->noise_pulses_r < (uint32_t)K_NOISE_FLUSH_PULSES &&          \
     ABS_LE((f)->a13_sum, K_JACOBIAN_SUM_LIMIT) && ABS_LE((f)->a23_sum, K_JACOBIAN_SUM_LIMIT) && \
     (f)->gv_gated_run < K_GATE_RESET_COUNT && (f)->th_gated_run < K_HEADING_RESET_COUNT &&      \
     (f)->pos_gated_run < K_POSITION_RESET_COUNT)

/* Start at pose x0 with diagonal variances (Q_COV) var_pos (x and y) and var_theta. */
void ekf_init(ekf_t *f, const pose_t *x0, int32_t var_pos, int32_t var_theta)
    REQUIRES(VALID(f) && VALID(x0) && POSE_OK(x0))
    REQUIRES(IN_RANGE(COV_DIAG, var_pos) && IN_RANGE(COV_DIAG, var_theta))
    ASSIGNS(*f)
    ENSURES(EKF_OK(f));

/* (10.8) with th = theta_{k-1} given as s = sin th, c = cos th (Q_TRIG).  Writes the
 * field-frame motion of this step (for the latency buffer) to *mx, *my; the heading change
 * is d->dtheta. */
void ekf_predict_state(pose_t *x, const odo_delta_t *d, int32_t s, int32_t c, int32_t *mx,
                       int32_t *my)
    REQUIRES(VALID(x) && VALID(d) && VALID(mx) && VALID(my) && POSE_OK(x) && ODO_STEP_OK(d))
    REQUIRES(IN_RANGE(TRIG, s) && IN_RANGE(TRIG, c))
    ASSIGNS(*x, *mx, *my)
    ENSURES(POSE_OK(x) && IN_RANGE(TICK_MOTION, *mx) && IN_RANGE(TICK_MOTION, *my));

/* (10.11) at th = theta_{k-1}; results in Q_TRIG (m per radian of heading). */
void ekf_jacobian(const odo_delta_t *d, int32_t s, int32_t c, int32_t *a13, int32_t *a23)
    REQUIRES(VALID(d) && VALID(a13) && VALID(a23) && ODO_STEP_OK(d))
    REQUIRES(IN_RANGE(TRIG, s) && IN_RANGE(TRIG, c))
    ASSIGNS(*a13, *a23)
    ENSURES(IN_RANGE(JACOBIAN, *a13) && IN_RANGE(JACOBIAN, *a23));

/* Delta s of the accumulated pulses, in Q_POS. */
int32_t ekf_noise_ds(uint32_t pulses_l, uint32_t pulses_r)
    REQUIRES(IN_RANGE(NOISE_PULSES, pulses_l) && IN_RANGE(NOISE_PULSES, pulses_r))
    ENSURES(IN_RANGE(NOISE_DS, RESULT));

/* The process noise of a distance: Q's variances and its one covariance (Q_COV). */
typedef struct {
    int32_t xx, yy, tt, xy;
} ekf_noise_t;

/* (10.12-10.15): Q for a distance ds (Q_POS) at heading sin/cos s, c (see the top of this
 * file; xy is 0 with Q_MODEL=thesis). */
void ekf_process_noise(int32_t ds_m, int32_t s, int32_t c, ekf_noise_t *q)
    REQUIRES(IN_RANGE(NOISE_DS, ds_m) && IN_RANGE(TRIG, s) && IN_RANGE(TRIG, c) && VALID(q))
    ASSIGNS(*q)
    ENSURES(IN_RANGE(NOISE_Q, q->xx) && IN_RANGE(NOISE_Q, q->yy) && IN_RANGE(NOISE_Q, q->tt))
    ENSURES(IN_RANGE(NOISE_QXY, q->xy));

/* P brought up to date: the deferred prediction (4.8 with the summed Jacobian), then the
 * process noise of the pulses accumulated since the last flush (10.5, 10.12-10.15 at the
 * current heading); both accumulators emptied.  Called before every correction. */
void ekf_flush_cov(ekf_t *f)
    REQUIRES(VALID(f) && EKF_OK(f))
    ASSIGNS(*f)
    ENSURES(EKF_OK(f) && f->noise_pulses_l == 0 && f->noise_pulses_r == 0)
    ENSURES(f->a13_sum == 0 && f->a23_sum == 0)
    ENSURES(f->x.x_m == OLD(f->x.x_m) && f->x.y_m == OLD(f->x.y_m) && f->x.theta == OLD(f->x.theta))
    ENSURES(f->gv_gated_run == OLD(f->gv_gated_run) && f->th_gated_run == OLD(f->th_gated_run))
    ENSURES(f->pos_gated_run == OLD(f->pos_gated_run));

/* One prediction step: state, Jacobian, A P Aᵀ, process noise or the collision branch.
 * Writes this step's field-frame motion to *motion (for the latency buffer). */
void ekf_predict(ekf_t *f, const odo_delta_t *d, int collision, pose_t *motion)
    REQUIRES(VALID(f) && VALID(d) && VALID(motion) && EKF_OK(f) && ODO_STEP_OK(d))
    ASSIGNS(*f, *motion)
    ENSURES(EKF_OK(f))
    ENSURES(IN_RANGE(TICK_MOTION, motion->x_m) && IN_RANGE(TICK_MOTION, motion->y_m))
    ENSURES(IN_RANGE(ODO_DTHETA, motion->theta));

/* (4.9-4.11) for one component (0 = x, 1 = y, 2 = theta) with measurement z in that
 * component's format (an x/y fix in MEAS_X/MEAS_Y, a heading normalised) and variance r. */
int ekf_correct_scalar(ekf_t *f, int axis, int32_t z, int32_t r)
    REQUIRES(VALID(f) && EKF_OK(f) && 0 <= axis && axis <= 2)
    REQUIRES(IMPLIES(axis == 0, IN_RANGE(MEAS_X, z)) && IMPLIES(axis == 1, IN_RANGE(MEAS_Y, z)))
    REQUIRES(IMPLIES(axis == 2, 0 <= z && z < ANGLE_TURN))
    REQUIRES(K_R_MIN <= r && r <= K_R_MAX + LAT_R_EXTRA_MAX)
    ASSIGNS(*f)
    ENSURES(POSE_OK(&f->x) && COV_OK(&f->p))
    ENSURES(f->noise_pulses_l == OLD(f->noise_pulses_l) && f->noise_pulses_r == OLD(f->noise_pulses_r))
    ENSURES(f->a13_sum == OLD(f->a13_sum) && f->a23_sum == OLD(f->a23_sum))
    ENSURES(f->gv_gated_run == OLD(f->gv_gated_run) && f->th_gated_run == OLD(f->th_gated_run))
    ENSURES(f->pos_gated_run == OLD(f->pos_gated_run))
    ENSURES(RESULT == EKF_ACCEPTED || RESULT == EKF_REJECT_GATE);

/* Table 10.1, compass: z = (theta), H = (0 0 1), R = sigma_compass^2 + r_extra; the noise
 * accrued so far is flushed first (its latency is 0, ranges.toml lat_compass_ms). */
int ekf_correct_compass(ekf_t *f, angle_t z, int32_t r_extra)
    REQUIRES(VALID(f) && EKF_OK(f) && 0 <= z && z < ANGLE_TURN && IN_RANGE(LAT_R_EXTRA, r_extra))
    ASSIGNS(*f)
    ENSURES(EKF_OK(f))
    ENSURES(RESULT == EKF_ACCEPTED || RESULT == EKF_REJECT_GATE);

/* Table 10.1, local or global vision: z = (x, y, theta), H = I, R = diag(sigma^2) of the
 * sensor (ch. 9) + r_extra (latency spread).  lat_pulses: the encoder pulses (left, right)
 * of the latency window, whose process noise the update leaves out of P (see the top of
 * this file).  Returns a bit mask of the gated components (bit 0 x, 1 y, 2 theta).  Then the
 * relocalisations of the top of this file: a run of global-vision fixes gated in all three
 * components re-inflates P, a run of vision fixes with only the heading gated P_thth, one
 * with a gated position and a passing heading P_xx, P_yy. */
int ekf_correct_pose(ekf_t *f, int sensor, const pose_t *z, const int32_t r_extra[3],
                     const uint32_t lat_pulses[2])
    REQUIRES(VALID(f) && EKF_OK(f) && VALID(z) && MEAS_OK(z) && VALID_ARRAY(r_extra, 3))
    REQUIRES(VALID_ARRAY(lat_pulses, 2) && IN_RANGE(NOISE_PULSES, lat_pulses[0]) &&
             IN_RANGE(NOISE_PULSES, lat_pulses[1]))
    REQUIRES(sensor == EKF_SENSOR_LOCAL_VISION || sensor == EKF_SENSOR_GLOBAL_VISION)
    REQUIRES(IN_RANGE(LAT_R_EXTRA, r_extra[0]) && IN_RANGE(LAT_R_EXTRA, r_extra[1]) &&
             IN_RANGE(LAT_R_EXTRA, r_extra[2]))
    ASSIGNS(*f)
    ENSURES(EKF_OK(f))
    ENSURES(0 <= RESULT && RESULT <= 7);

#endif /* IQP_EKF_H */
