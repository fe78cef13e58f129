/* The Jacobian of 10.11: A13, A23 within JACOBIAN. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    const odo_delta_t *d;
    int32_t s, c;
    int32_t *a13, *a23;
    ekf_jacobian(d, s, c, a13, a23);
}
