/* NEGATIVE: angle_add with a 32-bit sum (mutation.json) at Q_ANGLE = 28. */
#include "angle.h"

void harness(void);

void harness(void)
{
    int32_t theta, delta;
    angle_add(theta, delta);
}
