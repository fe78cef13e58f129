/* lat_push: one tick's motion into the ring buffer (10.6). */
#include "latency.h"

void harness(void);

void harness(void)
{
    lat_buf_t *b;
    const pose_t *m;
    lat_push(b, m);
}
