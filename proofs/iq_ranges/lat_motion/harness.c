/* lat_motion: the motion inside the latency, within LAT_MOTION / LAT_TURN. */
#include "latency.h"

void harness(void);

void harness(void)
{
    const lat_buf_t *b;
    uint16_t ticks;
    pose_t *m;
    lat_motion(b, ticks, m);
}
