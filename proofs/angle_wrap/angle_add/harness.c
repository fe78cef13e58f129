/* angle_add: normalise(theta + delta) for every int32 pair, the sum in 64 bits. */
#include "angle.h"

void harness(void);

void harness(void)
{
    int32_t theta, delta;
    angle_add(theta, delta);
}
