/* odo_step: the configured model. */
#include "odometry.h"

void harness(void);

void harness(void)
{
    int16_t dn_l, dn_r;
    odo_delta_t *out;
    odo_step(dn_l, dn_r, out);
}
