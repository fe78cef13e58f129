/* The odometry step, arc model (3.1): increments within their ranges. */
#include "odometry.h"

void harness(void);

void harness(void)
{
    int16_t dn_l, dn_r;
    odo_delta_t *out;
    odo_step_arc(dn_l, dn_r, out);
}
