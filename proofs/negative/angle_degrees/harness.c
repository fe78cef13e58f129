/* NEGATIVE: the EKF state prediction (10.8) with the heading in degrees in IQ24, as the
 * thesis stores it (10.7).  Must fail: the normalised heading of a robot turning right from
 * 0 deg is 359.x deg, which IQ24 cannot hold (its range ends at 128). */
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
