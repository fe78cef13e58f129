/* lat_push: one tick's motion and encoder pulses into the ring buffer (10.6). */
#include "latency.h"

void harness(void);

void harness(void)
{
    lat_buf_t *b;
    const pose_t *m;
    uint32_t pulses_l, pulses_r;
    lat_push(b, m, pulses_l, pulses_r);
}
