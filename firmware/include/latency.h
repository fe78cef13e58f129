/*
 * latency.h - latency compensation by extrapolation of the observation (4.2.2, 10.6).
 *
 * A fix that arrives now was taken L ms ago.  The firmware keeps, for each of the last
 * K_LAT_BUF_LEN ticks, the running sum of the motion its predictions made (not of the
 * estimates themselves: a correction in between is not motion), and moves the fix by the
 * motion of the last L ticks:
 *
 *     z' = z + (S_now - S_{now-L})            (heading: normalised)
 *
 * The latency varies by +-J ms (82 +- 3 ms for global vision, 9.3.1); the variance of the
 * fix is widened by the motion inside that spread (10.6):
 *
 *     R' = R + ((S_{now-L+J} - S_{now-L-J}) / 2)^2      per component.
 *
 * It also keeps the running sums of each wheel's encoder pulses (|dn|), whose differences
 * give the process noise of the window (ekf_correct_pose, ekf.h).
 *
 * The buffer holds K_LAT_BUF_LEN = largest latency + spread + 1 entries (ranges.toml).
 * Until it has filled after start-up, the oldest entry stands in for older ones.
 * The sums wrap modulo 2^32; their differences over the buffer are exact.
 */
#ifndef IQP_LATENCY_H
#define IQP_LATENCY_H

#include <stdint.h>

#include "contracts.h"
#include "ekf.h"
#include "ranges.h"

typedef struct {
    uint32_t sx[K_LAT_BUF_LEN], sy[K_LAT_BUF_LEN], st[K_LAT_BUF_LEN];
    uint32_t nl[K_LAT_BUF_LEN], nr[K_LAT_BUF_LEN]; /* pulses of each wheel, |dn| */
    uint16_t head; /* index of the newest entry */
    uint16_t fill; /* entries written, at most K_LAT_BUF_LEN */
} lat_buf_t;

#define LAT_OK(b) ((b)->head < K_LAT_BUF_LEN && 1 <= (b)->fill && (b)->fill <= K_LAT_BUF_LEN)

void lat_init(lat_buf_t *b)
    REQUIRES(VALID(b))
    ASSIGNS(*b)
    ENSURES(LAT_OK(b));

/* Append this tick's predicted motion (field frame; heading change) and its encoder pulses
 * (|dn_l|, |dn_r|). */
void lat_push(lat_buf_t *b, const pose_t *motion, uint32_t pulses_l, uint32_t pulses_r)
    REQUIRES(VALID(b) && VALID(motion) && LAT_OK(b))
    REQUIRES(pulses_l <= K_ENC_DELTA_MAX && pulses_r <= K_ENC_DELTA_MAX)
    REQUIRES(IN_RANGE(TICK_MOTION, motion->x_m) && IN_RANGE(TICK_MOTION, motion->y_m))
    REQUIRES(IN_RANGE(ODO_DTHETA, motion->theta))
    ASSIGNS(*b)
    ENSURES(LAT_OK(b));

/* The motion of the last `ticks` ticks (clipped to what the buffer holds). */
void lat_motion(const lat_buf_t *b, uint16_t ticks, pose_t *m)
    REQUIRES(VALID(b) && VALID(m) && LAT_OK(b))
    ASSIGNS(*m)
    ENSURES(IN_RANGE(LAT_MOTION, m->x_m) && IN_RANGE(LAT_MOTION, m->y_m))
    ENSURES(IN_RANGE(LAT_TURN, m->theta));

/* (10.6): the fix z taken latency_ms ago (+- jitter_ms), moved to now, with the variance
 * widening r_extra (Q_COV) per component, and each wheel's encoder pulses in those
 * latency_ms ticks (for the window's process noise, ekf_correct_pose).  z must be a
 * validated fix on the field. */
void lat_compensate(const lat_buf_t *b, uint16_t latency_ms, uint16_t jitter_ms,
                    const pose_t *z, pose_t *z_now, int32_t r_extra[3], uint32_t pulses[2])
    REQUIRES(VALID(b) && LAT_OK(b) && VALID(z) && VALID(z_now) && VALID_ARRAY(r_extra, 3))
    REQUIRES(VALID_ARRAY(pulses, 2))
    REQUIRES((uint32_t)latency_ms + jitter_ms < K_LAT_BUF_LEN && jitter_ms <= latency_ms)
    REQUIRES(jitter_ms <= K_LAT_JITTER_MAX_MS)
    REQUIRES(0 <= z->x_m && z->x_m <= K_FIELD_X && 0 <= z->y_m && z->y_m <= K_FIELD_Y)
    REQUIRES(0 <= z->theta && z->theta < ANGLE_TURN)
    ASSIGNS(*z_now, r_extra[0], r_extra[1], r_extra[2], pulses[0], pulses[1])
    ENSURES(MEAS_OK(z_now))
    ENSURES(IN_RANGE(NOISE_PULSES, pulses[0]) && IN_RANGE(NOISE_PULSES, pulses[1]))
    ENSURES(IN_RANGE(LAT_R_EXTRA, r_extra[0]) && IN_RANGE(LAT_R_EXTRA, r_extra[1]) &&
            IN_RANGE(LAT_R_EXTRA, r_extra[2]));

#endif /* IQP_LATENCY_H */
