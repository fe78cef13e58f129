/* Latency compensation (10.6): a validated fix moved to now is an EKF-ready measurement; the variance widening within LAT_R_EXTRA; the window's pulses within NOISE_PULSES. */
#include "latency.h"

void harness(void);

void harness(void)
{
    const lat_buf_t *b;
    uint16_t lat, jit;
    const pose_t *z;
    pose_t *zn;
    int32_t *r;
    uint32_t *pulses;
    lat_compensate(b, lat, jit, z, zn, r, pulses);
}
