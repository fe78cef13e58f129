/* odo_wheel_distance (3.2.1): a validated pulse change gives a wheel distance in WHEEL_STEP. */
#include "odometry.h"

void harness(void);

void harness(void)
{
    int16_t dn;
    int wheel;
    odo_wheel_distance(dn, wheel);
}
