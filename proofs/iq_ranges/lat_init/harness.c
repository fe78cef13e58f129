/* lat_init: the latency buffer starts valid. */
#include "latency.h"

void harness(void);

void harness(void)
{
    lat_buf_t *b;
    lat_init(b);
}
