/* angle_sincos: sin and cos of a stored heading in Q_TRIG, within [-1, 1]. */
#include "angle.h"

void harness(void);

void harness(void)
{
    angle_t theta;
    int32_t *s, *c;
    angle_sincos(theta, s, c);
}
