/* latency.c - latency compensation (4.2.2, 10.6); see latency.h. */
#include "latency.h"

#include "IQmathLib.h"
#include "fxp.h"
#include "observe.h"

void lat_init(lat_buf_t *b)
{
    uint16_t i;
    for (i = 0; i < K_LAT_BUF_LEN; i++) {
        b->sx[i] = 0;
        b->sy[i] = 0;
        b->st[i] = 0;
        b->nl[i] = 0;
        b->nr[i] = 0;
    }
    b->head = 0;
    b->fill = 1; /* the zero sums at start-up are the first entry */
}

/* sum + v modulo 2^32, for a signed v, without converting a negative value to unsigned
 * (defined in C, but a conversion CBMC's --conversion-check rightly flags as a hazard). */
static uint32_t add_mod(uint32_t sum, int32_t v)
{
    return v >= 0 ? sum + (uint32_t)v : sum - (uint32_t)(-(int64_t)v);
}

void lat_push(lat_buf_t *b, const pose_t *motion, uint32_t pulses_l, uint32_t pulses_r)
{
    uint16_t next = (uint16_t)(b->head + 1u == K_LAT_BUF_LEN ? 0u : b->head + 1u);
    b->sx[next] = add_mod(b->sx[b->head], motion->x_m);
    b->sy[next] = add_mod(b->sy[b->head], motion->y_m);
    b->st[next] = add_mod(b->st[b->head], motion->theta);
    b->nl[next] = b->nl[b->head] + pulses_l;
    b->nr[next] = b->nr[b->head] + pulses_r;
    b->head = next;
    if (b->fill < K_LAT_BUF_LEN) {
        b->fill++;
    }
}

/* A difference of two sums as the signed value it is (|value| < 2^31 by the ranges),
 * without the implementation-defined uint32 -> int32 conversion. */
static int32_t wrapped_diff(uint32_t a, uint32_t b)
{
    uint32_t d = a - b;
    return d >= UINT32_C(0x80000000) ? -(int32_t)(~d) - 1 : (int32_t)d;
}

/* Index of the entry `ticks` ticks before the newest (clipped to the oldest). */
static uint16_t back(const lat_buf_t *b, uint16_t ticks)
{
    uint16_t n = ticks < b->fill ? ticks : (uint16_t)(b->fill - 1u);
    return (uint16_t)(b->head >= n ? b->head - n : b->head + K_LAT_BUF_LEN - n);
}

/* Motion between the entries `older` and `newer` ticks back (older >= newer).  It is the
 * sum of at most K_LAT_BUF_LEN - 1 pushed motions, each within one tick's range, so it lies
 * in LAT_MOTION / LAT_TURN by construction; the clamp guards the EKF against a corrupted
 * buffer (the proofs take the buffer's contents as arbitrary) and never acts otherwise
 * (tests/test_latency.py). */
static void motion_between(const lat_buf_t *b, uint16_t older, uint16_t newer, int32_t pos_max,
                           int32_t turn_max, pose_t *m)
{
    uint16_t i = back(b, older), j = back(b, newer);
    m->x_m = fx_clamp(wrapped_diff(b->sx[j], b->sx[i]), -pos_max, pos_max);
    m->y_m = fx_clamp(wrapped_diff(b->sy[j], b->sy[i]), -pos_max, pos_max);
    m->theta = fx_clamp(wrapped_diff(b->st[j], b->st[i]), -turn_max, turn_max);
}

void lat_motion(const lat_buf_t *b, uint16_t ticks, pose_t *m)
{
    motion_between(b, ticks, 0, LAT_MOTION_MAX, LAT_TURN_MAX, m);
    OBSERVE("lat_motion", "m.theta", m->theta);
}

/* Each wheel's encoder pulses in the last `ticks` ticks (clipped to what the buffer holds). */
static void pulses_back(const lat_buf_t *b, uint16_t ticks, uint32_t pulses[2])
{
    uint16_t i = back(b, ticks);
    /* At most `ticks` pushes of K_ENC_DELTA_MAX each; the limit guards against a corrupted
     * buffer, as in motion_between. */
    uint32_t lim = (uint32_t)ticks * K_ENC_DELTA_MAX;
    uint32_t l = b->nl[b->head] - b->nl[i], r = b->nr[b->head] - b->nr[i];
    pulses[0] = l < lim ? l : lim;
    pulses[1] = r < lim ? r : lim;
}

/* ((a / 2)^2) in Q_COV for a displacement a in Q(q), |a| <= LAT_SPREAD_MAX.  Squared as
 * |a| * |a| so that a non-relational analysis (Eva) also sees a result >= 0. */
static int32_t half_squared(int32_t a, int q)
{
    int32_t m = fx_abs(a);
    return fx_mul(m, q + 1, m, q + 1, Q_COV);
}

void lat_compensate(const lat_buf_t *b, uint16_t latency_ms, uint16_t jitter_ms,
                    const pose_t *z, pose_t *z_now, int32_t r_extra[3], uint32_t pulses[2])
{
    pose_t m, spread;
    /* One tick per millisecond (7.2.1). */
    lat_motion(b, latency_ms, &m);
    z_now->x_m = z->x_m + m.x_m;
    z_now->y_m = z->y_m + m.y_m;
    z_now->theta = angle_add(z->theta, m.theta);
    /* 2 jitter ticks of motion: at most LAT_SPREAD (the same guard as in lat_motion). */
    motion_between(b, (uint16_t)(latency_ms + jitter_ms), (uint16_t)(latency_ms - jitter_ms),
                   LAT_SPREAD_MAX, LAT_SPREAD_TURN_MAX, &spread);
    r_extra[0] = half_squared(spread.x_m, Q_POS);
    r_extra[1] = half_squared(spread.y_m, Q_POS);
    r_extra[2] = half_squared(spread.theta, Q_ANGLE);
    pulses_back(b, latency_ms, pulses);
    OBSERVE("lat_compensate", "z_now.theta", z_now->theta);
    OBSERVE("lat_compensate", "spread.x_m", spread.x_m);
    OBSERVE("lat_compensate", "spread.y_m", spread.y_m);
    OBSERVE("lat_compensate", "spread.theta", spread.theta);
    OBSERVE("lat_compensate", "r_extra[0..1]", r_extra[0]);
    OBSERVE("lat_compensate", "r_extra[0..1]", r_extra[1]);
    OBSERVE("lat_compensate", "r_extra[2]", r_extra[2]);
}
