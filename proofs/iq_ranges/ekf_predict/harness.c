/* EKF prediction (10.8, 10.11, 4.8, 10.12-10.19 with the accumulation of 10.5 and the collision branch): the filter invariant holds after one step. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    ekf_t *f;
    const odo_delta_t *d;
    int collision;
    pose_t *motion;
    ekf_predict(f, d, collision, motion);
}
