/* rad_normalize: the planner's radian angles into [0, 2 pi), congruent. */
#include "angle.h"

void harness(void);

void harness(void)
{
    int32_t a;
    rad_normalize(a);
}
