/* EKF correction of one component (4.9-4.11, 10.4): innovation, gate, gain, state and covariance update keep the invariant. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    ekf_t *f;
    int axis;
    int32_t z, r;
    ekf_correct_scalar(f, axis, z, r);
}
