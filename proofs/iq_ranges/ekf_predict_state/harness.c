/* EKF state prediction (10.8): the pose stays in the field plus margin, the heading normalised. */
#include "ekf.h"

void harness(void);

void harness(void)
{
    pose_t *x;
    const odo_delta_t *d;
    int32_t s, c;
    int32_t *mx, *my;
    ekf_predict_state(x, d, s, c, mx, my);
}
