/* angle_normalize: for every int32 heading, the result is in [0, turn) and congruent to it modulo the integer turn (10.4). */
#include "angle.h"

void harness(void);

void harness(void)
{
    int32_t theta;
    angle_normalize(theta);
}
