/* odo_update: any raw counters to validated increments (input validation composed with the step). */
#include "odometry.h"

void harness(void);

void harness(void)
{
    odo_enc_t *e;
    uint16_t raw_l, raw_r;
    odo_delta_t *out;
    odo_update(e, raw_l, raw_r, out);
}
