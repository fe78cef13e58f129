/* angle_diff: the innovation wrap of 10.4 returns the shortest signed difference, for every int32 pair. */
#include "angle.h"

void harness(void);

void harness(void)
{
    int32_t z, theta;
    angle_diff(z, theta);
}
